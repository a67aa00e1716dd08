//! Property test of sub-regions (issue 11): random rectangles inside every bundled example's
//! region — on walls also as a `plane` tilted about its horizontal axis and turned about the
//! vertical, each from −25° to +25° — with a random disc torque of 0–10 N·m in either spindle
//! direction, plan (possibly with parts left out) and pass `verify`; and what a rectangle's
//! plan leaves out (stretches with a reason) is never more than what the enclosing region's
//! plan, under the same conditions, leaves of that rectangle unground plus one pass width times
//! the rectangle's extent along the strokes — asserted where the rectangle's plan gave nothing
//! up after a tracking failure, counted and printed where it did (a stretch the arm cannot
//! follow on its branch there; another IK branch is not tried yet). A refusal is accepted
//! only as "nothing of the region can be ground". Fixed seed; `ZMPATH_SUBREGION_CASES` sets the count (CI: 120);
//! `ZMPATH_SUBREGION_TALLY=1` counts (and prints) cases over the bound instead of stopping at
//! the first, for long runs by hand.
mod common;
use std::collections::HashMap;

use common::{contact_centres, example_text, missed_area, root, EXAMPLES};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};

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
    let dir = temp_dir();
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

/// What the cases came to.
#[derive(Default)]
struct Tally {
    whole: usize,
    partly: usize,
    nothing: usize,
    planes: usize,
    /// Cases whose plan gave stretches up after a tracking failure, and of those how many
    /// lose more than the bound (reported, not asserted: that needs another IK branch there).
    after_failures: usize,
    over: usize,
    /// With `ZMPATH_SUBREGION_TALLY` set (long runs by hand): cases over the bound without a
    /// tracking failure, counted instead of failing the run.
    over_without_failure: usize,
}

/// Plans case `c` and checks it; `enclosing` caches the enclosing regions' plans.
fn check(
    c: &Case,
    enclosing: &mut HashMap<String, Option<planner::Plan>>,
    tally: &mut Tally,
) -> Result<(), String> {
    let full = region_of(&example_text(EXAMPLES[c.example], &[]));
    let min = 0.05; // at least a quarter disc each way
    let lerp = |a: f64, b: f64, f: f64| a + (b - a - min) * f;
    let (u0, v0) = (
        lerp(full[0], full[1], c.f[0]),
        lerp(full[2], full[3], c.f[2]),
    );
    let r = [
        u0,
        (lerp(full[0], full[1], c.f[1]) + min).max(u0 + min),
        v0,
        (lerp(full[2], full[3], c.f[3]) + min).max(v0 + min),
    ];
    let text = scenario_text(c, r);
    if c.tilt != 0 || c.turn != 0 {
        tally.planes += 1;
    }
    let path = std::path::Path::new("sub-region.yaml");
    let sc =
        planner::Scenario::from_str(&text, path).map_err(|e| format!("generator: {e}\n{text}"))?;
    let plan = match sc.solve().map(planner::Trajectory::into_plan) {
        Ok(p) => p,
        Err(planner::PlanError::Path(planner::path::PathError::NothingWorkable(_))) => {
            tally.nothing += 1;
            return Ok(());
        }
        Err(e) => return Err(format!("refused: {e}\n{text}")),
    };
    let rep = verify::verify(&plan).map_err(|e| format!("{e}\n{text}"))?;
    if !rep.ok() {
        return Err(format!("violates {:?}\n{text}", rep.violation_counts));
    }
    // The enclosing region's plan under the same conditions (shared between cases).
    let key = format!(
        "{} {} {} {} {}",
        c.example, c.tilt, c.turn, c.torque, c.spindle
    );
    let whole = enclosing.entry(key).or_insert_with(|| {
        let t = scenario_text(c, full);
        (planner::Scenario::from_str(&t, path).unwrap())
            .solve()
            .map(planner::Trajectory::into_plan)
            .ok()
    });
    let left: f64 = plan
        .uncovered
        .iter()
        .filter(|u| u.reason != planner::probe::Exclusion::DiscShape)
        .map(|u| u.area_m2)
        .sum();
    let pass_width = plan.path.disc_diameter_m - plan.path.overlap_m;
    let along = if plan.path.step_axis[0] != 0.0 {
        r[3] - r[2]
    } else {
        r[1] - r[0]
    };
    let [ru0, rv0, ru1, rv1] = plan.surface.region;
    // Stretches given up after the joint path failed (cut strokes, unreachable sub-paths)
    // carry the tracker's message; the bound is asserted where there are none.
    let tracker_failed = plan.uncovered.iter().any(|u| u.detail.is_some());
    if let Some(whole) = whole {
        let radius = whole.path.disc_diameter_m / 2.0;
        let unground = missed_area([ru0, ru1, rv0, rv1], &contact_centres(whole), radius);
        let within = left <= unground + pass_width * along + 1e-6;
        if tracker_failed {
            tally.after_failures += 1;
            tally.over += usize::from(!within);
        } else if !within && std::env::var_os("ZMPATH_SUBREGION_TALLY").is_some() {
            tally.over_without_failure += 1;
            eprintln!("over the bound without a tracking failure: {left:.4} m² left out, {unground:.4} m² unground in the region's plan\n{text}");
        } else if !within {
            return Err(format!(
                "the rectangle's plan leaves out {left:.4} m², the region's plan leaves {unground:.4} m² of it unground (+ {:.4} allowed)\n{text}",
                pass_width * along
            ));
        }
    }
    if left > 0.0 {
        tally.partly += 1;
    } else {
        tally.whole += 1;
    }
    Ok(())
}

