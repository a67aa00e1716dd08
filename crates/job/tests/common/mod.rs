//! Checks shared by the job examples' tests, each independent of the job crate's own code:
//! every plan passes `verify`, the left-out area agrees with an own rasterisation of the disc
//! along every contact sample, and the base moves' ZMP recomputed by hand from the link CoMs
//! stays inside the critical lines.
#![allow(dead_code)]

use std::path::Path;

use job::{plan_job, Job, JobOutcome};
use kinematics::{forward_kinematics, joint_vector, KinState};
use zmp::GRAVITY;

pub fn load(file: &str) -> (Job, JobOutcome) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/jobs")
        .join(file);
    let job = Job::load(&path).unwrap();
    let o = plan_job(&job).unwrap();
    (job, o)
}

pub fn every_placement_is_planned_and_verifies(o: &JobOutcome) {
    assert!(!o.plans.is_empty());
    for (p, plan) in o.report.placements.iter().zip(&o.plans) {
        let plan = plan
            .as_ref()
            .unwrap_or_else(|| panic!("placement {} has no plan: {:?}", p.index, p.error));
        let rep = verify::verify(plan).unwrap();
        assert!(rep.ok(), "placement {}: {:?}", p.index, rep);
    }
}

/// Cell side of the independent raster (m).
const CELL: f64 = 0.005;

/// The surface coordinates of a plan's contact point in the job's frame: a wall plan's frame
/// is the wall's; a ceiling plan's frame sits above S, which stands at (u, v) = (lateral,
/// base_v) of its placement.
fn job_uv(job: &Job, p: &job::report::PlacementInfo, uv: [f64; 2]) -> [f64; 2] {
    match job.kind {
        job::file::SurfaceKind::Wall => uv,
        job::file::SurfaceKind::Ceiling | job::file::SurfaceKind::Floor => {
            [uv[0] + p.placement.lateral_m, uv[1] + p.placement.base_v_m]
        }
    }
}

/// Even-odd containment of `p` in the polygon `poly`.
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

fn perimeter(poly: &[[f64; 2]]) -> f64 {
    (0..poly.len())
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            (b[0] - a[0]).hypot(b[1] - a[1])
        })
        .sum()
}

