//! The area a plan reports as left out is the area the disc's footprint misses, recomputed
//! here from the plan's contact samples alone: the union of the discs at every contact
//! sample, measured exactly along each 2 mm row of the region (no planner code involved).
mod common;
use common::{contact_centres, missed_area, scenario, EXAMPLES};

#[test]
fn reported_left_out_area_is_what_the_disc_misses() {
    for name in EXAMPLES {
        let plan = scenario(name, &[])
            .solve()
            .map(planner::Trajectory::into_plan)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let s = &plan.surface;
        let centres = contact_centres(&plan);
        let r = plan.path.disc_diameter_m / 2.0;
        let [u0, v0, u1, v1] = s.region;
        let area = (u1 - u0) * (v1 - v0);
        let missed = missed_area([u0, u1, v0, v1], &centres, r);
        let reported = plan.summary.uncovered_area_m2;
        let listed: f64 = plan.uncovered.iter().map(|u| u.area_m2).sum();
        assert!(
            (missed - reported).abs() <= 1e-3 * area,
            "{name}: the disc misses {missed:.5} m², the plan reports {reported:.5} m² (region {area:.3} m²)"
        );
        assert!(
            (listed - reported).abs() < 1e-9,
            "{name}: entries {listed} vs summary {reported}"
        );
        // Every entry says where it is, inside the region.
        for u in &plan.uncovered {
            assert_eq!(u.polygon_uv.len(), 4, "{name}: {u:?}");
            for p in &u.polygon_uv {
                assert!(
                    p[0] >= u0 - 1e-9
                        && p[0] <= u1 + 1e-9
                        && p[1] >= v0 - 1e-9
                        && p[1] <= v1 + 1e-9,
                    "{name}: {u:?} leaves the region"
                );
            }
        }
        // Without overrun a round disc leaves the region's four corners, r²(1 − π/4) each.
        let corners = 4.0 * r * r * (1.0 - std::f64::consts::FRAC_PI_4);
        assert!(
            missed >= 0.99 * corners,
            "{name}: {missed} < the corners' {corners}"
        );
    }
}

#[test]
fn the_disc_may_grind_past_open_edges() {
    // With the whole disc radius of overrun on every edge of the V2 wall, the corners and the
    // scallops at the stroke ends close: what is left out is only what no pass can reach.
    let r = 0.5 * scenario("wall-v2.yaml", &[]).problem.tool.disc_diameter_m;
    let plan = (scenario(
        "wall-v2.yaml",
        &[(
            "v_m: [1.2, 2.1]",
            &format!("v_m: [1.2, 2.1]\n  overrun_m: {r}"),
        )],
    ))
    .solve()
    .map(planner::Trajectory::into_plan)
    .unwrap();
    let shape: f64 = plan
        .uncovered
        .iter()
        .filter(|u| u.reason == planner::probe::Exclusion::DiscShape)
        .map(|u| u.area_m2)
        .sum();
    assert!(
        shape < 1e-4,
        "disc-shape misses with full overrun: {shape} m²"
    );
    let rep = verify::verify(&plan).unwrap();
    assert!(rep.ok(), "{:?}", rep.violation_counts);
}
