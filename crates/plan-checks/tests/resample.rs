//! Resampled plans (`--rate`) end at rest, carry no lift-off where the unit stands still, and
//! their summary is that of the samples written. They keep the planner's samples as knots and
//! each leg's rest instants, and `verify` checks them as thoroughly as the plan they came
//! from: the states between knots, the stops from every knot and sample, and that every
//! sample lies on the knots' trajectory.
mod common;

use common::scenario;
use planner::plan::LIFT_OFF_MARGIN;
use planner::{Plan, Sample};
use verify::{verify, VerifyReport, STOP_POINTS};

const RATES: [f64; 2] = [250.0, 1000.0];

fn planned(name: &str) -> Plan {
    scenario(name, &[])
        .solve()
        .map(planner::Trajectory::into_plan)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn resampled(plan: &Plan, rate: f64) -> Plan {
    planner::resample::resample(plan, rate).unwrap()
}

#[test]
fn resampled_plans_end_at_rest_and_summarise_their_samples() {
    for name in common::EXAMPLES {
        let plan = planned(name);
        for rate in RATES {
            let r = resampled(&plan, rate);
            let last = r.samples.last().unwrap();
            assert_eq!(last.sd, 0.0, "{name} at {rate} Hz ends moving");
            assert!((last.t - plan.summary.duration_s).abs() < 1e-12);
            let min = |f: fn(&planner::Sample) -> f64| {
                r.samples.iter().map(f).fold(f64::INFINITY, f64::min)
            };
            assert_eq!(r.summary.min_s_lat, min(|s| s.s_lat));
            assert_eq!(r.summary.min_stop_s_long, min(|s| s.stop_s_long));
            assert_eq!(r.summary.min_stop_s_lat, min(|s| s.stop_s_lat));
            assert_eq!(r.summary.sample_count, r.samples.len());
        }
    }
}

/// Every bundled example at 250 Hz and 1 kHz: verify runs the stop and between-sample checks
/// (on the knots exactly as on the plan itself, and a stop from every moving sample) and finds
/// nothing; no sample at rest carries a lift-off stop value.
#[test]
fn resampled_examples_verify_with_stops_and_between_samples() {
    for name in common::EXAMPLES {
        let plan = planned(name);
        let own = verify(&plan).unwrap();
        assert!(own.ok(), "{name}: {:?}", own.violation_counts);
        for rate in RATES {
            let r = resampled(&plan, rate);
            let rep = verify(&r).unwrap();
            assert!(rep.ok(), "{name} at {rate} Hz: {:?}", first(&rep));
            assert_eq!(
                r.knots, plan.samples,
                "{name}: the knots are the planner's samples"
            );
            assert_eq!(
                (rep.samples, rep.knots),
                (r.samples.len(), plan.samples.len())
            );
            // The knots are checked as the plan itself: the same interpolated points and the
            // same worst state between them.
            assert!(rep.interpolated_points > 0);
            assert_eq!(rep.interpolated_points, own.interpolated_points, "{name}");
            assert_eq!(rep.worst_between_s_long, own.worst_between_s_long, "{name}");
            assert_eq!(rep.worst_between_s_lat, own.worst_between_s_lat, "{name}");
            // Stops from every knot, and from every moving sample at STOP_POINTS + 1 points.
            let moving = r.samples.iter().filter(|s| s.sd > 0.0).count();
            assert!(
                moving > r.samples.len() / 2,
                "{name}: {moving} moving samples"
            );
            assert_eq!(
                rep.stop_points,
                own.stop_points + moving * (STOP_POINTS + 1),
                "{name} at {rate} Hz"
            );
            let lambda = plan.limits.critical_percent;
            let worst_stop = rep
                .worst_stop_s_long
                .unwrap()
                .min(rep.worst_stop_s_lat.unwrap());
            assert!(worst_stop >= lambda, "{name}: {worst_stop}");
            for s in &r.samples {
                if s.sd == 0.0 {
                    assert!(
                        s.stop_s_long > LIFT_OFF_MARGIN && s.stop_s_lat > LIFT_OFF_MARGIN,
                        "{name} at {rate} Hz: a lift-off at rest at t = {}",
                        s.t
                    );
                }
            }
            // Each leg's rest instants are its first and last planner sample's.
            for (k, leg) in r.legs.iter().enumerate() {
                let own = &plan.legs[k];
                let start = plan.samples[own.first_sample].t;
                let end = plan.samples[own.end_sample - 1].t;
                assert_eq!(
                    (leg.start_t, leg.end_t),
                    (Some(start), Some(end)),
                    "{name} leg {k}"
                );
                assert_eq!(
                    (own.start_t, own.end_t),
                    (Some(start), Some(end)),
                    "{name} leg {k}"
                );
            }
        }
    }
}

/// The first violations of a report, for failure messages.
fn first(rep: &VerifyReport) -> Vec<(&'static str, usize, bool)> {
    rep.violations
        .iter()
        .take(5)
        .map(|v| (v.kind, v.sample, v.knot))
        .collect()
}

fn kinds(rep: &VerifyReport) -> Vec<&str> {
    rep.violation_counts.keys().map(String::as_str).collect()
}

/// Samples of `kind` violations (of the resampled samples, not knots).
fn flagged(rep: &VerifyReport, kind: &str) -> Vec<usize> {
    let mut v: Vec<usize> = rep
        .violations
        .iter()
        .filter(|v| v.kind == kind && !v.knot)
        .map(|v| v.sample)
        .collect();
    v.dedup();
    v
}

/// The moving samples whose stop margin is smallest (the stops that bind).
fn binding_stops(r: &Plan, count: usize) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..r.samples.len())
        .filter(|&i| r.samples[i].sd > 0.05)
        .collect();
    let stop = |s: &Sample| s.stop_s_long.min(s.stop_s_lat);
    idx.sort_by(|&a, &b| stop(&r.samples[a]).total_cmp(&stop(&r.samples[b])));
    idx.truncate(count);
    idx.sort();
    idx
}

