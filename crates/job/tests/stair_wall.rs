//! The stair-wall job (a sloped outline, polygon keep-outs) end to end, checked as the
//! room wall is (tests/common): every plan verifies, the left-out area agrees with an own
//! raster over the polygons, the base moves' ZMP stays inside the lines; and the regions
//! handed to the planner are polygons whose passes keep the disc out of the keep-outs.

mod common;

use std::sync::OnceLock;

use job::{Job, JobOutcome};

fn outcome() -> &'static (Job, JobOutcome) {
    static O: OnceLock<(Job, JobOutcome)> = OnceLock::new();
    O.get_or_init(|| common::load("stair-wall.yaml"))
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
fn the_job_reports_every_placement_and_its_bounds() {
    common::the_job_reports_every_placement_and_its_bounds(&outcome().1);
}

#[test]
fn regions_are_polygons_and_the_disc_stays_out_of_the_keep_outs() {
    let (job, o) = outcome();
    let mut shaped = 0;
    for (p, plan) in o.report.placements.iter().zip(&o.plans) {
        let plan = plan.as_ref().unwrap();
        // Every region lies under the sloped top: the planner got the outline.
        let poly = plan
            .surface
            .region_polygon
            .as_ref()
            .expect("a polygon region");
        shaped += 1;
        // Its area is the polygon's, below the slab's rectangle where the slope cuts it.
        assert!(p.region_area_m2 <= p.region.area() + 1e-9);
        assert!((plan.summary.region_area_m2 - p.region_area_m2).abs() < 1e-9);
        let r = plan.path.disc_diameter_m / 2.0;
        let s = &plan.surface;
        for smp in plan.samples.iter().filter(|x| x.contact) {
            let d: Vec<f64> = (0..3).map(|k| smp.tool_position[k] - s.origin[k]).collect();
            let u: f64 = (0..3).map(|k| d[k] * s.x_axis[k]).sum();
            let v: f64 = (0..3).map(|k| d[k] * s.y_axis[k]).sum();
            for k in &job.keep_outs {
                let dist = distance(&k.polygon_m, [u, v]);
                assert!(
                    dist >= r - 1e-6,
                    "placement {}: disc {dist} m from '{}'",
                    p.index,
                    k.name
                );
            }
        }
        assert_eq!(poly.keep_outs.len(), p.cut_by.len());
    }
    assert_eq!(shaped, o.plans.len());
    // The slope is cut off: less clearable area than the 4.0 × 2.6 box minus the keep-outs.
    assert!(o.report.coverage.clearable_area_m2 < 4.0 * 2.6 - 1.0);
}

/// Distance from `p` to the polygon (0 inside).
fn distance(poly: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let mut inside = false;
    let mut best = f64::INFINITY;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
        {
            inside = !inside;
        }
        let d = [b[0] - a[0], b[1] - a[1]];
        let t = (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / (d[0] * d[0] + d[1] * d[1]))
            .clamp(0.0, 1.0);
        best = best.min((p[0] - a[0] - t * d[0]).hypot(p[1] - a[1] - t * d[1]));
    }
    if inside {
        0.0
    } else {
        best
    }
}
