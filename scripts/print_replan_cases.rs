//! Prints the replans that tests/replan.rs (and the seeded one of tests/replan_skip.rs) make,
//! as `planner-cli replan` arguments: one case a line, `LABEL EXAMPLE ARGS...`.
//!
//! Not a test of anything: a generator for scripts/replan-cases.txt, meant to be copied into
//! crates/planner/tests/ of the reference revision and run with
//! `REPLAN_CASES_OUT=FILE cargo test --release -p planner --test print_replan_cases`.
//! Every draw below repeats the test's own code in the test's order, so the same seeds give
//! the same cases.
mod common;

use std::fmt::Write as _;

use planner::path::LegKind;
use planner::replan::{Base, Changes, From, ReplanOutcome, Skip};
use planner::Plan;
use rand::{Rng, SeedableRng};

fn planned(name: &str) -> Plan {
    planner::plan(&common::scenario(name, &[])).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The CLI flags of a replan (`{}` prints the shortest text that parses back to the same f64).
fn args(from: From, c: &Changes) -> String {
    let mut o = String::new();
    match from {
        From::At(t) => write!(o, "--at-time {t}").unwrap(),
        From::Resume(t) => write!(o, "--at-time {t} --resume").unwrap(),
        From::State { .. } => unreachable!("the tests replan from instants only"),
    }
    let flags = [
        ("--feed", c.feed_percent),
        ("--normal-force", c.normal_force_n),
        ("--friction", c.friction_coefficient),
        ("--disc-torque", c.disc_torque_nm),
        ("--critical-percent", c.critical_percent),
        ("--stop-distance", c.stop_distance_m),
    ];
    for (flag, v) in flags {
        if let Some(v) = v {
            write!(o, " {flag} {v}").unwrap();
        }
    }
    match c.skip {
        None => {}
        Some(Skip::NextPass) => o.push_str(" --skip next-pass"),
        Some(Skip::NextSubPath) => o.push_str(" --skip next-sub-path"),
    }
    o
}

fn line(out: &mut String, label: &str, name: &str, from: From, c: &Changes) {
    writeln!(out, "{label} {name} {}", args(from, c)).unwrap();
}

/// replan.rs (a): samples spread over each plan and both ends of a few legs, no change.
fn no_change(out: &mut String) {
    for name in common::EXAMPLES {
        let plan = planned(name);
        let n = plan.samples.len();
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
            line(
                out,
                &format!("no-change/sample-{k}"),
                name,
                From::At(t),
                &Changes::default(),
            );
        }
    }
}

/// replan.rs: random_changes, verbatim.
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

/// replan.rs (b): the default 200 pairs from seed 13.
fn seeded(out: &mut String) {
    let pairs = 200;
    let plans: Vec<(&str, Plan)> = common::EXAMPLES.iter().map(|n| (*n, planned(n))).collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(13);
    for k in 0..pairs {
        let i = k % plans.len();
        let plan = &plans[i].1;
        let t_end = plan.samples.last().unwrap().t;
        let t = rng.gen_range(0.0..t_end * 0.98);
        let from = if rng.gen_bool(0.2) {
            From::Resume(t)
        } else {
            From::At(t)
        };
        let c = random_changes(&mut rng, plan);
        line(out, &format!("seed-13/pair-{k}"), plans[i].0, from, &c);
    }
}

/// replan.rs (c): feed 50 % from the start of wall's longest stroke at the speed limit.
fn half_feed(out: &mut String) {
    let plan = planned("wall.yaml");
    let v = plan.limits.tool_speed_m_s;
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
    let c = Changes {
        feed_percent: Some(50.0),
        ..Default::default()
    };
    line(
        out,
        &format!("half-feed/leg-{leg}"),
        "wall.yaml",
        From::At(l.start_t.unwrap()),
        &c,
    );
}

/// replan.rs (d): resume after a stop mid-stroke on ceiling.
fn resume(out: &mut String) {
    let plan = planned("ceiling.yaml");
    let l = plan
        .legs
        .iter()
        .find(|l| l.kind == LegKind::Stroke && l.end_sample - l.first_sample > 100)
        .unwrap();
    let k = (l.first_sample + l.end_sample) / 2;
    let p = &plan.samples[k];
    let t = p.t + 0.3 * (plan.samples[k + 1].t - p.t);
    line(
        out,
        "resume/mid-stroke",
        "ceiling.yaml",
        From::Resume(t),
        &Changes::default(),
    );
}

