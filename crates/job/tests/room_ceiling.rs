//! The room-ceiling job end to end, checked independently (tests/common): every plan passes
//! `verify`, the left-out area agrees with an own rasterisation of the disc along every
//! contact sample, and the base moves' ZMP recomputed by hand stays inside the lines.

mod common;

use std::sync::OnceLock;

use job::{Job, JobOutcome};

fn outcome() -> &'static (Job, JobOutcome) {
    static O: OnceLock<(Job, JobOutcome)> = OnceLock::new();
    O.get_or_init(|| common::load("room-ceiling.yaml"))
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

/// A ceiling is covered from a 2-D grid of stops: more than one row and more than one stop,
/// every plan on the ceiling surface.
#[test]
fn the_ceiling_is_worked_from_a_grid_of_stops() {
    let (_, o) = outcome();
    assert!(o.report.stops.len() > 1 && o.report.levels.len() > 1);
    for plan in o.plans.iter().flatten() {
        assert_eq!(plan.surface.kind, zmp::SurfaceKind::Ceiling);
    }
    // Moves along x_S and along y_S both occur.
    let along = |k: usize| {
        o.report
            .base_moves
            .iter()
            .any(|m| m.direction_s[k].abs() > 0.99)
    };
    assert!(along(0) && along(1));
}

#[test]
fn the_job_reports_every_placement_and_its_bounds() {
    common::the_job_reports_every_placement_and_its_bounds(&outcome().1);
}

#[test]
fn arm_moves_are_planned_within_every_limit() {
    let o = &outcome().1;
    let n = common::arm_moves_are_planned_within_every_limit(o);
    assert!(n > 0);
}

#[test]
fn the_stowed_pose_margins_are_the_hand_computed_ones() {
    common::the_stowed_pose_margins_are_the_hand_computed_ones(&outcome().1);
}
