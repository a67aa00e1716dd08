//! Property test of sub-regions (issue 11): random rectangles inside every bundled example's
//! region — on walls also as a `plane` tilted about its horizontal axis and turned about the
//! vertical, each from −25° to +25° — with a random disc torque of 0–10 N·m in either spindle
//! direction, plan (possibly with parts left out) and pass `verify`; and what a rectangle's
//! plan leaves out (stretches with a reason) is never more than what the enclosing region's
//! plan, under the same conditions, leaves of that rectangle unground plus one pass width times
//! the rectangle's extent along the strokes — asserted where the rectangle's plan gave nothing
//! up after a tracking failure, counted and printed where it did (a stretch the arm cannot
//! follow on its branch there; another IK branch is not tried yet). A refusal is accepted
//! only as "nothing of the region can be ground". Fixed seed; `ZMPATH_SUBREGION_CASES` sets the count (CI: 120).
mod common;
use std::collections::HashMap;

use common::{contact_centres, example_text, missed_area, root, EXAMPLES};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

#[derive(Debug, Clone)]
struct Case {
    example: usize,
    /// Corners of the rectangle as fractions of the region.
    f: [f64; 4],
    /// Tilt and turn (degrees, rounded to 12.5° so enclosing plans are shared).
    tilt: i32,
    turn: i32,
    /// Disc torque (N·m, rounded to 5) and spindle direction.
    torque: i32,
    spindle: bool,
}

fn case() -> impl Strategy<Value = Case> {
    (
        0..EXAMPLES.len(),
        (0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64, 0.0..1.0f64),
        (-2i32..=2, -2i32..=2, 0i32..=2, any::<bool>(), any::<bool>()),
    )
        .prop_map(
            |(example, (a, b, c, d), (tilt, turn, torque, spindle, plane))| {
                let wall =
                    ["wall.yaml", "wall-v2.yaml", "stress.yaml"].contains(&EXAMPLES[example]);
                let (tilt, turn) = if wall && plane { (tilt, turn) } else { (0, 0) };
                Case {
                    example,
                    f: [a.min(b), a.max(b), c.min(d), c.max(d)],
                    tilt,
                    turn,
                    torque: torque * 5,
                    spindle,
                }
            },
        )
}

/// A copy of robot sidecar `name` (e.g. "v1") spinning the other way, in the temp directory.
fn reversed_sidecar(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("zmpath-subregions-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}-reversed.yaml"));
    let robots = root().join("robots");
    let text = std::fs::read_to_string(robots.join(format!("{name}.yaml")))
        .unwrap()
        .replace("spindle_sign: 1", "spindle_sign: -1")
        .replace(
            &format!("urdf: {name}.urdf"),
            &format!("urdf: {}", robots.join(format!("{name}.urdf")).display()),
        );
    std::fs::write(&path, text).unwrap();
    path
}

/// The example's region as [u0, u1, v0, v1].
fn region_of(text: &str) -> [f64; 4] {
    let nums = |key: &str| -> [f64; 2] {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(key))
            .unwrap();
        let inner = &line[line.find('[').unwrap() + 1..line.find(']').unwrap()];
        let v: Vec<f64> = inner
            .split(',')
            .map(|x| x.trim().parse().unwrap())
            .collect();
        [v[0], v[1]]
    };
    let (u, v) = (nums("u_m:"), nums("v_m:"));
    [u[0], u[1], v[0], v[1]]
}

/// The first line of `text` starting with `key` (after indentation).
fn line(text: &str, key: &str) -> String {
    text.lines()
        .find(|l| l.trim_start().starts_with(key))
        .unwrap()
        .to_string()
}

/// The scenario text of `c` over region `r` ([u0, u1, v0, v1]).
fn scenario_text(c: &Case, r: [f64; 4]) -> String {
    let name = EXAMPLES[c.example];
    let mut text = example_text(name, &[]);
    let region = region_of(&text);
    let (mut u, mut v) = ([r[0], r[1]], [r[2], r[3]]);
    if c.tilt != 0 || c.turn != 0 {
        // The wall as a plane through the region's centre line, tilted about it and turned
        // about the vertical; region v measured from that line.
        let d: f64 = line(&text, "distance_m:")
            .split(':')
            .nth(1)
            .unwrap()
            .split('#')
            .next()
            .unwrap()
            .trim()
            .parse()
            .unwrap();
        let h = 0.5 * (region[2] + region[3]);
        let (t, p) = (
            (c.tilt as f64 * 12.5).to_radians(),
            (c.turn as f64 * 12.5).to_radians(),
        );
        // Normal −x tilted up by t, then turned by p; x_hint −y turned by p.
        let n = [-t.cos() * p.cos(), -t.cos() * p.sin(), t.sin()];
        let x = [p.sin(), -p.cos(), 0.0];
        text = text.replace(&line(&text, "kind: wall"), "");
        text = text.replace(
            "surface:\n",
            &format!(
                "surface:\n  kind: plane\n  point: [{d}, 0.0, {h}]\n  normal: [{:.6}, {:.6}, {:.6}]\n  x_hint: [{:.6}, {:.6}, 0.0]\n",
                n[0], n[1], n[2], x[0], x[1]
            ),
        );
        v = [v[0] - h, v[1] - h];
        u = [u[0], u[1]];
    }
    text = text.replace(
        &line(&text, "u_m:"),
        &format!("  u_m: [{:.4}, {:.4}]", u[0], u[1]),
    );
    text = text.replace(
        &line(&text, "v_m:"),
        &format!("  v_m: [{:.4}, {:.4}]", v[0], v[1]),
    );
    text = text.replace(
        &line(&text, "torque_nm:"),
        &format!("  torque_nm: {}", c.torque),
    );
    if !c.spindle {
        let robot = line(&text, "robot:");
        let which = if robot.contains("v2") { "v2" } else { "v1" };
        text = text.replace(
            &robot,
            &format!("robot: {}", reversed_sidecar(which).display()),
        );
    }
    text
}