/// replan.rs: the force-jump search on stress's strokes, every replan it makes.
fn force_jump(out: &mut String) {
    let plan = planned("stress.yaml");
    let base = Base::new(&plan).unwrap();
    'legs: for (leg, l) in plan.legs.iter().enumerate() {
        if l.kind != LegKind::Stroke {
            continue;
        }
        let p = &plan.samples[(l.first_sample + l.end_sample) / 2];
        for f in [180.0, 250.0, 350.0, 500.0] {
            let c = Changes {
                normal_force_n: Some(f),
                ..Default::default()
            };
            line(
                out,
                &format!("force-jump/leg-{leg}-force-{f}"),
                "stress.yaml",
                From::At(p.t),
                &c,
            );
            if let Ok(ReplanOutcome::UnsafeFromHere { transition, .. }) =
                base.replan(From::At(p.t), &c)
            {
                if transition.worst_margin_percent < plan.limits.critical_percent {
                    break 'legs;
                }
            }
        }
    }
}

/// replan.rs: the friction drop, and the refused inputs.
fn fixed(out: &mut String) {
    let c = Changes {
        friction_coefficient: Some(0.21742087709369093),
        ..Changes::default()
    };
    line(
        out,
        "friction-drop",
        "stress.yaml",
        From::At(16.903623606137568),
        &c,
    );
    let none = Changes::default();
    let bad = [
        Changes {
            feed_percent: Some(0.0),
            ..none
        },
        Changes {
            feed_percent: Some(150.0),
            ..none
        },
        Changes {
            normal_force_n: Some(-1.0),
            ..none
        },
        Changes {
            friction_coefficient: Some(f64::NAN),
            ..none
        },
        Changes {
            disc_torque_nm: Some(f64::INFINITY),
            ..none
        },
        Changes {
            critical_percent: Some(120.0),
            ..none
        },
        Changes {
            stop_distance_m: Some(0.0),
            ..none
        },
    ];
    for (k, c) in bad.iter().enumerate() {
        line(
            out,
            &format!("refused/change-{k}"),
            "ceiling.yaml",
            From::At(1.0),
            c,
        );
    }
    let end = planned("ceiling.yaml").samples.last().unwrap().t;
    for (what, t) in [("before", -1.0), ("after", end + 1.0), ("at-end", end)] {
        line(
            out,
            &format!("refused/time-{what}"),
            "ceiling.yaml",
            From::At(t),
            &none,
        );
    }
}

/// replan_skip.rs: random_skips_verify_or_say_why, seed 15.
fn seeded_skips(out: &mut String) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(15);
    for name in common::EXAMPLES {
        let old = planned(name);
        let strokes: Vec<usize> = (0..old.legs.len())
            .filter(|&l| old.legs[l].kind == LegKind::Stroke)
            .collect();
        for k in 0..6 {
            let l = &old.legs[strokes[rng.gen_range(0..strokes.len())]];
            let t = rng.gen_range(l.start_t.unwrap()..l.end_t.unwrap());
            let mut c = Changes {
                skip: Some(if rng.gen_bool(0.5) {
                    Skip::NextPass
                } else {
                    Skip::NextSubPath
                }),
                ..Changes::default()
            };
            if rng.gen_bool(0.3) {
                c.normal_force_n = Some(old.process.normal_force_n * rng.gen_range(0.5..1.2));
            }
            let from = if rng.gen_bool(0.2) {
                From::Resume(t)
            } else {
                From::At(t)
            };
            line(out, &format!("skip-seed-15/{k}"), name, from, &c);
        }
    }
}

#[test]
fn print_replan_cases() {
    let Ok(path) = std::env::var("REPLAN_CASES_OUT") else {
        eprintln!("REPLAN_CASES_OUT not set: nothing written");
        return;
    };
    let mut out = String::new();
    no_change(&mut out);
    seeded(&mut out);
    half_feed(&mut out);
    resume(&mut out);
    force_jump(&mut out);
    fixed(&mut out);
    seeded_skips(&mut out);
    std::fs::write(&path, out).unwrap();
}
