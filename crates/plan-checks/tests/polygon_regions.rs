//! Regions that are not rectangles (`region.polygon_m`, `region.keep_outs_m`): bad polygons
//! are refused naming the field and vertex; a polygon's plan verifies, keeps the disc out of
//! the keep-outs and reports as left out what an own raster of its disc footprint over the
//! polygon misses; a rectangle given as a polygon plans exactly as `u_m`/`v_m`.
mod common;
use common::{contact_centres, example_text, scenario, scenario_err};

const RECT: &str = "  u_m: [-0.69, 0.69]\n  v_m: [1.0, 2.13]";

fn region(text: &str) -> String {
    format!("region:\n{text}\ntool:")
}

fn refused(region_text: &str) -> String {
    let from = format!("region:                   # wall coordinates: x_W to the robot's right, y_W up (m)\n{RECT}\ntool:");
    scenario_err("wall.yaml", &[(&from, &region(region_text))])
}

#[test]
fn bad_polygons_name_the_file_and_the_field() {
    // A circle of 1001 vertices: refused before the pairwise simplicity check.
    let circle: Vec<String> = (0..1001)
        .map(|i| {
            let a = i as f64 * std::f64::consts::TAU / 1001.0;
            format!("[{}, {}]", 0.5 * a.cos(), 1.5 + 0.5 * a.sin())
        })
        .collect();
    let big = format!("  polygon_m: [{}]", circle.join(", "));
    let cases: &[(&str, &str)] = &[
        ("  polygon_m: [[0, 1], [0.5, 1]]", "bad.yaml: region.polygon_m: needs at least 3"),
        (
            "  polygon_m: [[0, 1], [0.5, 1], [.nan, 2]]",
            "bad.yaml: region.polygon_m[2]: ",
        ),
        (
            "  polygon_m: [[0, 1], [0.5, 1], [0.5, 1], [0, 2]]",
            "bad.yaml: region.polygon_m[2]: repeats vertex 1",
        ),
        // A bow tie: the edge from vertex 2 crosses the one from vertex 0.
        (
            "  polygon_m: [[0, 1], [0.5, 2], [0.5, 1], [0, 2]]",
            "bad.yaml: region.polygon_m[2]: the edge from vertex 2 to 3 meets the edge from vertex 0 to 1",
        ),
        (
            "  polygon_m: [[0, 1], [12, 1], [0, 2]]",
            "bad.yaml: region.polygon_m[1]: 12 is out of range",
        ),
        (
            "  polygon_m: [[0, 1], [0.5, 1], [0, 2]]\n  keep_outs_m: [[[2, 2], [2.1, 2], [2.1, 2.1]]]",
            "bad.yaml: region.keep_outs_m[0]: lies outside the region",
        ),
        (
            "  polygon_m: [[0, 1], [1, 1], [1, 2], [0, 2]]\n  keep_outs_m: [[[0.2, 1.2], [0.4, 1.4], [0.4, 1.2], [0.2, 1.4]]]",
            "bad.yaml: region.keep_outs_m[0][2]: the edge from vertex 2",
        ),
        (
            "  polygon_m: [[0, 1], [1, 1], [1, 2], [0, 2]]\n  keep_outs_m: [[[-1, 0], [2, 0], [2, 3], [-1, 3]]]",
            "bad.yaml: region.keep_outs_m: the keep-outs cut away the whole region",
        ),
        (
            "  u_m: [-0.69, 0.69]",
            "bad.yaml: region.v_m: is required with region.u_m",
        ),
        (&big, "bad.yaml: region.polygon_m: has 1001 vertices, at most 1000"),
        (
            "  overrun_m: 0",
            "bad.yaml: region: needs u_m and v_m (a rectangle) or polygon_m",
        ),
        (
            "  polygon_m: [[0, 1], [1, 1], [0, 2]]\n  u_m: [3, 4]\n  v_m: [1, 2]",
            "bad.yaml: region.u_m: the rectangle u_m × v_m does not overlap region.polygon_m",
        ),
    ];
    for (text, want) in cases {
        let e = refused(text);
        assert!(e.starts_with(want), "{text}: got '{e}', want '{want}…'");
    }
}

