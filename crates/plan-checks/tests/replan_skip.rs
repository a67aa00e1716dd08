//! Skipping the rest of a pass or sub-path in a replan (issue 13): the new plan brakes to
//! rest on the stroke, lifts off, goes on above the next pass (or sub-path) and continues
//! the original from there; verify checks the splice (the old joint path under every kept
//! sample, added air legs joining at rest) and the new plan's own limits, collisions and
//! clearance; what is skipped is reported.
mod common;

use planner::path::LegKind;
use planner::probe::Exclusion;
use planner::replan::{Base, Changes, From, ReplanError, ReplanOutcome, Skip};
use planner::Plan;
use rand::{Rng, SeedableRng};

fn skip(s: Skip) -> Changes {
    Changes {
        skip: Some(s),
        ..Changes::default()
    }
}

/// The skip `s` of `old` from instant `t`: a safe remainder that verifies as its splice.
fn verified_skip(sc: &planner::Scenario, old: &Plan, base: &Base, t: f64, s: Skip) -> Plan {
    let r = match base.replan_skipping(&sc.model, &sc.problem, From::At(t), &skip(s)) {
        Ok(ReplanOutcome::Safe(r)) => r,
        other => panic!("{other:?}"),
    };
    let rep = verify::verify_splice(old, &r.plan).unwrap();
    assert!(
        rep.ok(),
        "{:?} {:?}",
        rep.problems,
        rep.report.violations.first()
    );
    r.plan
}

/// verify notices a skip replan `new` of `old` that hides what it skips.
fn assert_hiding_the_skip_is_caught(old: &Plan, new: &Plan) {
    let mut hidden = new.clone();
    hidden.uncovered.retain(|u| u.reason != Exclusion::Skipped);
    let rep = verify::verify_splice(old, &hidden).unwrap();
    assert!(
        rep.problems.iter().any(|p| p.contains("skipped")),
        "{:?}",
        rep.problems
    );
}

fn skipped_area(p: &Plan) -> f64 {
    p.uncovered
        .iter()
        .filter(|u| u.reason == Exclusion::Skipped)
        .map(|u| u.area_m2)
        .sum()
}

/// The demo wall, 2 s into its first stroke: the next pass follows after the air move; the
/// rest of stroke 0 is reported as skipped, as long as the stroke's rest times the spacing.
#[test]
fn skipping_to_the_next_pass_continues_there_and_reports_the_rest() {
    let sc = common::scenario("wall.yaml", &[]);
    let old = sc.solve().map(planner::Trajectory::into_plan).unwrap();
    let base = Base::new(&old).unwrap();
    let new = &verified_skip(&sc, &old, &base, 2.0, Skip::NextPass);
    // Stroke 0 cut, the air legs, then the original from stroke 2 (the pass after step 1).
    let map = &new.replan.as_ref().unwrap().legs_of_original;
    assert_eq!(map[0], Some(0));
    let added = map
        .iter()
        .take_while(|m| m.is_none() || **m == Some(0))
        .count()
        - 1;
    assert!(added >= 3, "{map:?}");
    assert_eq!(new.legs[1].kind, LegKind::Air);
    assert_eq!(new.legs[added].kind, LegKind::Air);
    assert_eq!(map[added + 1], Some(2));
    assert_eq!(map.len(), added + 1 + old.legs.len() - 2);
    // The cut stroke ends at rest, short of the old one's end; the area left is reported.
    let cut = &new.samples[new.legs[0].end_sample - 1];
    let old_end = &old.samples[old.legs[0].end_sample - 1];
    assert_eq!(cut.sd, 0.0);
    assert!(cut.s < old_end.s);
    let spacing = old.path.disc_diameter_m - old.path.overlap_m;
    let length = (nalgebra::Vector3::from(old_end.tool_position)
        - nalgebra::Vector3::from(cut.tool_position))
    .norm();
    assert!((skipped_area(new) - length * spacing).abs() < 1e-12);
    let grown = new.summary.uncovered_area_m2 - old.summary.uncovered_area_m2;
    assert!((grown - skipped_area(new)).abs() < 1e-12);
    // verify notices a skip that hides what it skips, or that claims an old leg it is not.
    assert_hiding_the_skip_is_caught(&old, new);
    let mut misnamed = new.clone();
    misnamed.replan.as_mut().unwrap().legs_of_original[1] = Some(1);
    let rep = verify::verify_splice(&old, &misnamed).unwrap();
    assert!(!rep.problems.is_empty());
    // The braking from 0.25 m/s: short (rest within a few cm), and the rest is quicker.
    assert!(
        cut.s - new.samples[0].s < 0.05,
        "{} m",
        cut.s - new.samples[0].s
    );
    let old_rest = old.samples.last().unwrap().t - 2.0;
    assert!(new.summary.duration_s < old_rest);
}

