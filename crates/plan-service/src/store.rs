//! The plans a server keeps for replan requests: the planner's own plan of each recent reply
//! (never the resampled copy sent) under its plan id, with its `replan::Base` once prepared.
//! Bounded, least recently used first out. Ids count up from a per-run start, so that an id
//! of an earlier server run is unknown rather than naming another plan.

use std::collections::VecDeque;
use std::sync::{Arc, OnceLock};

use planner::replan::Base;
use planner::Plan;

/// A kept plan; its `Base` is made once (by the preparer thread, or by the first replan
/// that needs it, whichever comes first: the other waits for it).
pub(crate) struct Kept {
    /// Shared with its `Base` (not copied into it).
    pub plan: Arc<Plan>,
    /// The scenario the plan was planned from (a replan's: its original's), for the air
    /// moves of a skip.
    pub scenario: Option<Arc<planner::Scenario>>,
    base: OnceLock<Result<Base, String>>,
}

impl Kept {
    pub(crate) fn new(plan: Plan, scenario: Option<Arc<planner::Scenario>>) -> Kept {
        Kept {
            plan: Arc::new(plan),
            scenario,
            base: OnceLock::new(),
        }
    }

    /// The prepared plan (made now if it is not yet, on the shared thread pool).
    pub(crate) fn base(&self) -> Result<&Base, &str> {
        self.base
            .get_or_init(|| self.prepared())
            .as_ref()
            .map_err(String::as_str)
    }

    /// [`Kept::base`], made on `pool` if it is not yet. Called outside the pool: a thread of
    /// the pool must never wait for another's preparation (it could hold, lower on its
    /// stack, work the preparation waits for).
    pub(crate) fn base_on(&self, pool: &rayon::ThreadPool) -> Result<&Base, &str> {
        self.base
            .get_or_init(|| pool.install(|| self.prepared()))
            .as_ref()
            .map_err(String::as_str)
    }

    fn prepared(&self) -> Result<Base, String> {
        Base::shared(Arc::clone(&self.plan)).map_err(|e| e.to_string())
    }

    pub(crate) fn is_prepared(&self) -> bool {
        self.base.get().is_some()
    }
}

/// Whether a plan can be replanned at all (what `Base::new` refuses without loading
/// anything): only those are kept.
pub(crate) fn replannable(plan: &Plan) -> bool {
    plan.mode == planner::Mode::Optimal && plan.resampled_rate_hz.is_none()
}

pub(crate) struct Store {
    capacity: usize,
    next_id: u64,
    /// Most recently used last.
    entries: VecDeque<(u64, Arc<Kept>)>,
}

impl Store {
    /// A store of at most `capacity` plans; ids start at `first_id` (≥ 1: 0 means "not kept").
    pub(crate) fn new(capacity: usize, first_id: u64) -> Store {
        Store {
            capacity,
            next_id: first_id.max(1),
            entries: VecDeque::with_capacity(capacity),
        }
    }

    /// Keeps `plan` (and its scenario); returns its id and entry (None when the store holds nothing).
    pub(crate) fn insert(
        &mut self,
        plan: Plan,
        scenario: Option<Arc<planner::Scenario>>,
    ) -> Option<(u64, Arc<Kept>)> {
        if self.capacity == 0 {
            return None;
        }
        let id = self.next_id;
        self.next_id = self.next_id.checked_add(1).unwrap_or(1);
        while self.entries.len() >= self.capacity {
            self.entries.pop_front();
        }
        let kept = Arc::new(Kept::new(plan, scenario));
        self.entries.push_back((id, Arc::clone(&kept)));
        Some((id, kept))
    }

    /// The plan kept under `id`, now the most recently used.
    pub(crate) fn get(&mut self, id: u64) -> Option<Arc<Kept>> {
        let at = self.entries.iter().position(|(k, _)| *k == id)?;
        let entry = self.entries.remove(at)?;
        let kept = Arc::clone(&entry.1);
        self.entries.push_back(entry);
        Some(kept)
    }

    /// Whether `id` is kept (without touching its place).
    #[cfg(test)]
    pub(crate) fn contains(&self, id: u64) -> bool {
        self.entries.iter().any(|(k, _)| *k == id)
    }

    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.entries.len()
    }

    #[cfg(test)]
    pub(crate) fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

/// A first plan id for this run: from the clock, so that ids of an earlier run (which a
/// controller may still hold after a restart) are unknown to this one.
pub(crate) fn first_id_of_this_run() -> u64 {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(1, |d| d.as_nanos() as u64);
    // Room for 2^32 plans per run before the ids of two runs could meet.
    (nanos << 20) | 1
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A short plan (the store never looks inside one).
    fn a_plan() -> Plan {
        let sc = planner::Scenario::load(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/ground.yaml"),
        )
        .unwrap();
        let mut sc = sc;
        sc.problem.region.max.x = sc.problem.region.min.x + 0.2;
        sc.solve().map(planner::Trajectory::into_plan).unwrap()
    }

    #[test]
    fn least_recently_used_goes_first_and_ids_are_never_reused() {
        let plan = a_plan();
        let mut s = Store::new(2, 10);
        let (a, _) = s.insert(plan.clone(), None).unwrap();
        let (b, _) = s.insert(plan.clone(), None).unwrap();
        assert_eq!((a, b), (10, 11));
        assert!(s.get(a).is_some()); // a is now the most recent: b goes next
        let (c, _) = s.insert(plan.clone(), None).unwrap();
        assert_eq!(c, 12);
        assert!(s.contains(a) && s.contains(c) && !s.contains(b));
        assert!(s.get(b).is_none());
        assert_eq!(s.len(), 2);
        let mut none = Store::new(0, 1);
        assert!(none.insert(plan, None).is_none() && none.is_empty());
    }
}