pub fn left_out_area_matches_an_independent_raster(job: &Job, o: &JobOutcome) {
    let (nu, nv) = (
        (job.width_m / CELL).round() as usize,
        (job.height_m / CELL).round() as usize,
    );
    let mut ground = vec![false; nu * nv];
    let r = o
        .plans
        .iter()
        .flatten()
        .next()
        .unwrap()
        .path
        .disc_diameter_m
        / 2.0;
    for (pl, plan) in o.report.placements.iter().zip(&o.plans) {
        let Some(plan) = plan else { continue };
        let s = &plan.surface;
        for smp in plan.samples.iter().filter(|s| s.contact) {
            let d: Vec<f64> = (0..3).map(|k| smp.tool_position[k] - s.origin[k]).collect();
            let u: f64 = (0..3).map(|k| d[k] * s.x_axis[k]).sum();
            let v: f64 = (0..3).map(|k| d[k] * s.y_axis[k]).sum();
            let [u, v] = job_uv(job, pl, [u, v]);
            // Every cell whose centre lies within the disc at this sample.
            let (i0, i1) = (
                ((u - r) / CELL).floor().max(0.0) as usize,
                (((u + r) / CELL).ceil() as usize).min(nu),
            );
            let (j0, j1) = (
                ((v - r) / CELL).floor().max(0.0) as usize,
                (((v + r) / CELL).ceil() as usize).min(nv),
            );
            for j in j0..j1 {
                for i in i0..i1 {
                    let (cu, cv) = ((i as f64 + 0.5) * CELL, (j as f64 + 0.5) * CELL);
                    if (cu - u).powi(2) + (cv - v).powi(2) <= r * r {
                        ground[j * nu + i] = true;
                    }
                }
            }
        }
    }
    // Clearable: inside the outline (the whole width × height if none), outside every
    // keep-out polygon (own even-odd test, not the job crate's).
    let clearable = |i: usize, j: usize| {
        let p = [(i as f64 + 0.5) * CELL, (j as f64 + 0.5) * CELL];
        job.outline_m.as_ref().is_none_or(|o| inside(o, p))
            && !job.keep_outs.iter().any(|k| inside(&k.polygon_m, p))
    };
    let missed = |i: usize, j: usize| clearable(i, j) && !ground[j * nu + i];
    let mut left = 0usize;
    let mut edges = 0usize; // edges between a missed and a ground cell: the left-out's boundary
    for j in 0..nv {
        for i in 0..nu {
            if missed(i, j) {
                left += 1;
                for (a, b) in [(i + 1, j), (i, j + 1)] {
                    if a < nu && b < nv && clearable(a, b) && !missed(a, b) {
                        edges += 1;
                    }
                }
            } else if clearable(i, j) {
                for (a, b) in [(i + 1, j), (i, j + 1)] {
                    if a < nu && b < nv && missed(a, b) {
                        edges += 1;
                    }
                }
            }
        }
    }
    let left_m2 = left as f64 * CELL * CELL;
    let perimeter = job
        .outline_m
        .as_ref()
        .map_or(2.0 * (job.width_m + job.height_m), |o| perimeter(o))
        + job
            .keep_outs
            .iter()
            .map(|k| perimeter(&k.polygon_m))
            .sum::<f64>();
    let boundary_m = perimeter + edges as f64 * CELL;
    let tolerance = CELL * CELL * boundary_m;
    let reported = o.report.coverage.left_out_area_m2;
    println!("independent {left_m2:.5} m², reported {reported:.5} m², boundary {boundary_m:.1} m, tolerance {tolerance:.5} m²");
    assert!(
        (left_m2 - reported).abs() <= tolerance,
        "independent {left_m2} vs reported {reported} (tolerance {tolerance})"
    );
    let entries: f64 = o.report.left_out.iter().map(|l| l.area_m2).sum();
    assert!(
        (entries - reported).abs() < 1e-9,
        "entries {entries} vs total {reported}"
    );
}