#[test]
fn a_rectangle_given_as_a_polygon_plans_exactly_as_u_and_v() {
    let from = format!("region:                   # wall coordinates: x_W to the robot's right, y_W up (m)\n{RECT}\ntool:");
    let poly = region("  polygon_m: [[-0.69, 1.0], [0.69, 1.0], [0.69, 2.13], [-0.69, 2.13]]");
    let a = scenario("wall.yaml", &[])
        .solve()
        .map(planner::Trajectory::into_plan)
        .unwrap();
    let b = scenario("wall.yaml", &[(&from, &poly)])
        .solve()
        .map(planner::Trajectory::into_plan)
        .unwrap();
    let json = |p: &planner::Plan| {
        let mut v = serde_json::to_value(p).unwrap();
        v["summary"]["compute_time_s"] = 0.into();
        v["scenario"] = "".into();
        v
    };
    let (mut ja, jb) = (json(&a), json(&b));
    assert!(jb["surface"]["region_polygon"].is_object());
    ja["surface"]["region_polygon"] = jb["surface"]["region_polygon"].clone();
    // Bit for bit: every sample, every left-out entry, the areas.
    assert!(ja == jb, "the two plans differ");
    assert_eq!(a.summary.region_area_m2, b.summary.region_area_m2);
}

/// Even-odd containment, written here apart from the planner's.
fn inside(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut c = false;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
        {
            c = !c;
        }
    }
    c
}

fn distance_to_edges(poly: &[[f64; 2]], p: [f64; 2]) -> f64 {
    (0..poly.len())
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let t = (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / (d[0] * d[0] + d[1] * d[1]))
                .clamp(0.0, 1.0);
            (p[0] - a[0] - t * d[0]).hypot(p[1] - a[1] - t * d[1])
        })
        .fold(f64::INFINITY, f64::min)
}

fn perimeter(poly: &[[f64; 2]]) -> f64 {
    (0..poly.len())
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            (b[0] - a[0]).hypot(b[1] - a[1])
        })
        .sum()
}

#[test]
fn a_polygon_region_verifies_and_reports_what_its_disc_misses() {
    let text = example_text("wall-polygon.yaml", &[]);
    let sc = planner::Scenario::from_str(&text, std::path::Path::new("wall-polygon.yaml")).unwrap();
    let plan = sc.solve().map(planner::Trajectory::into_plan).unwrap();
    let rep = verify::verify(&plan).unwrap();
    assert!(rep.ok(), "{:?}", rep.violation_counts);
    let poly = plan
        .surface
        .region_polygon
        .clone()
        .expect("a polygon region");
    let (outline, holes) = (&poly.outline, &poly.keep_outs);
    assert!(!holes.is_empty());
    let r = plan.path.disc_diameter_m / 2.0;
    let centres = contact_centres(&plan);
    // The disc stays out of every keep-out and inside the outline (no overrun here).
    for c in &centres {
        assert!(inside(outline, *c), "{c:?} outside the outline");
        assert!(
            distance_to_edges(outline, *c) >= r - 1e-6,
            "{c:?}: disc over the outline"
        );
        for h in holes {
            assert!(
                !inside(h, *c) && distance_to_edges(h, *c) >= r - 1e-6,
                "{c:?}: disc in a keep-out"
            );
        }
    }
    // A keep-out crosses the passes: some sub-path starts where another column left off.
    assert!(plan.sub_paths.len() >= 2, "{:?}", plan.sub_paths);
    // Own rasters at 5, 2 and 1 mm: the misses along the slanted edges are slivers thinner
    // than 5 mm, which a 5 mm raster counts to within a few cells per metre of boundary; it
    // converges on the reported area as it gets finer, and the 1 mm one must agree to
    // within one 5 mm cell per metre of boundary.
    let reported = plan.summary.uncovered_area_m2;
    for cell in [0.005, 0.002] {
        let (left, area, boundary) = raster(&plan, cell);
        println!("raster at {cell} m: region {area:.5} m², left out {left:.5} m² ({:+.2} cells of 5 mm per metre of boundary {boundary:.1} m)", (left - reported) / 25e-6 / boundary);
    }
    let (left_m2, area_m2, boundary_m) = raster(&plan, 0.001);
    const CELL: f64 = 0.005;
    let cell2 = CELL * CELL;
    let tolerance = cell2 * boundary_m;
    println!(
        "region {:.5} m² (1 mm raster {area_m2:.5}), left out: reported {reported:.5} m², 1 mm raster {left_m2:.5} m², boundary {boundary_m:.1} m, tolerance {tolerance:.5} m²",
        plan.summary.region_area_m2
    );
    assert!(
        (left_m2 - reported).abs() <= tolerance,
        "raster {left_m2} vs reported {reported}"
    );
    // The region's area is the polygon's, not its bounding box's.
    assert!(
        (area_m2 - plan.summary.region_area_m2).abs()
            <= cell2 * (perimeter(outline) + holes.iter().map(|h| perimeter(h)).sum::<f64>())
    );
    let [u0, v0, u1, v1] = plan.surface.region;
    assert!(plan.summary.region_area_m2 < (u1 - u0) * (v1 - v0) - 0.05);
    let listed: f64 = plan.uncovered.iter().map(|u| u.area_m2).sum();
    assert!((listed - reported).abs() < 1e-9);
}

