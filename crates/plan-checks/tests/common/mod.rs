#![allow(dead_code)]
use std::path::{Path, PathBuf};

/// The bundled example scenarios.
pub const EXAMPLES: [&str; 5] = [
    "wall.yaml",
    "ceiling.yaml",
    "ground.yaml",
    "wall-v2.yaml",
    "stress.yaml",
];

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Edits for a bundled example giving the even-grinding settings: corners blended within
/// 1 cm, the disc past the open edges.
pub const EVEN: [(&str, &str); 2] = [
    ("limits:", "limits:\n  corner_tolerance_m: 0.01"),
    ("\nregion:", "\nregion:\n  overrun_m: auto"),
];

/// A bundled example's text with its robot path made absolute, edited by `edit`.
pub fn example_text(name: &str, edit: &[(&str, &str)]) -> String {
    let mut t = std::fs::read_to_string(root().join("examples").join(name)).unwrap();
    t = t.replace("../robots/", &format!("{}/robots/", root().display()));
    for (from, to) in edit {
        assert!(t.contains(from), "example {name} has no '{from}'");
        t = t.replace(from, to);
    }
    t
}

pub fn scenario(name: &str, edit: &[(&str, &str)]) -> planner::Scenario {
    let text = example_text(name, edit);
    planner::Scenario::from_str(&text, Path::new(&format!("edited-{name}")))
        .unwrap_or_else(|e| panic!("{e}"))
}

pub fn scenario_err(name: &str, edit: &[(&str, &str)]) -> String {
    let text = example_text(name, edit);
    match planner::Scenario::from_str(&text, Path::new("bad.yaml")) {
        Ok(_) => panic!("scenario with {edit:?} must be refused"),
        Err(e) => e.to_string(),
    }
}

/// Area of rectangle [u0, u1, v0, v1] (surface coordinates) that no disc of radius `r`
/// centred at one of `centres` covers, exactly along rows about 2 mm apart (independent of
/// the planner's own raster).
pub fn missed_area(rect: [f64; 4], centres: &[[f64; 2]], r: f64) -> f64 {
    let [u0, u1, v0, v1] = rect;
    let rows = (((v1 - v0) / 0.002).round() as usize).max(1);
    let h = (v1 - v0) / rows as f64;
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

/// Surface coordinates of the tool at every contact sample of `plan`.
pub fn contact_centres(plan: &planner::Plan) -> Vec<[f64; 2]> {
    let s = &plan.surface;
    plan.samples
        .iter()
        .filter(|x| x.contact)
        .map(|x| {
            let d = [
                x.tool_position[0] - s.origin[0],
                x.tool_position[1] - s.origin[1],
                x.tool_position[2] - s.origin[2],
            ];
            let dot = |a: &[f64; 3]| a[0] * d[0] + a[1] * d[1] + a[2] * d[2];
            [dot(&s.x_axis), dot(&s.y_axis)]
        })
        .collect()
}