/// The job's removal map recomputed from every placement's samples alone (own raster,
/// own time law): between two contact samples the disc centre moves straight with
/// constant path acceleration; each 1/m of the segment's time, at its mid-instant, deposits
/// `v_ref / 2r` per second on every cell centre within r (uniform influence; 1.0 is one
/// pass's centre line at V_tmax). Placements add. The cleared, under, untouched and over
/// areas over the clearable cells agree with `coverage.removal` within a quarter of the
/// pieces' boundary length × one cell (a cell on a piece's edge may fall either way; few
/// do: verify's bound is the whole boundary × cell); every piece has a reason, and the
/// job's totals are the removal's.
pub fn removal_matches_an_independent_raster(job: &Job, o: &JobOutcome) {
    let rem = &o.report.coverage.removal;
    assert_eq!(o.report.version, 3);
    assert_eq!(rem.influence.name(), "uniform", "the examples' default");
    let (nu, nv) = (
        (job.width_m / CELL).round() as usize,
        (job.height_m / CELL).round() as usize,
    );
    let mut removal = vec![0.0f64; nu * nv];
    let first = o.plans.iter().flatten().next().unwrap();
    let r = first.path.disc_diameter_m / 2.0;
    let rate = first.limits.tool_speed_m_s / (2.0 * r);
    for (pl, plan) in o.report.placements.iter().zip(&o.plans) {
        let Some(plan) = plan else { continue };
        let s = &plan.surface;
        let uv = |p: &[f64; 3]| {
            let d: Vec<f64> = (0..3).map(|k| p[k] - s.origin[k]).collect();
            let u: f64 = (0..3).map(|k| d[k] * s.x_axis[k]).sum();
            let v: f64 = (0..3).map(|k| d[k] * s.y_axis[k]).sum();
            job_uv(job, pl, [u, v])
        };
        for w in plan.samples.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let dt = b.t - a.t;
            if !(a.contact && b.contact) || dt <= 0.0 {
                continue;
            }
            let (pa, pb) = (uv(&a.tool_position), uv(&b.tool_position));
            let len = (pb[0] - pa[0]).hypot(pb[1] - pa[1]);
            // Constant acceleration over the segment: s(t) = v0 t + ½ acc t², s(dt) = len.
            let (v0, v1) = (a.sd.max(0.0), b.sd.max(0.0));
            let acc = (v1 - v0) / dt;
            let travelled = |t: f64| v0 * t + 0.5 * acc * t * t;
            let scale = {
                let end = travelled(dt);
                if end > 1e-12 {
                    len / end
                } else {
                    0.0
                }
            };
            let m = ((len / 0.0005).ceil() as usize).max(1);
            for k in 0..m {
                let t = dt * (k as f64 + 0.5) / m as f64;
                let f = if len > 0.0 {
                    (travelled(t) * scale / len).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let c = [pa[0] + f * (pb[0] - pa[0]), pa[1] + f * (pb[1] - pa[1])];
                let dose = rate * dt / m as f64;
                let (i0, i1) = (
                    ((c[0] - r) / CELL).floor().max(0.0) as usize,
                    (((c[0] + r) / CELL).ceil().max(0.0) as usize).min(nu),
                );
                let (j0, j1) = (
                    ((c[1] - r) / CELL).floor().max(0.0) as usize,
                    (((c[1] + r) / CELL).ceil().max(0.0) as usize).min(nv),
                );
                for j in j0..j1 {
                    for i in i0..i1 {
                        let (cu, cv) = ((i as f64 + 0.5) * CELL, (j as f64 + 0.5) * CELL);
                        if (cu - c[0]).powi(2) + (cv - c[1]).powi(2) <= r * r {
                            removal[j * nu + i] += dose;
                        }
                    }
                }
            }
        }
    }
    let clearable = |i: usize, j: usize| {
        let p = [(i as f64 + 0.5) * CELL, (j as f64 + 0.5) * CELL];
        job.outline_m.as_ref().is_none_or(|o| inside(o, p))
            && !job.keep_outs.iter().any(|k| inside(&k.polygon_m, p))
    };
    let (mut region, mut cleared, mut under, mut untouched, mut over) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let a = CELL * CELL;
    for j in 0..nv {
        for i in 0..nu {
            if !clearable(i, j) {
                continue;
            }
            let v = removal[j * nu + i];
            region += a;
            if v < 1e-9 {
                untouched += a;
            } else if v < rem.min {
                under += a;
            } else {
                cleared += a;
                if v > rem.max {
                    over += a;
                }
            }
        }
    }
    let boundary: f64 = rem.pieces.iter().map(|p| p.boundary_m()).sum();
    let tol = 0.25 * boundary * CELL;
    println!(
        "removal: cleared {cleared:.4} (job {:.4}), under {under:.4} ({:.4}), untouched \
         {untouched:.4} ({:.4}), over {over:.4} ({:.4}) m², tolerance {tol:.4} m²",
        rem.cleared_m2, rem.under_m2, rem.untouched_m2, rem.over_m2
    );
    assert!(
        (region - rem.region_m2).abs() <= 2.0 * a,
        "{region} vs {}",
        rem.region_m2
    );
    for (name, own, job_m2) in [
        ("cleared", cleared, rem.cleared_m2),
        ("under", under, rem.under_m2),
        ("untouched", untouched, rem.untouched_m2),
        ("over", over, rem.over_m2),
    ] {
        assert!(
            (own - job_m2).abs() <= tol,
            "{name}: {own:.4} m² by the own raster, {job_m2:.4} m² in job.json (tolerance {tol:.4})"
        );
    }
    // Placements overlapping add: the peak is the own raster's within a tenth.
    let peak = removal.iter().copied().fold(0.0, f64::max);
    assert!(
        (peak - rem.peak).abs() <= 0.1 * peak,
        "peak {peak} vs {}",
        rem.peak
    );
    let pieces: f64 = rem.pieces.iter().map(|p| p.area_m2).sum();
    assert!(
        (pieces - (rem.under_m2 + rem.untouched_m2 + rem.over_m2)).abs() < 1e-6,
        "the pieces are the uncleared and over-ground cells"
    );
    assert!(rem.pieces.iter().all(|p| !p.reason.is_empty()));
    let s = &o.report.summary;
    assert!((s.cleared_percent - 100.0 * rem.cleared_m2 / rem.region_m2).abs() < 1e-9);
    assert!((s.over_percent - 100.0 * rem.over_m2 / rem.region_m2).abs() < 1e-9);
    assert!((s.cleared_m2_per_h - rem.cleared_m2 / s.total_time_s * 3600.0).abs() < 1e-9);
}