/// stress.yaml has two sub-paths: skipping sub-path 0 from its first stroke goes on with
/// the first stroke of sub-path 1, every stroke between reported as skipped; skipping the
/// last sub-path retracts and ends there.
#[test]
fn skipping_a_sub_path_goes_on_with_the_next_or_retracts() {
    let sc = common::scenario("stress.yaml", &[]);
    let old = sc.solve().map(planner::Trajectory::into_plan).unwrap();
    let base = Base::new(&old).unwrap();
    let t_in = |leg: usize| {
        let l = &old.legs[leg];
        0.5 * (l.start_t.unwrap() + l.end_t.unwrap())
    };
    let strokes_of = |sp: usize| {
        (0..old.legs.len())
            .filter(|&l| old.legs[l].sub_path == sp && old.legs[l].kind == LegKind::Stroke)
            .collect::<Vec<_>>()
    };
    let (first, last) = (strokes_of(0), strokes_of(1));
    assert!(!first.is_empty() && !last.is_empty());
    let to_next = match base.replan_skipping(
        &sc.model,
        &sc.problem,
        From::At(t_in(first[0])),
        &skip(Skip::NextSubPath),
    ) {
        Ok(o) => o.replanned().plan.clone(),
        Err(e) => panic!("{e}"),
    };
    let rep = verify::verify_splice(&old, &to_next).unwrap();
    assert!(
        rep.ok(),
        "{:?} {:?}",
        rep.problems,
        rep.report.violations.first()
    );
    // The original's transfers (or its approach) into sub-path 1 are where it goes on.
    let map = &to_next.replan.as_ref().unwrap().legs_of_original;
    let resumed = map.iter().flatten().nth(1).copied().unwrap();
    assert!(
        resumed > *first.last().unwrap() && resumed <= last[0],
        "{map:?}"
    );
    assert!(map.iter().flatten().any(|&l| l == last[0]), "{map:?}");
    // Skipped: the cut stroke's rest and every later stroke of sub-path 0, each its length
    // times the pass spacing.
    let tool = |i: usize| nalgebra::Vector3::from(old.samples[i].tool_position);
    let length =
        |l: usize| (tool(old.legs[l].end_sample - 1) - tool(old.legs[l].first_sample)).norm();
    let cut = &to_next.samples[to_next.legs[0].end_sample - 1];
    let rest = (tool(old.legs[first[0]].end_sample - 1)
        - nalgebra::Vector3::from(cut.tool_position))
    .norm();
    let spacing = old.path.disc_diameter_m - old.path.overlap_m;
    let expected = (rest + first[1..].iter().map(|&l| length(l)).sum::<f64>()) * spacing;
    assert!(
        (skipped_area(&to_next) - expected).abs() < 1e-9,
        "{} vs {expected}",
        skipped_area(&to_next)
    );
    // From the last sub-path: a retract and nothing after it.
    let at = t_in(last[1]);
    let ended = base
        .replan_skipping(
            &sc.model,
            &sc.problem,
            From::At(at),
            &skip(Skip::NextSubPath),
        )
        .unwrap()
        .replanned()
        .plan
        .clone();
    let rep = verify::verify_splice(&old, &ended).unwrap();
    assert!(
        rep.ok(),
        "{:?} {:?}",
        rep.problems,
        rep.report.violations.first()
    );
    assert_eq!(ended.legs.len(), 2);
    assert_eq!(ended.legs[1].kind, LegKind::Air);
    let end = ended.samples.last().unwrap();
    assert!(!end.contact && end.sd == 0.0);
    // Next pass from the last pass of the plan is the same: nothing is left to go on with.
    let last_leg = *last.last().unwrap();
    let also = base
        .replan_skipping(
            &sc.model,
            &sc.problem,
            From::At(t_in(last_leg)),
            &skip(Skip::NextPass),
        )
        .unwrap();
    assert_eq!(also.replanned().plan.legs.len(), 2);
}