/// (left out, region area, boundary length) on an own raster of `cell`: cells in the outline
/// and outside the keep-outs, ground where a contact sample's disc covers the centre; the
/// boundary is the polygons' perimeters and the edges between missed and ground cells.
fn raster(plan: &planner::Plan, cell: f64) -> (f64, f64, f64) {
    let poly = plan.surface.region_polygon.clone().unwrap();
    let (outline, holes) = (&poly.outline, &poly.keep_outs);
    let r = plan.path.disc_diameter_m / 2.0;
    let centres = contact_centres(plan);
    let [u0, v0, u1, v1] = plan.surface.region;
    let (nu, nv) = (
        ((u1 - u0) / cell).ceil() as usize,
        ((v1 - v0) / cell).ceil() as usize,
    );
    let centre = |i: usize, j: usize| [u0 + (i as f64 + 0.5) * cell, v0 + (j as f64 + 0.5) * cell];
    let area_cell = |i: usize, j: usize| {
        let p = centre(i, j);
        inside(outline, p) && !holes.iter().any(|h| inside(h, p))
    };
    let mut ground = vec![false; nu * nv];
    for c in &centres {
        let (i0, i1) = (
            ((c[0] - r - u0) / cell).floor().max(0.0) as usize,
            (((c[0] + r - u0) / cell).ceil() as usize).min(nu),
        );
        let (j0, j1) = (
            ((c[1] - r - v0) / cell).floor().max(0.0) as usize,
            (((c[1] + r - v0) / cell).ceil() as usize).min(nv),
        );
        for j in j0..j1 {
            for i in i0..i1 {
                let p = centre(i, j);
                if (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) <= r * r {
                    ground[j * nu + i] = true;
                }
            }
        }
    }
    let missed = |i: usize, j: usize| area_cell(i, j) && !ground[j * nu + i];
    let (mut left, mut area, mut edges) = (0usize, 0usize, 0usize);
    for j in 0..nv {
        for i in 0..nu {
            area += area_cell(i, j) as usize;
            left += missed(i, j) as usize;
            for (a, b) in [(i + 1, j), (i, j + 1)] {
                if a < nu
                    && b < nv
                    && area_cell(i, j)
                    && area_cell(a, b)
                    && missed(i, j) != missed(a, b)
                {
                    edges += 1;
                }
            }
        }
    }
    let cell2 = cell * cell;
    let boundary =
        perimeter(outline) + holes.iter().map(|h| perimeter(h)).sum::<f64>() + edges as f64 * cell;
    (left as f64 * cell2, area as f64 * cell2, boundary)
}

#[test]
fn keep_outs_cut_a_rectangle_too() {
    let from = format!("region:                   # wall coordinates: x_W to the robot's right, y_W up (m)\n{RECT}\ntool:");
    let to = region(&format!(
        "{RECT}\n  keep_outs_m: [[[-0.1, 1.5], [0.1, 1.5], [0.1, 1.7], [-0.1, 1.7]]]"
    ));
    let sc = scenario("wall.yaml", &[(&from, &to)]);
    let shape = sc.problem.region.shape.as_ref().expect("a shaped region");
    assert!(shape.clip.is_none() && shape.keep_outs.len() == 1);
    assert_eq!(
        (sc.problem.region.min.x, sc.problem.region.max.y),
        (-0.69, 2.13)
    );
    assert!((shape.area() - (1.38 * 1.13 - 0.04)).abs() < 1e-12);
}
