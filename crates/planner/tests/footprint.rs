//! The area a plan reports as left out is the area the disc's footprint misses, recomputed
//! here from the plan's contact samples alone: the union of the discs at every contact
//! sample, measured exactly along each 2 mm row of the region (no planner code involved).
mod common;
use common::{scenario, EXAMPLES};

/// Area of the region rectangle [u0, v0, u1, v1] that no disc of radius `r` centred at one of
/// `centres` (surface coordinates) covers, row by row 2 mm apart.
fn missed_area(region: [f64; 4], centres: &[[f64; 2]], r: f64) -> f64 {
    let [u0, v0, u1, v1] = region;
    let h = 0.002;
    let rows = ((v1 - v0) / h).round() as usize;
    let mut per_row: Vec<Vec<(f64, f64)>> = vec![Vec::new(); rows];
    for c in centres {
        let first = (((c[1] - r - v0) / h) - 0.5).ceil().max(0.0) as usize;
        for (j, row) in per_row.iter_mut().enumerate().skip(first) {
            let dy = v0 + (j as f64 + 0.5) * h - c[1];
            if dy > r {
                break;
            }
            if dy < -r {
                continue; // rounding at the disc's lower edge
            }
            let w = (r * r - dy * dy).sqrt();
            row.push(((c[0] - w).max(u0), (c[0] + w).min(u1)));
        }
    }
    let mut missed = 0.0;
    for row in &mut per_row {
        row.retain(|(a, b)| b > a);
        row.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (mut covered, mut end) = (0.0, f64::NEG_INFINITY);
        for &(a, b) in row.iter() {
            if b > end {
                covered += b - a.max(end);
                end = b;
            }
        }
        missed += (u1 - u0 - covered) * h;
    }
    missed
}

#[test]
fn reported_left_out_area_is_what_the_disc_misses() {
    for name in EXAMPLES {
        let plan = planner::plan(&scenario(name, &[])).unwrap_or_else(|e| panic!("{name}: {e}"));
        let s = &plan.surface;
        let uv = |p: &[f64; 3]| {
            let d = [p[0] - s.origin[0], p[1] - s.origin[1], p[2] - s.origin[2]];
            let dot = |a: &[f64; 3]| a[0] * d[0] + a[1] * d[1] + a[2] * d[2];
            [dot(&s.x_axis), dot(&s.y_axis)]
        };
        let centres: Vec<[f64; 2]> = plan
            .samples
            .iter()
            .filter(|x| x.contact)
            .map(|x| uv(&x.tool_position))
            .collect();
        let r = plan.path.disc_diameter_m / 2.0;
        let [u0, v0, u1, v1] = s.region;
        let area = (u1 - u0) * (v1 - v0);
        let missed = missed_area(s.region, &centres, r);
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
    let r = 0.5 * scenario("wall-v2.yaml", &[]).disc_diameter_m;
    let plan = planner::plan(&scenario(
        "wall-v2.yaml",
        &[(
            "v_m: [1.2, 2.1]",
            &format!("v_m: [1.2, 2.1]\n  overrun_m: {r}"),
        )],
    ))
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
    let rep = planner::verify::verify(&plan).unwrap();
    assert!(rep.ok(), "{:?}", rep.violation_counts);
}