/// A skip from where there is nothing to skip, or without the scenario, is refused by name.
#[test]
fn a_skip_off_a_stroke_or_without_the_scenario_is_refused() {
    let sc = common::scenario("stress.yaml", &[]);
    let old = sc.solve().map(planner::Trajectory::into_plan).unwrap();
    let base = Base::new(&old).unwrap();
    let air = old
        .legs
        .iter()
        .position(|l| l.kind == LegKind::Air)
        .unwrap();
    let l = &old.legs[air];
    let t = 0.5 * (l.start_t.unwrap() + l.end_t.unwrap());
    match base.replan_skipping(&sc.model, &sc.problem, From::At(t), &skip(Skip::NextPass)) {
        Err(ReplanError::Skip(why)) => assert!(why.contains("can be skipped"), "{why}"),
        other => panic!("{other:?}"),
    }
    match base.replan(From::At(1.0), &skip(Skip::NextPass)) {
        Err(ReplanError::SkipNeedsScenario) => {}
        other => panic!("{other:?}"),
    }
    let other = common::scenario("ceiling.yaml", &[]);
    match base.replan_skipping(
        &other.model,
        &other.problem,
        From::At(1.0),
        &skip(Skip::NextPass),
    ) {
        Err(ReplanError::Skip(why)) => assert!(why.contains("not the plan's"), "{why}"),
        other => panic!("{other:?}"),
    }
}

/// The demo wall with blended corners (one grind leg per sub-path): skipping to the next
/// pass from the middle of stroke 0 brakes on the grind leg, lifts off and lands on the same
/// leg at the start of stroke 1; only the rest of stroke 0 is skipped. Skipping the
/// sub-path goes on with the next one; verify accepts both and notices a hidden skip.
#[test]
fn a_blended_plan_skips_within_its_grind_leg() {
    let sc = common::scenario("wall.yaml", &common::EVEN);
    let old = sc.solve().map(planner::Trajectory::into_plan).unwrap();
    assert_eq!(old.legs[0].kind, LegKind::Grind);
    let pieces = &old.legs[0].pieces;
    let strokes: Vec<_> = pieces
        .iter()
        .filter(|p| p.kind == LegKind::Stroke)
        .collect();
    let base = Base::new(&old).unwrap();
    // Halfway along stroke 0.
    let mid = 0.5 * (strokes[0].s_start + strokes[0].s_end);
    let k = old.samples.partition_point(|p| p.s < mid);
    let new = &verified_skip(&sc, &old, &base, old.samples[k].t, Skip::NextPass);
    let map = &new.replan.as_ref().unwrap().legs_of_original;
    let again = map.iter().rposition(|m| *m == Some(0)).unwrap();
    assert!(
        again > 1 && map[1..again].iter().all(Option::is_none),
        "{map:?}"
    );
    // It lands on the first sample of stroke 1 and keeps the grind leg's later pieces.
    let landing = &new.samples[new.legs[again].first_sample];
    assert!(landing.s >= strokes[1].s_start && landing.s < strokes[1].s_start + 1e-3);
    assert_eq!(landing.sd, 0.0);
    assert_eq!(new.legs[again].pieces[0].kind, LegKind::Stroke);
    assert_eq!(new.legs[again].pieces[0].pass, strokes[1].pass);
    // Skipped: the rest of stroke 0 from where it came to rest, times the spacing.
    let cut = &new.samples[new.legs[0].end_sample - 1];
    assert_eq!(cut.sd, 0.0);
    let end0 = old.samples.partition_point(|p| p.s <= strokes[0].s_end) - 1;
    let length = (nalgebra::Vector3::from(old.samples[end0].tool_position)
        - nalgebra::Vector3::from(cut.tool_position))
    .norm();
    let spacing = old.path.disc_diameter_m - old.path.overlap_m;
    assert!(
        (skipped_area(new) - length * spacing).abs() < 1e-12,
        "{}",
        skipped_area(new)
    );
    assert_hiding_the_skip_is_caught(&old, new);
    // The sub-path: every stroke piece after the rest is skipped, the plan goes on with the
    // next grind leg.
    let sub = &verified_skip(&sc, &old, &base, old.samples[k].t, Skip::NextSubPath);
    let skipped = sub
        .uncovered
        .iter()
        .filter(|u| u.reason == Exclusion::Skipped)
        .count();
    assert_eq!(skipped, strokes.len());
    let map = &sub.replan.as_ref().unwrap().legs_of_original;
    assert!(map
        .iter()
        .flatten()
        .any(|&l| l > 0 && old.legs[l].kind == LegKind::Grind));
}

