//! Replanning the rest of a plan from a state on it (issue 13), checked against the original
//! plan and against verify, which knows nothing of the planner's rows.
mod common;

use planner::path::LegKind;
use planner::replan::{Base, Changes, From, ReplanError, ReplanOutcome, TransitionKind};
use planner::Plan;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;

fn planned(name: &str) -> Plan {
    (common::scenario(name, &[]))
        .solve()
        .map(planner::Trajectory::into_plan)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The demo wall blended (corners within 1 cm, the disc past the open edges): grind legs and
/// blends to replan on.
fn planned_even_wall() -> Plan {
    (common::scenario("wall.yaml", &common::EVEN).solve())
        .map(planner::Trajectory::into_plan)
        .unwrap_or_else(|e| panic!("wall.yaml (even): {e}"))
}

/// |a − b| relative to the larger of the two (0 when both are 0).
fn rel(a: f64, b: f64) -> f64 {
    let m = a.abs().max(b.abs());
    if m == 0.0 {
        0.0
    } else {
        (a - b).abs() / m
    }
}

/// (a) With no change, the remainder from a sample is the original's from there.
#[test]
fn no_change_reproduces_the_remainder() {
    let mut worst: f64 = 0.0;
    let mut count = 0;
    for name in common::EXAMPLES {
        let plan = planned(name);
        let base = Base::new(&plan).unwrap();
        let n = plan.samples.len();
        // Samples spread over the plan, and both ends of a few legs.
        let mut picks: Vec<usize> = (0..40).map(|k| k * (n - 1) / 40).collect();
        for l in plan.legs.iter().step_by(plan.legs.len().div_ceil(5)) {
            picks.extend([
                l.first_sample,
                l.end_sample - 1,
                (l.first_sample + l.end_sample) / 2,
            ]);
        }
        for k in picks {
            let t = plan.samples[k].t;
            let outcome = match base.replan(From::At(t), &Changes::default()) {
                Ok(o) => o,
                Err(ReplanError::NothingLeft { .. }) if k + 1 == n => continue,
                Err(e) => panic!("{name} from sample {k}: {e}"),
            };
            let ReplanOutcome::Safe(r) = outcome else {
                panic!("{name} from sample {k}: a state of the plan itself is not admissible");
            };
            // The library starts at the last sample at or before t (the next leg's first
            // at a leg's end).
            let j0 = plan.samples.partition_point(|p| p.t <= t) - 1;
            let j0 = if plan.legs.iter().any(|l| l.end_sample - 1 == j0) {
                j0 + 1
            } else {
                j0
            };
            assert_eq!(r.plan.samples.len(), n - j0, "{name} from sample {k}");
            for (a, b) in r.plan.samples.iter().zip(&plan.samples[j0..]) {
                let e = rel(a.t, b.t).max(rel(a.s, b.s)).max(rel(a.sd, b.sd));
                worst = worst.max(e);
                assert!(
                    e <= 1e-9,
                    "{name} from sample {k}: at t = {} s: t {} vs {}, s {} vs {}, ṡ {} vs {}",
                    b.t,
                    a.t,
                    b.t,
                    a.s,
                    b.s,
                    a.sd,
                    b.sd
                );
                assert_eq!(plan.legs[b.leg].kind, r.plan.legs[a.leg].kind);
            }
            count += 1;
        }
    }
    eprintln!("no-change replans: {count}, worst relative error of t, s, ṡ: {worst:.3e}");
}

/// Random changes for a random state, from a fixed seed.
/// A plan read back from its file replans bit for bit as the one in memory (the service
/// replans the plan it keeps; `planner-cli replan` the file): the file's round trip changes
/// nothing, the parse of its numbers included.
#[test]
fn a_plan_read_back_from_its_file_replans_bit_for_bit() {
    let plan = planned("wall.yaml");
    let read = Plan::from_json(&serde_json::to_string(&plan).unwrap()).unwrap();
    let (a, b) = (Base::new(&plan).unwrap(), Base::new(&read).unwrap());
    let force = Changes {
        normal_force_n: Some(100.0),
        ..Changes::default()
    };
    for (t, changes) in [(0.0, Changes::default()), (1.0, force), (19.3, force)] {
        let ra = a.replan(From::At(t), &changes).unwrap().into_plan();
        let rb = b.replan(From::At(t), &changes).unwrap().into_plan();
        assert_eq!(ra.samples.len(), rb.samples.len(), "from t = {t}");
        for (x, y) in ra.samples.iter().zip(&rb.samples) {
            let bits = |s: &planner::plan::Sample| {
                let mut v = vec![s.t.to_bits(), s.s.to_bits(), s.sd.to_bits()];
                v.extend(s.q.iter().chain(s.qd.iter()).map(|x| x.to_bits()));
                v
            };
            assert_eq!(bits(x), bits(y), "from t = {t}, at t = {} s", x.t);
        }
    }
}

fn random_changes(rng: &mut rand::rngs::StdRng, plan: &Plan) -> Changes {
    let mut c = Changes::default();
    let l = &plan.limits;
    let p = &plan.process;
    if rng.gen_bool(0.4) {
        c.feed_percent = Some(rng.gen_range(20.0..=100.0));
    }
    if rng.gen_bool(0.5) {
        c.normal_force_n = Some((p.normal_force_n * rng.gen_range(0.0..1.8)).min(500.0));
    }
    if rng.gen_bool(0.3) {
        c.friction_coefficient = Some(rng.gen_range(0.0..0.8));
    }
    if rng.gen_bool(0.3) {
        c.disc_torque_nm = Some(rng.gen_range(0.0..6.0));
    }
    if rng.gen_bool(0.2) {
        c.critical_percent = Some((l.critical_percent + rng.gen_range(-5.0..8.0)).clamp(0.0, 99.0));
    }
    if rng.gen_bool(0.2) {
        c.stop_distance_m = Some(rng.gen_range(0.005..0.06));
    }
    c
}

/// Pairs of (b): `ZMPATH_REPLAN_PAIRS` (issue 13's 1 000 is the README's tally), else 200,
/// which keeps this test near a minute on a loaded 2-core CI machine (each pair is a replan
/// and a splice verify of the whole remainder). The cases come from one seeded sequence:
/// the first 200 of a longer run are the default run's.
fn random_pair_count() -> usize {
    match std::env::var("ZMPATH_REPLAN_PAIRS") {
        Ok(v) => v
            .parse()
            .unwrap_or_else(|_| panic!("ZMPATH_REPLAN_PAIRS={v} is not a count")),
        Err(_) => 200,
    }
}

/// (b) Random (state, change) pairs: each gives a plan that verify accepts as the
/// continuation of the original, or the typed unsafe result whose numbers are verify's, or
/// a typed error with no plan.
#[test]
fn random_replans_verify_or_say_why() {
    let pairs = random_pair_count();
    // The bundled plans, the demo wall blended (instants on grind legs and blends) and the
    // demo wall resampled at 250 Hz (replanned from its knots, checked against the plan it
    // was resampled from).
    let mut plans: Vec<(String, Plan, Plan)> = (common::EXAMPLES.iter())
        .map(|n| (n.to_string(), planned(n), planned(n)))
        .collect();
    let even = planned_even_wall();
    plans.push(("wall.yaml (even)".into(), even.clone(), even));
    let wall = planned("wall.yaml");
    let resampled = planner::resample::resample(&wall, 250.0).unwrap();
    plans.push(("wall.yaml at 250 Hz".into(), resampled, wall));
    let bases: Vec<Base> = plans
        .iter()
        .map(|(_, p, _)| Base::new(p).unwrap())
        .collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(13);
    let cases: Vec<(usize, From, Changes)> = (0..pairs)
        .map(|k| {
            let i = k % plans.len();
            let plan = &plans[i].1;
            let t_end = plan.samples.last().unwrap().t;
            let t = rng.gen_range(0.0..t_end * 0.98);
            let from = if rng.gen_bool(0.2) {
                From::Resume(t)
            } else {
                From::At(t)
            };
            (i, from, random_changes(&mut rng, plan))
        })
        .collect();
    let results: Vec<&'static str> = cases
        .par_iter()
        .map(|(i, from, changes)| {
            let (name, old) = (&plans[*i].0, &plans[*i].2);
            let what = format!("{name} {from:?} {changes:?}");
            match bases[*i].replan(*from, changes) {
                Ok(ReplanOutcome::Safe(r)) => {
                    let rep = verify::verify_splice(old, &r.plan).unwrap();
                    assert!(
                        rep.ok(),
                        "{what}: {:?} {:?} {:?}",
                        rep.problems,
                        rep.report.violation_counts,
                        rep.report.violations.first()
                    );
                    // A slow-down only where a lower feed was asked for, and the plan says so.
                    let slow = r.plan.replan.as_ref().and_then(|i| i.slow_down);
                    assert!(slow.is_none() || r.transition.is_some(), "{what}");
                    if slow.is_some() {
                        assert!(changes.feed_percent.is_some_and(|f| f < 100.0), "{what}");
                        return "slow-down";
                    }
                    "safe"
                }
                Ok(ReplanOutcome::UnsafeFromHere {
                    replanned: r,
                    transition: tr,
                }) => {
                    let rep = verify::verify_splice(old, &r.plan).unwrap();
                    assert!(rep.problems.is_empty(), "{what}: {:?}", rep.problems);
                    let lambda = r.plan.limits.critical_percent;
                    let t_end = r.plan.samples[0].t + tr.transition_time_s;
                    // Every violation verify finds lies in the transition (or the segment
                    // and stops leaving it) and is of the kind the transition reports.
                    for v in &rep.report.violations {
                        let allowed: &[&str] = match tr.kind {
                            TransitionKind::SlowingDown => &["tool-speed", "joint-speed"],
                            TransitionKind::StopBraking => {
                                panic!("{what}: braking at the e-stop's rate is only chosen when it keeps every limit")
                            }
                            TransitionKind::BelowCritical => &[
                                "zmp",
                                "zmp-between-samples",
                                "zmp-start-segment",
                                "zmp-start-segment-between-samples",
                                "zmp-stop-segment",
                                "zmp-stop-segment-between-samples",
                                "stop",
                                "tool-speed",
                                "joint-speed",
                                "torque",
                                "torque-between-samples",
                                "stop-torque",
                                "joint-accel",
                                "joint-accel-between-samples",
                            ],
                        };
                        assert!(allowed.contains(&v.kind), "{what}: {tr:?}: {v:?}");
                        // An actuator over its limit is one the transition reports, by no
                        // more than it says (verify's stop points are not the planner's).
                        if v.kind.contains("torque") || v.kind.contains("accel") {
                            assert!(
                                100.0 * v.value / v.limit <= tr.worst_actuator_use_percent + 0.25,
                                "{what}: {tr:?}: {v:?}"
                            );
                            assert!(
                                tr.worst_actuator_use_percent <= 100.0 + tr.relaxed_by_percent + 1e-6,
                                "{what}: {tr:?}"
                            );
                        }
                        assert!(
                            v.t <= t_end + 1e-9,
                            "{what}: {tr:?}: violation after the transition: {v:?}"
                        );
                    }
                    // The reported worst margin is never better than what verify finds at
                    // the samples (it adds each segment's end state), and not worse than
                    // what it finds between them by more than the guard band.
                    let at_samples = rep.report.worst_s_long.min(rep.report.worst_s_lat);
                    let between = rep
                        .report
                        .worst_between_s_long
                        .unwrap_or(f64::INFINITY)
                        .min(rep.report.worst_between_s_lat.unwrap_or(f64::INFINITY));
                    if tr.worst_margin_percent < lambda {
                        assert!(
                            tr.worst_margin_percent <= at_samples + 1e-6,
                            "{what}: reported {} %, verify {at_samples} % at samples",
                            tr.worst_margin_percent
                        );
                        assert!(
                            tr.worst_margin_percent <= between.min(at_samples) + 0.25 + 1e-6,
                            "{what}"
                        );
                        assert!(
                            between.min(at_samples) <= tr.worst_margin_percent + 0.25,
                            "{what}: reported {} %, verify {} %",
                            tr.worst_margin_percent,
                            between.min(at_samples)
                        );
                    } else {
                        assert!(at_samples >= lambda - 1e-6, "{what}");
                    }
                    if tr.kind == TransitionKind::SlowingDown {
                        assert!(
                            rep.report
                                .violation_counts
                                .keys()
                                .all(|k| k.ends_with("speed")),
                            "{what}"
                        );
                    } else {
                        assert!(tr.relaxed_by_percent > 0.0, "{what}: {tr:?}");
                    }
                    assert!(
                        brake_violation_found(&tr, &r.plan, &rep.report),
                        "{what}: braking at the e-stop's deceleration: {:?}; verify: {:?}",
                        tr.brake,
                        rep.report.violation_counts
                    );
                    "unsafe"
                }
                Err(ReplanError::Infeasible { .. }) => "infeasible",
                Err(ReplanError::Unrecoverable {
                    margin_percent,
                    stop_margin_percent,
                    stop_actuator_use_percent,
                    actuator_cap_percent,
                }) => {
                    // Not even the support polygon's edge (or the most relaxed actuator
                    // limits) is kept: the state or its stop is at or past it (the guard
                    // band aside). Anything else is a wrong refusal, collected and failed
                    // on below (with every case's tally).
                    if margin_percent.min(stop_margin_percent) < 0.5
                        || stop_actuator_use_percent > actuator_cap_percent - 0.5
                    {
                        "unrecoverable"
                    } else {
                        eprintln!("WRONG REFUSAL {what}: {margin_percent} {stop_margin_percent} {stop_actuator_use_percent}");
                        "wrongly unrecoverable"
                    }
                }
                Err(ReplanError::NothingLeft { .. }) => "nothing left",
                Err(e) => panic!("{what}: {e}"),
            }
        })
        .collect();
    let count = |k: &str| results.iter().filter(|r| **r == k).count();
    eprintln!(
        "random replans ({pairs} pairs): {} safe ({} of them slow-downs), {} unsafe from here, {} infeasible, {} unrecoverable, {} nothing left, {} wrongly unrecoverable",
        count("safe") + count("slow-down"), count("slow-down"), count("unsafe"), count("infeasible"), count("unrecoverable"), count("nothing left"), count("wrongly unrecoverable")
    );
    assert_eq!(
        count("wrongly unrecoverable"),
        0,
        "refused as unrecoverable from a state with margins (see WRONG REFUSAL above)"
    );
    // Most random changes are modest: the test would prove little if few plans came out.
    assert!(
        count("safe") + count("slow-down") >= pairs / 2,
        "{results:?}"
    );
    assert!(count("unsafe") >= 1, "no transition was exercised");
}

/// A resume whose planned stop ends inside a leg's last segment (the demo wall's stroke 2,
/// 1.44 mm before its end, found by the 1 000-pair run) is refused by name: from rest to
/// rest over one segment of constant s̈ the time is infinite (a plan with an infinite
/// duration came back before).
#[test]
fn a_resume_stopping_in_a_legs_last_segment_is_refused() {
    let plan = planned("wall.yaml");
    let base = Base::new(&plan).unwrap();
    let changes = Changes {
        critical_percent: Some(11.49331837782107),
        stop_distance_m: Some(0.04099074473656148),
        ..Changes::default()
    };
    match base.replan(From::Resume(8.008993385786333), &changes) {
        Err(e @ ReplanError::Infeasible { .. }) => {
            assert!(
                e.to_string()
                    .contains("too short to move from rest to rest"),
                "{e}"
            )
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}

/// Feed overrides of 30–100 % from cruise (the tool at its speed limit in contact, between
/// two samples) are plans that keep every limit, each verified as the continuation: a
/// slow-down is not a refusal. `ZMPATH_FEED_PAIRS` cases (default 60) over the bundled plans
/// and the blended demo wall.
#[test]
fn feed_overrides_from_cruise_keep_every_limit() {
    let count: usize = std::env::var("ZMPATH_FEED_PAIRS").map_or(60, |v| v.parse().unwrap());
    let mut plans: Vec<(String, Plan)> = (common::EXAMPLES.iter())
        .map(|n| (n.to_string(), planned(n)))
        .collect();
    let even = planned_even_wall();
    plans.push(("wall.yaml (even)".into(), even));
    let cruising: Vec<Vec<usize>> = (plans.iter())
        .map(|(_, p)| {
            let v = p.limits.tool_speed_m_s;
            (0..p.samples.len() - 1)
                .filter(|&k| {
                    let (a, b) = (&p.samples[k], &p.samples[k + 1]);
                    let speed =
                        |s: &planner::Sample| nalgebra::Vector3::from(s.tool_velocity).norm();
                    a.contact && a.leg == b.leg && speed(a).min(speed(b)) >= 0.999 * v
                })
                .collect()
        })
        .collect();
    let bases: Vec<Base> = plans.iter().map(|(_, p)| Base::new(p).unwrap()).collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(23);
    let cases: Vec<(usize, f64, f64)> = (0..count)
        .map(|k| {
            let i = k % plans.len();
            let at = cruising[i][rng.gen_range(0..cruising[i].len())];
            let (a, b) = (&plans[i].1.samples[at], &plans[i].1.samples[at + 1]);
            (
                i,
                a.t + rng.gen_range(0.0..1.0) * (b.t - a.t),
                rng.gen_range(30.0..=100.0),
            )
        })
        .collect();
    let slow_downs: usize = cases
        .par_iter()
        .map(|&(i, t, feed)| {
            let (name, old) = (&plans[i].0, &plans[i].1);
            let changes = Changes {
                feed_percent: Some(feed),
                ..Changes::default()
            };
            let what = format!("{name} from t = {t} at {feed} %");
            let r = match bases[i].replan(From::At(t), &changes) {
                Ok(ReplanOutcome::Safe(r)) => r,
                other => panic!("{what}: {other:?}"),
            };
            let rep = verify::verify_splice(old, &r.plan).unwrap();
            assert!(
                rep.ok(),
                "{what}: {:?} {:?}",
                rep.problems,
                rep.report.violations.first()
            );
            usize::from(r.plan.replan.as_ref().unwrap().slow_down.is_some())
        })
        .sum();
    eprintln!("feed overrides from cruise: {count} cases, all plans that keep every limit, {slow_downs} with a slow-down");
    assert!(
        slow_downs * 2 >= count,
        "most lower feeds from cruise need a slow-down"
    );
}

/// Whether a row that braking at the e-stop's deceleration from the state is said to
/// violate is one verify finds at the new plan's first sample (the state): its stop from
/// there for a margin or an actuator, the state itself for a speed.
fn brake_violation_found(
    tr: &planner::replan::Transition,
    plan: &Plan,
    rep: &verify::VerifyReport,
) -> bool {
    use planner::replan::LimitRow;
    let t0 = plan.samples[0].t;
    let at_state =
        |kind: &str| (rep.violations.iter()).any(|v| v.kind == kind && v.t <= t0 + 1e-12);
    tr.brake.iter().any(|b| match b.row {
        LimitRow::SLong | LimitRow::SLat => at_state("stop"),
        LimitRow::Torque(_) | LimitRow::JointAccel(_) => at_state("stop-torque"),
        LimitRow::ToolSpeed => at_state("tool-speed"),
        LimitRow::JointSpeed(_) => at_state("joint-speed"),
    })
}

/// (c) A feed override of 50 % on a stroke: at most twice the time (the original profile
/// at half speed and a quarter of the acceleration keeps every row: each is affine in
/// (s̈, ṡ²) and holds at rest), no faster than the stroke at the halved speed limit allows,
/// and every margin kept.
#[test]
fn half_feed_doubles_a_stroke_at_most() {
    let plan = planned("wall.yaml");
    let base = Base::new(&plan).unwrap();
    let v = plan.limits.tool_speed_m_s;
    // The stroke whose profile runs at the tool speed limit the longest.
    let (leg, l) = plan
        .legs
        .iter()
        .enumerate()
        .filter(|(_, l)| l.kind == LegKind::Stroke)
        .max_by_key(|(_, l)| {
            plan.samples[l.first_sample..l.end_sample]
                .iter()
                .filter(|s| s.sd > 0.99 * v)
                .count()
        })
        .unwrap();
    let run = &plan.samples[l.first_sample..l.end_sample];
    let at_limit = run.iter().filter(|s| s.sd > 0.99 * v).count() as f64 / run.len() as f64;
    assert!(
        at_limit > 0.8,
        "leg {leg}: only {at_limit} of it at the tool speed limit"
    );
    let t_old = l.end_t.unwrap() - l.start_t.unwrap();
    let changes = Changes {
        feed_percent: Some(50.0),
        ..Default::default()
    };
    let ReplanOutcome::Safe(r) = base.replan(From::At(l.start_t.unwrap()), &changes).unwrap()
    else {
        panic!("at rest, a lower feed is always admissible");
    };
    assert_eq!(r.plan.replan.as_ref().unwrap().first_leg, leg);
    let nl = &r.plan.legs[0];
    let t_new = nl.end_t.unwrap() - nl.start_t.unwrap();
    let length = run[run.len() - 1].s - run[0].s;
    let ratio = t_new / t_old;
    eprintln!(
        "feed 50 %: stroke {leg} ({length:.3} m) {t_old:.4} s → {t_new:.4} s, ratio {ratio:.4}"
    );
    assert!(t_new <= 2.0 * t_old * (1.0 + 1e-9), "{t_new} > 2 × {t_old}");
    assert!(
        t_new >= length / (0.5 * v),
        "faster than the halved speed limit allows"
    );
    assert!((1.6..=2.2).contains(&ratio), "{ratio}");
    let rep = verify::verify_splice(&plan, &r.plan).unwrap();
    assert!(
        rep.ok(),
        "{:?} {:?}",
        rep.problems,
        rep.report.violation_counts
    );
    assert!(rep.report.max_tool_speed_m_s <= 0.5 * v * (1.0 + 1e-6));
    let lambda = plan.limits.critical_percent;
    let s = &r.plan.summary;
    assert!(
        s.min_s_long.min(s.min_s_lat) >= lambda
            && s.min_stop_s_long.min(s.min_stop_s_lat) >= lambda
    );
}

/// (d) Resume after an emergency stop: at rest where the planned stop ends, when it ends.
#[test]
fn resume_starts_at_rest_where_the_stop_ends() {
    let plan = planned("ceiling.yaml");
    let base = Base::new(&plan).unwrap();
    // Mid-stroke, moving, far from the leg's end.
    let l = plan
        .legs
        .iter()
        .find(|l| l.kind == LegKind::Stroke && l.end_sample - l.first_sample > 100)
        .unwrap();
    let k = (l.first_sample + l.end_sample) / 2;
    let p = &plan.samples[k];
    assert!(p.sd > 0.0);
    let t = p.t + 0.3 * (plan.samples[k + 1].t - p.t);
    let ReplanOutcome::Safe(r) = base.replan(From::Resume(t), &Changes::default()).unwrap() else {
        panic!("resuming the plan's own stop is admissible");
    };
    let first = &r.plan.samples[0];
    assert_eq!(first.sd, 0.0);
    // The stop, computed here from the plan's time law alone: constant deceleration over
    // d_stop of tool travel (the tool moves |tool_velocity| / ṡ per metre of s).
    let (off, sd) = planner::interp::advance(p.sd, p.sdd, t - p.t);
    let gain = nalgebra::Vector3::from(p.tool_velocity).norm() / p.sd;
    let d = plan.limits.stop_distance_m / gain;
    assert!(
        (first.s - (p.s + off + d)).abs() < 1e-6,
        "{} vs {}",
        first.s,
        p.s + off + d
    );
    assert!(
        (first.t - (t + 2.0 * d / sd)).abs() < 1e-6,
        "{} vs {}",
        first.t,
        t + 2.0 * d / sd
    );
    let stop = r.stop.unwrap();
    assert!(stop.margins.min() >= plan.limits.critical_percent);
    let rep = verify::verify_splice(&plan, &r.plan).unwrap();
    assert!(
        rep.ok(),
        "{:?} {:?}",
        rep.problems,
        rep.report.violation_counts
    );
    // The rest of the stroke and every later leg are still there.
    assert_eq!(r.plan.legs.len(), plan.legs.len() - plan.samples[k].leg);
}

/// A force jump that puts the state past the line comes back as the typed transition.
#[test]
fn a_force_jump_at_speed_is_reported() {
    let plan = planned("stress.yaml");
    let base = Base::new(&plan).unwrap();
    let mut seen = None;
    for l in plan.legs.iter().filter(|l| l.kind == LegKind::Stroke) {
        let p = &plan.samples[(l.first_sample + l.end_sample) / 2];
        for f in [180.0, 250.0, 350.0, 500.0] {
            let changes = Changes {
                normal_force_n: Some(f),
                ..Default::default()
            };
            if let Ok(ReplanOutcome::UnsafeFromHere {
                transition,
                replanned,
            }) = base.replan(From::At(p.t), &changes)
            {
                if transition.worst_margin_percent < plan.limits.critical_percent {
                    seen = Some((transition, replanned));
                    break;
                }
            }
        }
        if seen.is_some() {
            break;
        }
    }
    let (tr, r) = seen.expect("some force jump on stress.yaml's strokes needs a transition");
    eprintln!("force jump: {tr:?}");
    assert_eq!(tr.kind, TransitionKind::BelowCritical);
    assert!(tr.relaxed_by_percent > 0.0);
    assert!(tr.transition_s > 0.0 && tr.samples >= 2);
    let rep = verify::verify_splice(&plan, &r.plan).unwrap();
    assert!(
        !rep.report.ok(),
        "verify must see what the transition reports"
    );
}

/// A lower friction coefficient mid-stroke on stress.yaml (the 1 000-pair run's one wrong
/// refusal): the ZMP stays far inside, but the category-1 stop from the state would need
/// 0.3 % more than a drive's torque. That is a transition with the actuator rows relaxed
/// as little as continues, reported with the torque it uses, not "unrecoverable".
#[test]
fn a_stop_over_a_torque_limit_is_a_reported_transition() {
    let plan = planned("stress.yaml");
    let base = Base::new(&plan).unwrap();
    let changes = Changes {
        friction_coefficient: Some(0.21742087709369093),
        ..Changes::default()
    };
    let (tr, r) = match base.replan(From::At(16.903623606137568), &changes) {
        Ok(ReplanOutcome::UnsafeFromHere {
            transition,
            replanned,
        }) => (transition, replanned),
        other => panic!("expected a transition, got {other:?}"),
    };
    eprintln!("friction drop: {tr:?}");
    assert_eq!(tr.kind, TransitionKind::BelowCritical);
    let lambda = plan.limits.critical_percent;
    // Only the actuators are short: the ZMP (and its stop) keep λ_DC.
    assert!(tr.worst_margin_percent > lambda && tr.worst_stop_margin_percent > lambda);
    assert!(tr.worst_actuator_use_percent > 100.0);
    assert!(tr.worst_actuator_use_percent <= 100.0 + tr.relaxed_by_percent + 1e-9);
    assert!(
        tr.relaxed_by_percent > 0.0 && tr.relaxed_by_percent < 2.0,
        "{tr:?}"
    );
    // verify (its own dynamics and stop law) sees the torque the transition reports, and
    // nothing else; every one of them in the transition and no larger than reported.
    let rep = verify::verify_splice(&plan, &r.plan).unwrap();
    assert!(rep.problems.is_empty(), "{:?}", rep.problems);
    assert!(!rep.report.violations.is_empty());
    let t_end = r.plan.samples[0].t + tr.transition_time_s;
    for v in &rep.report.violations {
        assert_eq!(v.kind, "stop-torque", "{v:?}");
        assert!(v.t <= t_end + 1e-9, "{v:?}");
        assert!(
            100.0 * v.value / v.limit <= tr.worst_actuator_use_percent + 1e-6,
            "{v:?}"
        );
    }
}

/// Bad changes name their field; times off the plan are refused.
#[test]
fn bad_inputs_are_refused_by_name() {
    let plan = planned("ceiling.yaml");
    let base = Base::new(&plan).unwrap();
    let bad = |c: Changes| match base.replan(From::At(1.0), &c) {
        Err(ReplanError::BadChange { field, .. }) => field,
        other => panic!("{other:?}"),
    };
    let none = Changes::default();
    for (c, field) in [
        (
            Changes {
                feed_percent: Some(0.0),
                ..none
            },
            "feed",
        ),
        (
            Changes {
                feed_percent: Some(150.0),
                ..none
            },
            "feed",
        ),
        (
            Changes {
                normal_force_n: Some(-1.0),
                ..none
            },
            "normal-force",
        ),
        (
            Changes {
                friction_coefficient: Some(f64::NAN),
                ..none
            },
            "friction",
        ),
        (
            Changes {
                disc_torque_nm: Some(f64::INFINITY),
                ..none
            },
            "disc-torque",
        ),
        (
            Changes {
                critical_percent: Some(120.0),
                ..none
            },
            "critical-percent",
        ),
        (
            Changes {
                stop_distance_m: Some(0.0),
                ..none
            },
            "stop-distance",
        ),
    ] {
        assert_eq!(bad(c), field);
    }
    assert!(matches!(
        base.replan(From::At(-1.0), &Changes::default()),
        Err(ReplanError::TimeOutside { .. })
    ));
    let end = plan.samples.last().unwrap().t;
    assert!(matches!(
        base.replan(From::At(end + 1.0), &Changes::default()),
        Err(ReplanError::TimeOutside { .. })
    ));
    assert!(matches!(
        base.replan(From::At(end), &Changes::default()),
        Err(ReplanError::NothingLeft { .. })
    ));
}

/// The stop query is the plan's own stop model: from a sample it gives the sample's stored
/// stop margins, and between samples verify's stop model agrees within its resolution.
#[test]
fn stop_query_matches_the_plans_stop_margins() {
    let plan = planned("wall.yaml");
    let base = Base::new(&plan).unwrap();
    let mut verify = verify::load(&plan).unwrap();
    let (mut moving, mut between) = (0, 0);
    for k in (1..plan.samples.len() - 1).step_by(37) {
        let p = &plan.samples[k];
        let q = base.stop_query(p.leg, p.s, p.sd).unwrap();
        let m = planner::plan::finite_margin;
        let (long, lat) = (m(q.margins.s_long), m(q.margins.s_lat));
        assert!(
            (long - p.stop_s_long).abs() <= 1e-9 && (lat - p.stop_s_lat).abs() <= 1e-9,
            "sample {k}: ({long}, {lat}) vs stored ({}, {})",
            p.stop_s_long,
            p.stop_s_lat
        );
        moving += usize::from(p.sd > 0.0);
        // Halfway to the next sample of the leg, against verify's stop model: it evaluates
        // its own points (0.5 points and 1 %, verify's resolution).
        let next = &plan.samples[k + 1];
        if next.leg == p.leg {
            let (s, sd) = (0.5 * (p.s + next.s), 0.5 * (p.sd + next.sd));
            let ours = base.stop_query(p.leg, s, sd).unwrap().margins.min();
            let theirs = verify::stop_query(&mut verify, &plan, p.leg, s, sd)
                .unwrap()
                .margins
                .min();
            assert!(
                (ours - theirs).abs() <= 0.5 + 0.01 * theirs.abs(),
                "between samples {k} and {}: {ours} vs verify's {theirs}",
                k + 1
            );
            between += 1;
        }
    }
    assert!(moving > 100 && between > 100, "{moving} {between}");
    assert!(base.stop_query(plan.legs.len(), 0.0, 0.1).is_err());
    assert!(base.stop_query(0, -5.0, 0.1).is_err());
}