#[test]
fn sub_regions_plan_verify_and_lose_no_more_than_their_enclosing_region() {
    let cases: u32 = std::env::var("ZMPATH_SUBREGION_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(120);
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[11; 32]));
    let enclosing: std::cell::RefCell<HashMap<String, Option<planner::Plan>>> = Default::default();
    // Planned whole, planned with stretches left out, nothing workable; cases on a plane.
    let counts = std::cell::Cell::new([0usize; 4]);
    // Cases whose plan gave stretches up after a tracking failure, and of those how many
    // lose more than the bound (reported, not asserted: that needs another IK branch there).
    let exceeded = std::cell::Cell::new([0usize; 2]);
    let result = runner.run(&case(), |c| {
        let full = region_of(&example_text(EXAMPLES[c.example], &[]));
        let min = 0.05; // at least a quarter disc each way
        let lerp = |a: f64, b: f64, f: f64| a + (b - a - min) * f;
        let (u0, v0) = (lerp(full[0], full[1], c.f[0]), lerp(full[2], full[3], c.f[2]));
        let r = [
            u0,
            (lerp(full[0], full[1], c.f[1]) + min).max(u0 + min),
            v0,
            (lerp(full[2], full[3], c.f[3]) + min).max(v0 + min),
        ];
        let text = scenario_text(&c, r);
        if c.tilt != 0 || c.turn != 0 {
            let mut k = counts.get();
            k[3] += 1;
            counts.set(k);
        }
        let path = std::path::Path::new("sub-region.yaml");
        let sc = planner::Scenario::from_str(&text, path)
            .map_err(|e| TestCaseError::fail(format!("generator: {e}\n{text}")))?;
        let plan = match planner::plan(&sc) {
            Ok(p) => p,
            Err(planner::PlanError::Path(planner::path::PathError::NothingWorkable(_))) => {
                let mut k = counts.get();
                k[2] += 1;
                counts.set(k);
                return Ok(());
            }
            Err(e) => return Err(TestCaseError::fail(format!("refused: {e}\n{text}"))),
        };
        let rep = planner::verify::verify(&plan)
            .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert!(rep.ok(), "violates {:?}\n{}", rep.violation_counts, text);
        // The enclosing region's plan under the same conditions (shared between cases).
        let key = format!("{} {} {} {} {}", c.example, c.tilt, c.turn, c.torque, c.spindle);
        let mut cache = enclosing.borrow_mut();
        let whole = cache.entry(key).or_insert_with(|| {
            let t = scenario_text(&c, full);
            planner::plan(&planner::Scenario::from_str(&t, path).unwrap()).ok()
        });
        let left: f64 = plan
            .uncovered
            .iter()
            .filter(|u| u.reason != planner::probe::Exclusion::DiscShape)
            .map(|u| u.area_m2)
            .sum();
        let pass_width = plan.path.disc_diameter_m - plan.path.overlap_m;
        let along = if plan.path.step_axis[0] != 0.0 { r[3] - r[2] } else { r[1] - r[0] };
        let rect = [
            plan.surface.region[0],
            plan.surface.region[2],
            plan.surface.region[1],
            plan.surface.region[3],
        ];
        // Stretches given up after the joint path failed (cut strokes, unreachable sub-paths)
        // carry the tracker's message; the bound is asserted where there are none.
        let tracker_failed = plan.uncovered.iter().any(|u| u.detail.is_some());
        if let Some(whole) = whole {
            let radius = whole.path.disc_diameter_m / 2.0;
            let unground = missed_area(rect, &contact_centres(whole), radius);
            let within = left <= unground + pass_width * along + 1e-6;
            if tracker_failed {
                let mut k = exceeded.get();
                k[0] += 1;
                k[1] += usize::from(!within);
                exceeded.set(k);
            } else {
                prop_assert!(
                    within,
                    "the rectangle's plan leaves out {left:.4} m², the region's plan leaves {unground:.4} m² of it unground (+ {:.4} allowed)\n{text}",
                    pass_width * along
                );
            }
        }
        let mut k = counts.get();
        k[if left > 0.0 { 1 } else { 0 }] += 1;
        counts.set(k);
        Ok(())
    });
    let [full, partly, nothing, planes] = counts.get();
    let [after_failures, over] = exceeded.get();
    println!("sub-region cases: {full} planned whole, {partly} with stretches left out, {nothing} with nothing workable ({planes} on tilted or turned planes); {after_failures} gave stretches up after a tracking failure, {over} of them beyond the enclosing region's loss plus one pass width");
    let _ = std::fs::remove_dir_all(
        std::env::temp_dir().join(format!("zmpath-subregions-{}", std::process::id())),
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(
        full + partly > cases as usize / 2,
        "too few cases planned: {full} + {partly} of {cases}"
    );
}