/// This test thread's directory for reversed sidecars (tests run on parallel threads).
fn temp_dir() -> std::path::PathBuf {
    let thread = format!("{:?}", std::thread::current().id());
    let thread: String = thread.chars().filter(char::is_ascii_digit).collect();
    std::env::temp_dir().join(format!("zmpath-subregions-{}-{thread}", std::process::id()))
}

fn remove_temp_sidecars() {
    let _ = std::fs::remove_dir_all(temp_dir());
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
    let enclosing = std::cell::RefCell::new(HashMap::new());
    let tally = std::cell::RefCell::new(Tally::default());
    let result = runner.run(&case(), |c| {
        check(&c, &mut enclosing.borrow_mut(), &mut tally.borrow_mut()).map_err(TestCaseError::fail)
    });
    let t = tally.borrow();
    println!(
        "sub-region cases: {} planned whole, {} with stretches left out, {} with nothing workable ({} on tilted or turned planes); {} gave stretches up after a tracking failure, {} of them beyond the enclosing region's loss plus one pass width; {} beyond it without a tracking failure (tallied)",
        t.whole, t.partly, t.nothing, t.planes, t.after_failures, t.over, t.over_without_failure
    );
    remove_temp_sidecars();
    if let Err(e) = result {
        panic!("{e}");
    }
    assert!(
        t.whole + t.partly > cases as usize / 2,
        "too few cases planned: {} + {} of {cases}",
        t.whole,
        t.partly
    );
}

#[test]
fn cases_the_long_runs_found_stay_fixed() {
    let found = [
        // Torques 2.9e-6 over the limit between samples with the full limit at the samples.
        Case {
            example: 4,
            f: [
                0.39028134815161375,
                0.5411298929706676,
                0.33426183861620057,
                0.5257702082706688,
            ],
            tilt: 0,
            turn: 0,
            torque: 0,
            spindle: false,
        },
        // Static torque between the stop's 99.9 % and the probe's 100 % of the limit: the stop
        // cap was 0 there, the time to cross infinite.
        Case {
            example: 4,
            f: [
                0.0,
                0.40263757208293016,
                0.46594362626361185,
                0.692660527863042,
            ],
            tilt: -2,
            turn: -1,
            torque: 10,
            spindle: false,
        },
        // A stroke whose tracked postures cannot hold the critical lines at rest (the probes'
        // postures could): refused whole before strokes were cut on a time-scaling failure.
        Case {
            example: 4,
            f: [
                0.40229356577856534,
                0.8159202655491715,
                0.1944020944321445,
                0.811365156015066,
            ],
            tilt: -2,
            turn: -2,
            torque: 5,
            spindle: false,
        },
    ];
    let mut enclosing = HashMap::new();
    let mut tally = Tally::default();
    for c in &found {
        let result = check(c, &mut enclosing, &mut tally);
        remove_temp_sidecars();
        result.unwrap_or_else(|e| panic!("{c:?}: {e}"));
    }
}