#[test]
fn tampered_resampled_plans_fail_verify_with_the_right_violation() {
    let plan = planned("stress.yaml");
    let r = resampled(&plan, 250.0);
    assert!(verify(&r).unwrap().ok());
    let mid = r.samples.len() / 2;
    assert!(r.samples[mid].sd > 0.0);
    let tampered = |edit: &dyn Fn(&mut Plan)| {
        let mut p = r.clone();
        edit(&mut p);
        verify(&p).unwrap()
    };

    // A margin reported better than it is.
    let rep = tampered(&|p| p.samples[mid].s_long += 1.0);
    assert_eq!(kinds(&rep), ["reported-margin"]);
    assert_eq!(flagged(&rep, "reported-margin"), [mid]);

    // A sample moved along the path (1 mm): it is no longer where the time law puts it.
    let rep = tampered(&|p| p.samples[mid].s += 1e-3);
    assert_eq!(kinds(&rep), ["time-law"]);
    assert_eq!(flagged(&rep, "time-law"), [mid]);

    // Three times faster at the binding stops, every stored field consistent with that
    // speed: the stops from there cannot keep the line, and the time law says so too.
    let fast = binding_stops(&r, 3);
    let rep = tampered(&|p| {
        for &i in &fast {
            let s = &mut p.samples[i];
            s.sd *= 3.0;
            for k in 0..s.q.len() {
                s.qd[k] = s.dq_ds[k] * s.sd;
                s.qdd[k] = s.dq_ds[k] * s.sdd + s.d2q_ds2[k] * s.sd * s.sd;
            }
            s.tool_velocity = s.tool_velocity.map(|v| 3.0 * v);
        }
    });
    assert_eq!(flagged(&rep, "stop"), fast, "{:?}", first(&rep));
    assert_eq!(flagged(&rep, "time-law"), fast);
    // Torques along those stops are flagged at the stopping sample, not at a knot's index.
    let torques = flagged(&rep, "stop-torque");
    assert!(
        !torques.is_empty() && torques.iter().all(|i| fast.contains(i)),
        "{torques:?}"
    );
    assert!(!kinds(&rep).contains(&"state-consistency"));

    // A joint off the knots' interpolant, and a wrench other than the leg's.
    let rep = tampered(&|p| p.samples[mid].q[1] += 1e-7);
    assert_eq!(flagged(&rep, "joint-path"), [mid], "{:?}", kinds(&rep));
    let rep = tampered(&|p| p.samples[mid].force[2] += 1.0);
    assert_eq!(flagged(&rep, "wrench"), [mid], "{:?}", kinds(&rep));

    // A sample off the time grid.
    let rep = tampered(&|p| p.samples[mid].t += 1e-4);
    assert!(kinds(&rep).contains(&"sample-time"), "{:?}", kinds(&rep));
    assert_eq!(flagged(&rep, "sample-time"), [mid]);

    // A leg's rest instant misstated.
    let rep = tampered(&|p| *p.legs[1].end_t.as_mut().unwrap() += 1e-3);
    assert_eq!(kinds(&rep), ["leg-rest-instant"]);

    // The trajectory itself broken: a knot's speed raised; verify finds it among the knots.
    let k = (plan.samples.len() / 2..plan.samples.len())
        .find(|&k| plan.samples[k].sd > 0.05)
        .unwrap();
    let rep = tampered(&|p| p.knots[k].sd *= 1.01);
    assert!(rep
        .violations
        .iter()
        .any(|v| v.kind == "time-law" && v.knot && v.sample == k - 1));

    // A resampled plan without knots (as written before they were kept) cannot be checked.
    let rep = tampered(&|p| p.knots.clear());
    assert!(kinds(&rep).contains(&"missing-knots"), "{:?}", kinds(&rep));
    assert_eq!(rep.violation_counts["missing-knots"], r.samples.len());
}