pub fn base_moves_keep_the_zmp_inside_the_critical_lines(o: &JobOutcome) {
    let first = &o.plans.iter().flatten().next().unwrap();
    let lambda = first.limits.critical_percent;
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/v1.yaml");
    let desc = kinematics::RobotDescription::load(&path).unwrap();
    let robot = &desc.robot;
    let polygon = zmp::SupportPolygon::new(&desc.support_polygon).unwrap();
    let mut ws = KinState::new(robot);
    forward_kinematics(robot, &mut ws, &joint_vector(&o.report.stow.q));
    // At rest with the base accelerating at a along the unit vector d of S's ground plane:
    // every link feels −m·a·d, so ZMP = Σm(g·c_xy − a·d·c_z) / Σm·g.
    let zmp_at = |d: [f64; 2], a: f64| {
        let (mut n, mut x, mut y) = (0.0, 0.0, 0.0);
        for (k, b) in robot.bodies.iter().enumerate() {
            let c = ws.com[k];
            n += b.mass * GRAVITY;
            x += b.mass * (GRAVITY * c.x - a * d[0] * c.z);
            y += b.mass * (GRAVITY * c.y - a * d[1] * c.z);
        }
        nalgebra::Vector2::new(x / n, y / n)
    };
    let worst = |d: [f64; 2], a: f64| {
        polygon
            .margins(&zmp_at(d, a))
            .worst(&polygon.margins(&zmp_at(d, -a)))
    };
    assert!(!o.report.base_moves.is_empty());
    for m in &o.report.base_moves {
        assert!(m.accel_m_s2 > 0.0 && m.duration_s > 0.0);
        // The direction is the move's, in S (a wall's u is −y_S; a ceiling's u −x_S, v +y_S).
        let (du, dv) = (m.to_m[0] - m.from_m[0], m.to_m[1] - m.from_m[1]);
        let n = du.hypot(dv);
        assert!((n - m.distance_m).abs() < 1e-12);
        let d = match o.report.surface {
            job::file::SurfaceKind::Wall => [0.0, -du / n],
            job::file::SurfaceKind::Ceiling => [-du / n, dv / n],
            job::file::SurfaceKind::Floor => [du / n, dv / n],
        };
        assert!((d[0] - m.direction_s[0]).abs() < 1e-12 && (d[1] - m.direction_s[1]).abs() < 1e-12);
        let drive = worst(d, m.accel_m_s2);
        assert!(
            drive.min() >= lambda - 1e-9,
            "base move {m:?}: margins {drive:?}"
        );
        assert!(
            (drive.s_long - m.drive_s_long).abs() < 1e-9
                && (drive.s_lat - m.drive_s_lat).abs() < 1e-9
        );
        // The reported e-stop margins are what the hand computation gives.
        let e = worst(d, o.report.stow.estop_decel_m_s2);
        assert!((e.s_long - m.estop_s_long).abs() < 1e-9 && (e.s_lat - m.estop_s_lat).abs() < 1e-9);
        assert_eq!(m.estop_ok, e.min() >= lambda);
        // The ZMP limit: at it the margin is at the line, a little above it is below.
        if m.zmp_accel_limit_m_s2 < 20.0 {
            assert!(worst(d, m.zmp_accel_limit_m_s2).min() >= lambda - 1e-6);
            assert!(worst(d, m.zmp_accel_limit_m_s2 * 1.001 + 1e-6).min() < lambda);
        }
    }
    // The sideways e-stop of the stow summary.
    let e = o.report.stow.estop_decel_m_s2;
    let side = worst([0.0, 1.0], e);
    assert!((side.s_lat - o.report.stow.estop_s_lat).abs() < 1e-9);
    assert!((side.s_long - o.report.stow.estop_s_long).abs() < 1e-9);
    assert_eq!(o.report.stow.estop_ok, side.min() >= lambda);
    // A move's duration follows the trapezoid from the drive limits.
    for m in &o.report.base_moves {
        let (v, a) = (m.peak_speed_m_s, m.accel_m_s2);
        assert!((m.duration_s - (m.distance_m / v + v / a)).abs() < 1e-9);
    }
}