/// Random instants on the strokes (or grind legs) of every bundled plan, as it is and with
/// blended corners, each skip kind, with a changed force now and then: each gives a spliced
/// plan verify accepts, or a typed refusal.
#[test]
fn random_skips_verify_or_say_why() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(15);
    let (mut ok, mut refused) = (0, 0);
    let edits: [&[(&str, &str)]; 2] = [&[], &common::EVEN];
    for (name, edit) in common::EXAMPLES.iter().flat_map(|n| edits.map(|e| (n, e))) {
        let sc = common::scenario(name, edit);
        let old = sc.solve().map(planner::Trajectory::into_plan).unwrap();
        let base = Base::new(&old).unwrap();
        let strokes: Vec<usize> = (0..old.legs.len())
            .filter(|&l| matches!(old.legs[l].kind, LegKind::Stroke | LegKind::Grind))
            .collect();
        for _ in 0..4 {
            let l = &old.legs[strokes[rng.gen_range(0..strokes.len())]];
            let t = rng.gen_range(l.start_t.unwrap()..l.end_t.unwrap());
            let mut changes = skip(if rng.gen_bool(0.5) {
                Skip::NextPass
            } else {
                Skip::NextSubPath
            });
            if rng.gen_bool(0.3) {
                changes.normal_force_n = Some(old.process.normal_force_n * rng.gen_range(0.5..1.2));
            }
            let from = if rng.gen_bool(0.2) {
                From::Resume(t)
            } else {
                From::At(t)
            };
            let what = format!("{name} {from:?} {changes:?}");
            match base.replan_skipping(&sc.model, &sc.problem, from, &changes) {
                Ok(ReplanOutcome::Safe(r)) => {
                    let rep = verify::verify_splice(&old, &r.plan).unwrap();
                    assert!(
                        rep.ok(),
                        "{what}: {:?} {:?}",
                        rep.problems,
                        rep.report.violations.first()
                    );
                    ok += 1;
                }
                Ok(ReplanOutcome::UnsafeFromHere { replanned, .. }) => {
                    let rep = verify::verify_splice(&old, &replanned.plan).unwrap();
                    assert!(rep.problems.is_empty(), "{what}: {:?}", rep.problems);
                    ok += 1;
                }
                Err(
                    e @ (ReplanError::Skip(_)
                    | ReplanError::Infeasible { .. }
                    | ReplanError::NothingLeft { .. }),
                ) => {
                    eprintln!("{what}: {e}");
                    refused += 1;
                }
                Err(e) => panic!("{what}: {e}"),
            }
        }
    }
    eprintln!("random skips: {ok} planned and verified, {refused} refused with a reason");
    let draws = 2 * 4 * common::EXAMPLES.len();
    assert!(ok >= draws * 2 / 3, "{ok} of {draws}");
}