/// The knots and the leg instants survive the file; a file without the leg instants (written
/// before them) still reads and verifies, and a plan that was not resampled has no knots.
#[test]
fn knots_and_rest_instants_round_trip_through_the_file() {
    let plan = planned("ground.yaml");
    let text = serde_json::to_string(&plan).unwrap();
    assert!(!text.contains("\"knots\""));
    let mut old: serde_json::Value = serde_json::from_str(&text).unwrap();
    for leg in old["legs"].as_array_mut().unwrap() {
        let leg = leg.as_object_mut().unwrap();
        assert!(leg.remove("start_t").is_some() && leg.remove("end_t").is_some());
    }
    let old = Plan::from_json(&old.to_string()).unwrap();
    assert!(old
        .legs
        .iter()
        .all(|l| l.start_t.is_none() && l.end_t.is_none()));
    assert!(verify(&old).unwrap().ok());

    let r = resampled(&plan, 1000.0);
    let back = Plan::from_json(&serde_json::to_string(&r).unwrap()).unwrap();
    assert_eq!(back.knots, r.knots);
    assert_eq!(back.samples, r.samples);
    let rep = verify(&back).unwrap();
    assert!(rep.ok(), "{:?}", first(&rep));
    // Resampling a resampled plan starts again from its knots.
    let again = resampled(&back, 250.0);
    assert_eq!(again.knots, plan.samples);
    assert_eq!(again.samples, resampled(&plan, 250.0).samples);
}

/// A resampled plan is replanned from its knots: the same remainder as the plan it was
/// resampled from, bit for bit; without knots it is a typed error saying so.
#[test]
fn a_resampled_plan_replans_from_its_knots() {
    use planner::replan::{Base, Changes, From, ReplanError};
    let plan = planned("wall.yaml");
    let r = resampled(&plan, 250.0);
    let changes = Changes {
        normal_force_n: Some(100.0),
        ..Default::default()
    };
    let (own, from_knots) = (Base::new(&plan).unwrap(), Base::new(&r).unwrap());
    for at in [1.0, 12.345, 30.0] {
        let a = own.replan(From::At(at), &changes).unwrap().into_plan();
        let b = from_knots
            .replan(From::At(at), &changes)
            .unwrap()
            .into_plan();
        assert_eq!(a.samples.len(), b.samples.len(), "at {at}");
        for (x, y) in a.samples.iter().zip(&b.samples) {
            assert_eq!((x.t, &x.q, &x.qd), (y.t, &y.q, &y.qd), "at {at}");
        }
    }
    let mut bare = r.clone();
    bare.knots.clear();
    assert!(matches!(Base::new(&bare), Err(ReplanError::Resampled)));
}
