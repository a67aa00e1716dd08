//! The threads that compute: the workers, each planning one request at a time off the
//! main thread, and the preparer that readies kept plans for replanning.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Instant;

use planner::Plan;

use crate::replan_request::Replan;
use crate::store::Kept;
use crate::wire::PlanRequest;
use crate::ServiceError;

use super::compute::compute;
use super::memory::give_back_freed_memory;
use super::reply::Reply;

/// A request handed to a worker: owned copies, nothing of shared memory.
pub(super) struct Work {
    pub(super) job: u64,
    pub(super) request_id: u64,
    pub(super) task: Task,
    pub(super) cancel: Arc<AtomicBool>,
}

pub(super) enum Task {
    Plan {
        request: Box<PlanRequest>,
        text: String,
    },
    /// A replan of the kept plan `plan_id`.
    Replan {
        replan: Replan,
        plan_id: u64,
        kept: Arc<Kept>,
    },
}

/// How a computation ended, for the statistics and the cache.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Ending {
    Ok {
        resampled: bool,
    },
    /// Too many samples; `before_resampling`: refused from the duration and the rate.
    TooLarge {
        before_resampling: bool,
    },
    /// The planner refused (NoPlan): the same request gets the same answer.
    NoPlan,
    /// Bad scenario or override (a scenario's robot file may yet appear: not cached).
    Refused,
    /// The cancel flag was set.
    Cancelled,
    Internal,
}

/// A worker's result.
pub(super) struct Done {
    pub(super) worker: usize,
    pub(super) work: Box<Work>,
    pub(super) reply: Reply,
    pub(super) ending: Ending,
    /// The plan sent, for `on_plan` (Ok replies to plan requests only).
    pub(super) plan: Option<Plan>,
    /// The planner's own plan of an Ok reply (not resampled), to keep for replans, and the
    /// scenario it comes from.
    pub(super) own: Option<Plan>,
    pub(super) scenario: Option<Arc<planner::Scenario>>,
    /// Why, in a few words, for the request log.
    pub(super) note: String,
}

pub(super) struct Worker {
    pub(super) tx: Option<mpsc::Sender<Box<Work>>>,
    /// The job it computes (also one abandoned by the server: the worker is busy until it
    /// reports back).
    pub(super) busy: Option<u64>,
    pub(super) handle: Option<std::thread::JoinHandle<()>>,
}

/// Which plans a worker hands back with its result.
#[derive(Clone, Copy)]
pub(super) struct Keep {
    /// The plan sent (for `on_plan`).
    pub(super) sent: bool,
    /// The planner's own plan (for the store).
    pub(super) own: bool,
}

/// Where kept plans (by id) are handed to the preparer thread.
pub(super) type PrepareQueue = mpsc::Sender<(u64, Arc<Kept>)>;

/// The thread that prepares every kept plan for replanning (`replan::Base::new`: ~0.1 s for
/// the wall demo) right after its reply is sent, so that the first replan of a plan does not
/// pay for it. It skips plans the store dropped meanwhile; a replan arriving before it is
/// done waits for it or, if it has not started, prepares the plan itself (on the replan
/// lane). It computes on the planning lane, at its priority: every plan served is prepared,
/// and the preparations must not take the cores from the replans of plans prepared long
/// since (a replan of a plan still being prepared waits for it at that priority).
pub(super) fn spawn_preparer(
    log: bool,
    pool: Arc<rayon::ThreadPool>,
) -> Result<(PrepareQueue, std::thread::JoinHandle<()>), ServiceError> {
    let (tx, rx) = mpsc::channel::<(u64, Arc<Kept>)>();
    let handle = std::thread::Builder::new()
        .name("zmpath-replan-preparer".into())
        .spawn(move || {
            super::lanes::lower_this_threads_priority();
            while let Ok((id, kept)) = rx.recv() {
                // Only the channel's copy and the store's: not dropped yet.
                if Arc::strong_count(&kept) < 2 || kept.is_prepared() {
                    continue;
                }
                let started = Instant::now();
                let result = kinematics::contain::contain_panic(|| kept.base_on(&pool).map(|_| ()));
                if log {
                    let ms = started.elapsed().as_secs_f64() * 1e3;
                    match result {
                        Ok(Ok(())) => eprintln!("plan {id}: prepared for replanning in {ms:.1} ms"),
                        Ok(Err(e)) => eprintln!("plan {id}: cannot be replanned: {e}"),
                        Err(panic) => eprintln!("plan {id}: preparing panicked (a bug): {panic}"),
                    }
                }
            }
        })
        .map_err(|e| ServiceError::Port(format!("preparer thread: {e}")))?;
    Ok((tx, handle))
}

/// The lane a worker computes on.
pub(super) struct Lane {
    /// The thread pool its computations run on.
    pub(super) pool: Arc<rayon::ThreadPool>,
    /// A plan worker: it runs at the planning priority, and gives freed memory back after
    /// the last computation running (the replan worker does neither: a replan's memory is
    /// small and its latency counts).
    pub(super) planning: bool,
}

pub(super) fn spawn_worker(
    index: usize,
    root: PathBuf,
    keep: Keep,
    computing: Arc<AtomicUsize>,
    done: mpsc::Sender<Done>,
    lane: Lane,
) -> Result<Worker, ServiceError> {
    let (tx, rx) = mpsc::channel::<Box<Work>>();
    let name = if lane.planning {
        format!("zmpath-plan-worker-{index}")
    } else {
        "zmpath-replan-worker".to_string()
    };
    let handle = std::thread::Builder::new()
        .name(name)
        .spawn(move || {
            if lane.planning {
                super::lanes::lower_this_threads_priority();
            }
            while let Ok(work) = rx.recv() {
                computing.fetch_add(1, Ordering::SeqCst);
                if let Task::Replan { kept, .. } = &work.task {
                    // Prepared (or waited for) here, outside the pool (see Kept::base_on);
                    // its error, if any, is the replan's answer below.
                    let _ = kinematics::contain::contain_panic(|| kept.base_on(&lane.pool).is_ok());
                }
                let mut finished = lane.pool.install(|| compute(&root, work, index));
                if !keep.sent {
                    finished.plan = None;
                }
                if !keep.own {
                    finished.own = None;
                }
                let sent = done.send(finished);
                // After the reply is on its way, and only when no other computation runs
                // (trimming takes the allocator's locks from it for milliseconds): the plans'
                // memory is freed by now (unless kept for the log; then after the next one).
                if computing.fetch_sub(1, Ordering::SeqCst) == 1 && lane.planning {
                    give_back_freed_memory();
                }
                if sent.is_err() {
                    break;
                }
            }
        })
        .map_err(|e| ServiceError::Port(format!("worker thread: {e}")))?;
    Ok(Worker {
        tx: Some(tx),
        busy: None,
        handle: Some(handle),
    })
}