pub fn the_job_reports_every_placement_and_its_bounds(o: &JobOutcome) {
    let r = &o.report;
    assert!(r.lower_bounds.placements <= r.placements.len());
    assert!(r.lower_bounds.grinding_time_ratio >= 1.0 - 1e-9);
    let s = &r.summary;
    // One set-up per distinct base position, and one base move between consecutive ones.
    let mut positions: Vec<[f64; 2]> = Vec::new();
    for p in &r.placements {
        let at = [p.placement.lateral_m, p.placement.base_v_m];
        if positions.last() != Some(&at) {
            positions.push(at);
        }
    }
    assert_eq!(r.base_moves.len() + 1, positions.len());
    assert!((s.setup_time_s - positions.len() as f64 * r.base_limits.setup_time_s).abs() < 1e-9);
    let sum = s.plans_time_s + s.base_drive_s + s.arm_moves_s + s.setup_time_s;
    assert!((s.total_time_s - sum).abs() < 1e-9);
    assert!(s.coverage_percent > 0.0 && s.coverage_percent <= 100.0);
}

/// Every planned arm move: it starts and ends exactly where the plans (or the stowed pose)
/// it joins end and start, stays inside the joint limits, the joint speed and acceleration
/// limits, passes `verify` (which re-checks the air clearance against the room's planes from
/// the file), keeps the air clearance, and its ZMP re-evaluated directly with the zmp crate
/// from every sample's q, q̇, q̈ (no wrench: the disc is off the surface) is the reported one
/// and at or above the critical line. Returns the number of moves checked.
pub fn arm_moves_are_planned_within_every_limit(o: &JobOutcome) -> usize {
    let r = &o.report;
    assert_eq!(r.arm_moves.len(), o.arm_plans.len());
    let stow = joint_vector(&r.stow.q);
    let mut checked = 0;
    let mut planned_s = 0.0;
    for (m, plan) in r.arm_moves.iter().zip(&o.arm_plans) {
        assert_eq!(m.planned, plan.is_some(), "arm move {}", m.index);
        let Some(plan) = plan else {
            assert!(
                m.error.is_some(),
                "arm move {} unplanned without a reason",
                m.index
            );
            continue;
        };
        let rep = verify::verify(plan).unwrap();
        assert!(rep.ok(), "arm move {}: {:?}", m.index, rep.violation_counts);
        let q = |s: &planner::Sample| joint_vector(&s.q[..]);
        let (first, last) = (plan.samples.first().unwrap(), plan.samples.last().unwrap());
        // Continuity with what the move joins (exact: the approach is the reversed retract).
        let start = match m.after_placement {
            Some(k) => q(o.plans[k].as_ref().unwrap().samples.last().unwrap()),
            None => stow,
        };
        let end = match m.before_placement {
            Some(k) => q(o.plans[k].as_ref().unwrap().samples.first().unwrap()),
            None => stow,
        };
        assert!(
            (q(first) - start).amax() < 1e-9,
            "arm move {} start",
            m.index
        );
        assert!((q(last) - end).amax() < 1e-9, "arm move {} end", m.index);
        assert!(
            first.sd.abs() < 1e-9 && last.sd.abs() < 1e-9,
            "rest at both ends"
        );
        let info = &plan.robot;
        let lambda = plan.limits.critical_percent;
        let desc = kinematics::RobotDescription::load(Path::new(&info.sidecar)).unwrap();
        let robot = &desc.robot;
        let polygon = zmp::SupportPolygon::new(&desc.support_polygon).unwrap();
        let mut ws = KinState::new(robot);
        for s in &plan.samples {
            assert!(!s.contact);
            for i in 0..info.joint_names.len() {
                assert!(
                    s.q[i] >= info.lower_limits[i] - 1e-9 && s.q[i] <= info.upper_limits[i] + 1e-9
                );
                assert!(
                    s.qd[i].abs() <= info.velocity_limits[i] * (1.0 + 1e-6),
                    "speed {i}"
                );
                if let Some(a) = info.accel_limits[i] {
                    assert!(s.qdd[i].abs() <= a * (1.0 + 1e-6), "accel {i}");
                }
            }
            let z = zmp::evaluate(
                robot,
                &mut ws,
                &q(s),
                &joint_vector(&s.qd[..]),
                &joint_vector(&s.qdd[..]),
                &zmp::Wrench::zero(nalgebra::Vector3::zeros()),
                &polygon,
            );
            let mg = z.margins;
            assert!(
                mg.min() >= lambda - 1e-6,
                "arm move {} at t = {}: {mg:?}",
                m.index,
                s.t
            );
            assert!((mg.s_long - s.s_long).abs() < 1e-6 && (mg.s_lat - s.s_lat).abs() < 1e-6);
        }
        let clearance = plan.limits.clearance_m;
        let air = rep.min_air_clearance_m.expect("an arm move is in the air");
        assert!(air >= clearance - 1e-9, "arm move {}: {air} m", m.index);
        assert!((m.duration_s - last.t).abs() < 1e-9);
        assert!(m.min_s_long.min(m.min_s_lat) >= lambda - 1e-9);
        planned_s += m.duration_s;
        checked += 1;
    }
    // The summary's arm time is the moves' (planned ones' own durations).
    let all: f64 = r.arm_moves.iter().map(|m| m.duration_s).sum();
    assert!((r.summary.arm_moves_s - all).abs() < 1e-9);
    assert!(planned_s <= all + 1e-9);
    assert_eq!(
        r.summary.arm_moves_unplanned,
        r.arm_moves.iter().filter(|m| !m.planned).count()
    );
    checked
}

