//! Verify's own removal raster and its rest check on planned and tampered plans: every
//! bundled example agrees with its reported removal (uniform and Preston) and rests only
//! where it may; a plan with a rest inserted mid-stroke, a pass deleted or a stroke ground
//! twice, its summary left as written, fails with the kind named.
mod common;

use common::scenario;
use planner::path::LegKind;
use planner::Plan;
use verify::removal::Influence;
use verify::VerifyReport;

fn planned(name: &str, edit: &[(&str, &str)]) -> Plan {
    scenario(name, edit)
        .solve()
        .map(planner::Trajectory::into_plan)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The ground example with Preston's influence.
const PRESTON: (&str, &str) = (
    "tool:\n  overlap_m: 0.04",
    "tool:\n  influence: preston\n  overlap_m: 0.04",
);

/// Verify's removal areas agree with the plan's within the tolerance, and nothing of the
/// removal or the rests is flagged.
fn assert_removal_agrees(name: &str, rep: &VerifyReport) {
    let check = rep
        .removal
        .as_ref()
        .unwrap_or_else(|| panic!("{name}: not checked"));
    assert!(check.figures.is_some(), "{name}: {:?}", check.problem);
    assert_eq!(check.areas.len(), 5);
    for a in &check.areas {
        assert!(
            a.difference_m2() <= check.tolerance_m2,
            "{name}: {} {} vs {} (tolerance {})",
            a.class,
            a.verify_m2,
            a.plan_m2,
            check.tolerance_m2
        );
    }
    let flagged: Vec<&String> = rep
        .violation_counts
        .keys()
        .filter(|k| k.starts_with("removal-") || *k == "rest-in-contact")
        .collect();
    assert!(flagged.is_empty(), "{name}: {flagged:?}");
}

#[test]
fn bundled_examples_agree_with_their_removal_and_rest_only_where_they_may() {
    for name in common::EXAMPLES
        .iter()
        .copied()
        .chain(["wall-polygon.yaml"])
    {
        let plan = planned(name, &[]);
        assert_eq!(plan.limits.corner_tolerance_m, 0.0, "{name}");
        let rep = verify::verify(&plan).unwrap();
        assert_removal_agrees(name, &rep);
        let f = rep.removal.as_ref().unwrap().figures.as_ref().unwrap();
        assert_eq!(f.influence, Influence::Uniform);
        assert!(f.cleared_m2 > 0.5 * f.region_m2, "{name}: {f:?}");
    }
}

#[test]
fn a_preston_plan_agrees_with_its_removal() {
    let plan = planned("ground.yaml", &[PRESTON]);
    assert_eq!(
        plan.summary.removal.as_ref().unwrap().influence,
        Influence::Preston
    );
    let rep = verify::verify(&plan).unwrap();
    assert!(rep.ok(), "{:?}", rep.violation_counts);
    assert_removal_agrees("ground, Preston", &rep);
    let f = rep.removal.as_ref().unwrap().figures.as_ref().unwrap();
    assert_eq!(f.influence, Influence::Preston);
    // The same motion measured uniformly clears another area: the influence is applied.
    let uniform = verify::removal::measure(&plan, Influence::Uniform, f.targets).unwrap();
    assert!(
        (uniform.cleared_m2 - f.cleared_m2).abs() > 0.01,
        "{uniform:?} vs {f:?}"
    );
}

/// A whole stroke in the middle of the plan: of the longest strokes, the one nearest the
/// middle leg.
fn middle_stroke(plan: &Plan) -> usize {
    let len = |k: usize| plan.legs[k].end_sample - plan.legs[k].first_sample;
    let middle = plan.legs.len() / 2;
    (0..plan.legs.len())
        .filter(|&k| plan.legs[k].kind == LegKind::Stroke)
        .max_by_key(|&k| (len(k), std::cmp::Reverse(k.abs_diff(middle))))
        .unwrap()
}

/// Shifts every instant from sample `from` on by `dt` (samples, leg rest instants, the
/// duration), keeping the times monotone.
fn delay_from(plan: &mut Plan, from: usize, dt: f64) {
    let t0 = plan.samples[from].t;
    for s in &mut plan.samples[from..] {
        s.t += dt;
    }
    for leg in &mut plan.legs {
        for t in [&mut leg.start_t, &mut leg.end_t].into_iter().flatten() {
            if *t > t0 || (*t == t0 && leg.first_sample >= from) {
                *t += dt;
            }
        }
    }
    plan.summary.duration_s += dt;
}

/// Inserts `copies` before sample `at`: into leg `leg`, or as a new leg after it (the later
/// samples' legs renumbered), the legs' sample ranges moved along.
fn insert_samples(
    plan: &mut Plan,
    at: usize,
    copies: Vec<planner::Sample>,
    leg: usize,
    new_leg: bool,
) {
    let n = copies.len();
    let later: Vec<planner::Sample> = plan.samples.split_off(at);
    plan.samples.extend(copies);
    plan.samples.extend(later);
    if new_leg {
        for s in &mut plan.samples[at + n..] {
            s.leg += 1;
        }
        let mut info = plan.legs[leg].clone();
        info.first_sample = at;
        info.end_sample = at + n;
        info.start_t = Some(plan.samples[at].t);
        info.end_t = Some(plan.samples[at + n - 1].t);
        plan.legs.insert(leg + 1, info);
        for l in &mut plan.legs[leg + 2..] {
            l.first_sample += n;
            l.end_sample += n;
        }
    } else {
        plan.legs[leg].end_sample += n;
        for l in &mut plan.legs[leg + 1..] {
            l.first_sample += n;
            l.end_sample += n;
        }
    }
    plan.summary.sample_count = plan.samples.len();
    plan.summary.legs = plan.legs.len();
}

fn kinds(rep: &VerifyReport) -> Vec<&str> {
    rep.violation_counts.keys().map(String::as_str).collect()
}

fn removal_flags(rep: &VerifyReport) -> String {
    let check = rep.removal.as_ref().unwrap();
    format!(
        "{:?}; tolerance {}; map {:?}",
        check
            .areas
            .iter()
            .map(|a| (a.class, a.verify_m2, a.plan_m2))
            .collect::<Vec<_>>(),
        check.tolerance_m2,
        check.map
    )
}

/// The plans tampered with: the demo wall and the small floor.
const TAMPERED: [&str; 2] = ["wall.yaml", "ground.yaml"];

#[test]
fn a_rest_inserted_mid_stroke_fails_as_a_rest_in_contact_and_in_the_removal() {
    for name in TAMPERED {
        rest_mid_stroke(name);
    }
}

fn rest_mid_stroke(name: &str) {
    let plan = planned(name, &[]);
    assert_eq!(plan.limits.corner_tolerance_m, 0.0);
    let mut tampered = plan.clone();
    let leg = middle_stroke(&plan);
    let l = &plan.legs[leg];
    let mid = (l.first_sample + l.end_sample) / 2;
    // The disc stops at `mid` and stays 0.5 s: the sample at rest, then its copy 0.5 s on.
    let s = &mut tampered.samples[mid];
    s.sd = 0.0;
    for v in s.qd.iter_mut().chain(s.qdd.iter_mut()) {
        *v = 0.0;
    }
    s.tool_velocity = [0.0; 3];
    let rest = tampered.samples[mid].clone();
    delay_from(&mut tampered, mid + 1, 0.5);
    let mut copy = rest;
    copy.t += 0.5;
    insert_samples(&mut tampered, mid + 1, vec![copy], leg, false);
    let rep = verify::verify(&tampered).unwrap();
    println!("{name}, rest: {:?}: {}", kinds(&rep), removal_flags(&rep));
    let found = kinds(&rep);
    assert!(found.contains(&"rest-in-contact"), "{name}: {found:?}");
    // A rest changes at most a disc's area, less than the pieces' boundary band: the map
    // check finds the over-ground spot the plan's map does not have.
    assert!(
        found.contains(&"removal-map-over"),
        "{name}: {found:?}: {}",
        removal_flags(&rep)
    );
    let at: Vec<usize> = rep
        .violations
        .iter()
        .filter(|v| v.kind == "rest-in-contact")
        .map(|v| v.sample)
        .collect();
    assert_eq!(at, [mid, mid + 1]);
}

#[test]
fn a_deleted_pass_fails_the_cleared_map_and_area() {
    for name in TAMPERED {
        deleted_pass(name);
    }
}

fn deleted_pass(name: &str) {
    let plan = planned(name, &[]);
    let mut tampered = plan.clone();
    let l = &plan.legs[middle_stroke(&plan)];
    for s in &mut tampered.samples[l.first_sample..l.end_sample] {
        s.contact = false;
    }
    let rep = verify::verify(&tampered).unwrap();
    println!(
        "{name}, deleted pass: {:?}: {}",
        kinds(&rep),
        removal_flags(&rep)
    );
    let found = kinds(&rep);
    let why = format!("{name}: {found:?}: {}", removal_flags(&rep));
    // Where the pass was, verify finds under-ground cells the plan's map calls cleared.
    assert!(found.contains(&"removal-map-under"), "{why}");
    let check = rep.removal.as_ref().unwrap();
    let cleared = check.areas.iter().find(|a| a.class == "cleared").unwrap();
    assert!(cleared.plan_m2 - cleared.verify_m2 > 0.05, "{why}");
    // The area check flags the cleared area exactly when it is off by more than the
    // pieces' boundary band (on the floor; the wall's band is wider than one pass's loss).
    assert_eq!(
        found.contains(&"removal-cleared"),
        cleared.difference_m2() > check.tolerance_m2,
        "{why}"
    );
    if name == "ground.yaml" {
        assert!(found.contains(&"removal-cleared"), "{why}");
    }
}

#[test]
fn a_stroke_ground_twice_fails_the_over_ground_map() {
    for name in TAMPERED {
        stroke_twice(name);
    }
}

fn stroke_twice(name: &str) {
    let plan = planned(name, &[]);
    let mut tampered = plan.clone();
    let leg = middle_stroke(&plan);
    let l = &plan.legs[leg];
    let (first, end) = (l.first_sample, l.end_sample);
    let (t_len, s_len) = (
        plan.samples[end - 1].t - plan.samples[first].t,
        plan.samples[end - 1].s - plan.samples[first].s,
    );
    // The stroke again from its start, right where it ended (a jump at rest, taking no time).
    let copies: Vec<planner::Sample> = plan.samples[first..end]
        .iter()
        .map(|s| {
            let mut c = s.clone();
            c.t += t_len;
            c.s += s_len;
            c.leg += 1;
            c
        })
        .collect();
    delay_from(&mut tampered, end, t_len);
    for s in &mut tampered.samples[end..] {
        s.s += s_len;
    }
    insert_samples(&mut tampered, end, copies, leg, true);
    let rep = verify::verify(&tampered).unwrap();
    println!("{name}, twice: {:?}: {}", kinds(&rep), removal_flags(&rep));
    let found = kinds(&rep);
    let why = format!("{name}: {found:?}: {}", removal_flags(&rep));
    // Along the stroke, verify finds over-ground cells the plan's map calls cleared.
    assert!(found.contains(&"removal-map-over"), "{why}");
    let check = rep.removal.as_ref().unwrap();
    let over = check.areas.iter().find(|a| a.class == "over").unwrap();
    assert!(over.verify_m2 - over.plan_m2 > 0.04, "{why}");
    // The area check flags it exactly when the over-ground area is off by more than the
    // pieces' boundary band.
    assert_eq!(
        found.contains(&"removal-over"),
        over.difference_m2() > check.tolerance_m2,
        "{why}"
    );
}

#[test]
fn a_replanned_remainder_has_no_removal_to_check() {
    let mut plan = planned("ground.yaml", &[]);
    plan.summary.removal = None;
    let rep = verify::verify(&plan).unwrap();
    assert!(
        rep.ok() && rep.removal.is_none(),
        "{:?}",
        rep.violation_counts
    );
}

#[test]
fn a_summary_that_inflates_its_pieces_is_flagged() {
    let plan = planned("ground.yaml", &[]);
    let mut tampered = plan.clone();
    let removal = tampered.summary.removal.as_mut().unwrap();
    // Ten times the outline of the first piece: the tolerance would grow with it.
    let ring = removal.pieces[0].rings[0].clone();
    for _ in 0..10 {
        removal.pieces[0]
            .rings
            .push(ring.iter().rev().copied().collect());
    }
    let rep = verify::verify(&tampered).unwrap();
    assert!(kinds(&rep).contains(&"removal-pieces"), "{:?}", kinds(&rep));
}

#[test]
fn blended_plans_rest_only_where_they_land_and_the_demo_wall_grinds_evenly() {
    for name in [
        "wall.yaml",
        "ceiling.yaml",
        "ground.yaml",
        "wall-v2.yaml",
        "stress.yaml",
    ] {
        let plan = planned(name, &common::EVEN);
        assert!(
            plan.legs
                .iter()
                .any(|l| l.kind == LegKind::Grind && !l.pieces.is_empty()),
            "{name}: no grind leg"
        );
        let rep = verify::verify(&plan).unwrap();
        assert!(rep.ok(), "{name}: {:?}", rep.violation_counts);
        assert_removal_agrees(name, &rep);
        let f = rep.removal.as_ref().unwrap().figures.as_ref().unwrap();
        let (cleared, over) = (f.cleared_m2 / f.region_m2, f.over_m2 / f.region_m2);
        // Measured (verify's raster): wall 97.6 / 1.3 %, ceiling 96.3 / 1.8 %, ground
        // 96.6 / 5.9 %, wall-v2 93.7 / 0.9 %, stress 98.9 / 4.3 % cleared / over.
        assert!(cleared > 0.93, "{name}: cleared {cleared}");
        if name == "wall.yaml" {
            assert!(
                cleared >= 0.95 && over <= 0.03,
                "{name}: {cleared} / {over}"
            );
        }
    }
}
