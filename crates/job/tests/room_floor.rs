//! The room-floor job end to end, checked independently (tests/common): every plan and arm
//! move passes `verify`, the left-out area agrees with an own rasterisation of the disc along
//! every contact sample, the base moves' and arm moves' ZMP recomputed directly stays inside
//! the lines, and the base never stands on floor it has already ground.

mod common;

use std::sync::OnceLock;

use job::{Job, JobOutcome};

fn outcome() -> &'static (Job, JobOutcome) {
    static O: OnceLock<(Job, JobOutcome)> = OnceLock::new();
    O.get_or_init(|| common::load("room-floor.yaml"))
}

#[test]
fn every_placement_is_planned_and_verifies() {
    common::every_placement_is_planned_and_verifies(&outcome().1);
}

#[test]
fn removal_over_the_whole_surface_matches_an_independent_raster() {
    let (job, o) = outcome();
    common::removal_matches_an_independent_raster(job, o);
}

#[test]
fn left_out_area_matches_an_independent_raster_of_every_contact_sample() {
    let (job, o) = outcome();
    common::left_out_area_matches_an_independent_raster(job, o);
}

#[test]
fn base_moves_keep_the_zmp_inside_the_critical_lines() {
    common::base_moves_keep_the_zmp_inside_the_critical_lines(&outcome().1);
}

#[test]
fn arm_moves_are_planned_within_every_limit() {
    let o = &outcome().1;
    let n = common::arm_moves_are_planned_within_every_limit(o);
    // Every move of the floor job plans (none falls back to an estimate).
    assert_eq!(n, o.report.arm_moves.len());
}

#[test]
fn the_stowed_pose_margins_are_the_hand_computed_ones() {
    common::the_stowed_pose_margins_are_the_hand_computed_ones(&outcome().1);
}

#[test]
fn the_job_reports_every_placement_and_its_bounds() {
    common::the_job_reports_every_placement_and_its_bounds(&outcome().1);
}

/// The base body (0.78 × 0.58 m around S, heading +u) at every placement lies on floor no
/// earlier placement has ground: it never overlaps an earlier region grown by the disc
/// radius. Every plan is on the ground surface.
#[test]
fn the_base_never_stands_on_floor_it_has_ground() {
    let (_, o) = outcome();
    let r = &o.report;
    let radius = 0.1;
    for plan in o.plans.iter().flatten() {
        assert_eq!(plan.surface.kind, zmp::SurfaceKind::Ground);
    }
    for (k, p) in r.placements.iter().enumerate() {
        let (u, v) = (p.placement.lateral_m, p.placement.base_v_m);
        let body = ([u - 0.39, u + 0.39], [v - 0.29, v + 0.29]);
        for e in &r.placements[..k] {
            let g = &e.region;
            let overlap_u = body.0[1] > g.u[0] - radius && body.0[0] < g.u[1] + radius;
            let overlap_v = body.1[1] > g.v[0] - radius && body.1[0] < g.v[1] + radius;
            assert!(
                !(overlap_u && overlap_v),
                "placement {k}: the base at ({u}, {v}) stands on region {} ground before",
                e.index
            );
        }
    }
    // It backs away: S's u never increases from one placement to the next.
    for w in r.placements.windows(2) {
        assert!(w[1].placement.lateral_m <= w[0].placement.lateral_m + 1e-12);
    }
}
