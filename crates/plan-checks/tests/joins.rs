//! Exact joins (issue 23): wherever two legs meet, the two samples of the shared instant hold
//! the same q and q̇ bit for bit — in every bundled plan (with its own scenario and with
//! blended corners) and in replans of them — so a controller switching legs sees no step.
mod common;

use planner::replan::{Base, Changes, From};
use planner::Plan;

/// (sample index, largest |Δq| or |Δq̇|) of every pair of samples at one instant that differ.
fn steps(plan: &Plan) -> Vec<(usize, f64)> {
    plan.samples
        .windows(2)
        .enumerate()
        .filter(|(_, w)| w[0].t == w[1].t)
        .filter_map(|(k, w)| {
            let pairs = w[0].q.iter().zip(w[1].q.iter());
            let pairs = pairs.chain(w[0].qd.iter().zip(w[1].qd.iter()));
            let worst = pairs
                .filter(|(a, b)| a.to_bits() != b.to_bits())
                .map(|(a, b)| (a - b).abs())
                .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.max(d))));
            worst.map(|d| (k + 1, d))
        })
        .collect()
}

#[test]
fn every_junction_of_plans_and_their_replans_is_exact() {
    let mut junctions = 0;
    for name in common::EXAMPLES
        .iter()
        .copied()
        .chain(["wall-polygon.yaml"])
    {
        for edit in [&[][..], &common::EVEN[..]] {
            let plan = common::scenario(name, edit)
                .solve()
                .map(planner::Trajectory::into_plan)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            junctions += plan.legs.len() - 1;
            assert_eq!(steps(&plan), vec![], "{name} {edit:?}");
            // verify finds none either.
            let rep = verify::verify(&plan).unwrap();
            assert!(!rep.violation_counts.contains_key("join-step"), "{name}");
            // Replans from a few instants after a force change keep their joins exact too.
            let base = Base::new(&plan).unwrap();
            let end = plan.samples.last().unwrap().t;
            let changes = Changes {
                normal_force_n: Some(plan.process.normal_force_n * 0.9),
                ..Default::default()
            };
            for k in 1..5 {
                let at = end * k as f64 / 5.0;
                if let Ok(outcome) = base.replan(From::At(at), &changes) {
                    let r = outcome.into_plan();
                    assert_eq!(steps(&r), vec![], "{name} {edit:?} replanned at {at}");
                }
            }
        }
    }
    assert!(junctions > 50, "{junctions}");
}

/// The check itself: a junction whose second sample is moved by one ulp is found.
#[test]
fn a_one_ulp_step_at_a_junction_is_flagged() {
    let mut plan = common::scenario("stress.yaml", &[])
        .solve()
        .map(planner::Trajectory::into_plan)
        .unwrap();
    let k = plan.legs[1].first_sample;
    assert_eq!(plan.samples[k - 1].t, plan.samples[k].t);
    let q = &mut plan.samples[k].q;
    q[1] = f64::from_bits(q[1].to_bits() + 1);
    assert_eq!(steps(&plan).len(), 1);
    let rep = verify::verify(&plan).unwrap();
    assert_eq!(rep.violation_counts.get("join-step"), Some(&1));
}