/// The stowed pose's static margins, by hand from the link CoMs (the ZMP at rest is the
/// CoM's ground projection), are the reported ones and no worse than the best start
/// candidate's (collision-freeness along the moves is `verify`'s, in the arm-move check).
pub fn the_stowed_pose_margins_are_the_hand_computed_ones(o: &JobOutcome) {
    let plan = o.plans.iter().flatten().next().unwrap();
    let desc = kinematics::RobotDescription::load(Path::new(&plan.robot.sidecar)).unwrap();
    let robot = &desc.robot;
    let polygon = zmp::SupportPolygon::new(&desc.support_polygon).unwrap();
    let mut ws = KinState::new(robot);
    let mut margin = |q: &kinematics::JointVector| {
        forward_kinematics(robot, &mut ws, q);
        let (mut n, mut x, mut y) = (0.0, 0.0, 0.0);
        for (k, b) in robot.bodies.iter().enumerate() {
            let c = ws.com[k];
            n += b.mass;
            x += b.mass * c.x;
            y += b.mass * c.y;
        }
        polygon.margins(&nalgebra::Vector2::new(x / n, y / n))
    };
    let stow = joint_vector(&o.report.stow.q);
    let m = margin(&stow);
    assert!((m.s_long - o.report.stow.static_s_long).abs() < 1e-9);
    assert!((m.s_lat - o.report.stow.static_s_lat).abs() < 1e-9);
    assert!(m.min() >= o.report.stow.start_static_margin - 1e-9);
}
