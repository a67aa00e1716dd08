//! The last stage: the plan from the tracked path and its time profile — samples with their
//! states, wrench, torques, margins and stop margins, the legs and the summary.

use rayon::prelude::*;
use std::time::Instant;

use kinematics::JointVector;
use zmp::Margins;

use crate::clearance::LegClearance;
use crate::error::PlanError;
use crate::estop::leg_stop_margins;
use crate::joint_path::{JointPath, PathPoint};
use crate::model::Model;
use crate::path::CoveragePath;
use crate::pipeline::Tracked;
use crate::point_rows::{PathRows, PointRows};
use crate::problem::Problem;
use crate::timing::TimeProfile;
use plan_format::joint_values::JointValues;
use plan_format::plan::{
    finite_margin, LegInfo, PathInfo, Plan, PlaneInfo, ProcessInfo, RobotInfo, RoomInfo, Sample,
    Summary, SurfaceInfo, PLAN_FORMAT, PLAN_VERSION,
};

/// Worst margins of the emergency stop from every point at its planned speed (the legs on
/// the pool).
fn stop_margins(
    model: &Model,
    problem: &Problem,
    jp: &JointPath,
    rows: &PathRows,
    x: &[f64],
) -> Vec<Margins> {
    let per_leg: Vec<Vec<Margins>> = (jp.leg_ranges.par_iter().enumerate())
        .map(|(leg, range)| {
            let (points, x) = (&jp.points[range.clone()], &x[range.clone()]);
            let d_stop = problem.limits.stop_distance_m;
            leg_stop_margins(&model.polygon, rows.leg(leg), points, d_stop, x)
        })
        .collect();
    per_leg.concat()
}

/// The worst of the planned motion at one corner of a band: its rows at every sample's
/// (s̈, ṡ²), and the stop from every sample.
fn corner_summary(
    model: &Model,
    problem: &Problem,
    jp: &JointPath,
    rows: &PathRows,
    x: &[f64],
    u: &[f64],
    corner: &plan_format::band::Corner,
) -> plan_format::band::CornerSummary {
    let mut worst = Margins {
        s_long: f64::INFINITY,
        s_lat: f64::INFINITY,
    };
    let (mut torque, mut normal) = (0.0f64, f64::INFINITY);
    let effort = &model.robot.effort_limit;
    for (i, r) in rows.iter().enumerate() {
        let t = r.zmp.terms_at(u[i], x[i]);
        let m = t
            .zmp()
            .map_or(Margins::LIFT_OFF, |z| model.polygon.margins(&z));
        worst = worst.worst(&m);
        normal = normal.min(t.n);
        let tau = r.zmp.torque.at(u[i], x[i]);
        for k in 0..model.robot.dof() {
            torque = torque.max(tau[k].abs() / effort[k]);
        }
    }
    let stop = stop_margins(model, problem, jp, rows, x).iter().fold(
        Margins {
            s_long: f64::INFINITY,
            s_lat: f64::INFINITY,
        },
        |w, m| w.worst(m),
    );
    plan_format::band::CornerSummary {
        corner: *corner,
        min_s_long: finite_margin(worst.s_long),
        min_s_lat: finite_margin(worst.s_lat),
        min_stop_s_long: finite_margin(stop.s_long),
        min_stop_s_lat: finite_margin(stop.s_lat),
        max_torque_ratio: torque,
        min_normal_force_n: normal,
    }
}

fn v3(v: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Where and how a sample is taken: on leg `leg` (in contact or not), at time `t`, with
/// ṡ² = `x` and s̈ = `u`, and the margins of its stop.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SampleAt {
    pub(crate) leg: usize,
    pub(crate) contact: bool,
    pub(crate) t: f64,
    pub(crate) x: f64,
    pub(crate) u: f64,
    pub(crate) stop: Margins,
}

/// The plan sample at path point `p` with rows `r`, taken `at`; and its own margins (not
/// yet made finite). Takes the support polygon and the number of joints, not a problem: a
/// replan has none.
pub(crate) fn sample_with(
    polygon: &zmp::SupportPolygon,
    n: usize,
    p: &PathPoint,
    r: &PointRows,
    at: &SampleAt,
) -> (Sample, Margins) {
    let SampleAt {
        leg,
        contact,
        t,
        x,
        u,
        stop,
    } = *at;
    let (sd, sdd) = (x.sqrt(), u);
    // At rest q̇ is +0 in every entry (q′·0 would be −0 where q′ < 0): the two samples of
    // a leg junction are then the same bit for bit.
    let qd = if sd == 0.0 {
        JointVector::zeros()
    } else {
        p.dq * sd
    };
    let qdd = p.dq * sdd + p.ddq * (sd * sd);
    let terms = r.zmp.terms_at(sdd, sd * sd);
    let zmp = terms.zmp();
    let m = zmp.map_or(Margins::LIFT_OFF, |z| polygon.margins(&z));
    let w = &r.wrench;
    let vec = |v: &JointVector| JointValues::from_vector(v, n);
    let tau = r.zmp.torque.at(sdd, sd * sd);
    let sample = Sample {
        t,
        s: p.s,
        sd,
        sdd,
        leg,
        q: vec(&p.q),
        qd: vec(&qd),
        qdd: vec(&qdd),
        dq_ds: vec(&p.dq),
        d2q_ds2: vec(&p.ddq),
        tool_position: v3(&p.tool),
        tool_velocity: v3(&(r.tool_dir * sd)),
        contact,
        force: v3(&w.force),
        torque: v3(&w.torque),
        contact_point: v3(&w.point),
        normal_force: terms.n,
        zmp: zmp.map(|z| [z.x, z.y]),
        s_long: finite_margin(m.s_long),
        s_lat: finite_margin(m.s_lat),
        stop_s_long: finite_margin(stop.s_long),
        stop_s_lat: finite_margin(stop.s_lat),
        tau: vec(&tau),
    };
    (sample, m)
}

/// The plan from the tracked path and its time scaling: samples with their states, wrench,
/// torques, margins and stop margins, the legs and the summary. A stage of [`crate::solve`],
/// public for the per-stage bench.
pub fn assemble(
    model: &Model,
    problem: &Problem,
    cov: &CoveragePath,
    tracked: &Tracked,
    profile: &TimeProfile,
    started: Instant,
) -> Plan {
    let (jp, rows) = (&tracked.path, &tracked.rows);
    let stops = stop_margins(model, problem, jp, rows, &profile.x);
    let lambda = problem.limits.critical_percent;
    let (samples, mut summary) = samples(model, cov, tracked, profile, &stops, lambda);
    summarise_coverage(&mut summary, cov);
    summarise_clearance(&mut summary, &tracked.clearance);
    summary.legs = cov.legs.len();
    summary.sample_count = samples.len();
    summary.split = cov.split_note.clone();
    if let Some(band) = &tracked.band {
        let (x, u) = (&profile.x[..], &profile.u[..]);
        summary.band_corners = (band.corners.iter().zip(&band.rows))
            .map(|(corner, rows)| corner_summary(model, problem, jp, rows, x, u, corner))
            .collect();
    }
    summary.removal = Some(crate::removal::of_plan(problem, &samples, &cov.uncovered));
    summary.compute_time_s = started.elapsed().as_secs_f64();
    let legs = leg_infos(cov, jp, &samples);
    Plan {
        format: PLAN_FORMAT.to_string(),
        version: PLAN_VERSION,
        robot: robot_info(model),
        scenario: problem.name.clone(),
        mode: problem.mode,
        limits: problem.limits,
        process: ProcessInfo {
            normal_force_n: problem.process.normal_force_n,
            friction_coefficient: problem.process.friction_coefficient,
            torque_nm: problem.process.torque_nm,
            spindle_sign: problem.process.spindle_sign,
            band: problem.band,
        },
        surface: surface_info(problem),
        room: RoomInfo {
            planes: problem
                .site
                .planes
                .iter()
                .map(|p| PlaneInfo {
                    name: p.name.clone(),
                    point: v3(&p.point),
                    normal: v3(&p.normal),
                })
                .collect(),
            work_plane: problem.site.contact_plane,
        },
        sub_paths: cov.sub_paths.clone(),
        path: path_info(model, problem),
        legs,
        uncovered: cov.uncovered.clone(),
        summary,
        resampled_rate_hz: None,
        samples,
        knots: Vec::new(),
        replan: None,
    }
}

/// Every sample of the plan, with the summary of their times, lengths, margins and torques
/// (margins not yet made finite).
fn samples(
    model: &Model,
    cov: &CoveragePath,
    tracked: &Tracked,
    profile: &TimeProfile,
    stops: &[Margins],
    lambda: f64,
) -> (Vec<Sample>, Summary) {
    let (jp, rows) = (&tracked.path, &tracked.rows);
    let (x, u) = (&profile.x[..], &profile.u[..]);
    let robot = &model.robot;
    let mut samples = Vec::with_capacity(jp.points.len());
    let mut t = 0.0;
    let mut summary = Summary {
        min_s_long: f64::INFINITY,
        min_s_lat: f64::INFINITY,
        min_stop_s_long: f64::INFINITY,
        min_stop_s_lat: f64::INFINITY,
        ..Default::default()
    };
    for (leg, range) in jp.leg_ranges.iter().enumerate() {
        let ds = jp.leg_ds[leg];
        let contact = cov.legs[leg].contact();
        for i in range.clone() {
            if i > range.start {
                let dt = plan_format::interp::segment_time(ds, x[i - 1].sqrt(), x[i].sqrt());
                t += dt;
                if contact {
                    summary.grinding_time_s += dt;
                }
            }
            let stop = stops[i];
            let at = SampleAt {
                leg,
                contact,
                t,
                x: x[i],
                u: u[i],
                stop,
            };
            let (sample, m) =
                sample_with(&model.polygon, robot.dof(), &jp.points[i], &rows[i], &at);
            if m.min() < lambda {
                summary.samples_below_critical += 1;
            }
            if stop.min() < lambda {
                summary.stops_below_critical += 1;
            }
            summary.min_s_long = summary.min_s_long.min(m.s_long);
            summary.min_s_lat = summary.min_s_lat.min(m.s_lat);
            summary.min_stop_s_long = summary.min_stop_s_long.min(stop.s_long);
            summary.min_stop_s_lat = summary.min_stop_s_lat.min(stop.s_lat);
            summary.add_torques(&sample.tau[..], &robot.effort_limit);
            samples.push(sample);
        }
        // Tool path length from the samples (transfer legs are not straight in space).
        let len: f64 = range
            .clone()
            .skip(1)
            .map(|i| (jp.points[i].tool - jp.points[i - 1].tool).norm())
            .sum();
        summary.path_length_m += len;
        if contact {
            summary.grinding_length_m += len;
        }
    }
    summary.duration_s = t;
    (samples, summary)
}

/// The summary's areas and grinding time per area, and its margins made finite.
fn summarise_coverage(summary: &mut Summary, cov: &CoveragePath) {
    summary.region_area_m2 = cov.region_area_m2;
    summary.uncovered_area_m2 = cov
        .uncovered
        .iter()
        .map(|u| u.area_m2)
        .sum::<f64>()
        .min(cov.region_area_m2);
    if summary.uncovered_area_m2 <= 0.0 {
        summary.uncovered_area_m2 = 0.0; // no -0.0 in the file
    }
    let covered = cov.region_area_m2 - summary.uncovered_area_m2;
    summary.grinding_time_per_m2_s = if covered > 0.0 {
        summary.grinding_time_s / covered
    } else {
        0.0
    };
    for v in [
        &mut summary.min_s_long,
        &mut summary.min_s_lat,
        &mut summary.min_stop_s_long,
        &mut summary.min_stop_s_lat,
    ] {
        *v = finite_margin(*v);
    }
}

/// The least clearance in the air and in contact over every leg.
fn summarise_clearance(summary: &mut Summary, clearance: &[LegClearance]) {
    let finite = |v: f64| v.is_finite().then_some(v);
    summary.min_air_clearance_m = finite(
        clearance
            .iter()
            .map(|c| c.min_air_m)
            .fold(f64::INFINITY, f64::min),
    );
    summary.min_contact_clearance_m = finite(
        clearance
            .iter()
            .map(|c| c.min_contact_m)
            .fold(f64::INFINITY, f64::min),
    );
}

/// Each leg's kind, sub-path, samples and times.
fn leg_infos(cov: &CoveragePath, jp: &JointPath, samples: &[Sample]) -> Vec<LegInfo> {
    jp.leg_ranges
        .iter()
        .zip(&cov.legs)
        .map(|(r, l)| {
            let own = &samples[r.clone()];
            LegInfo {
                kind: l.kind,
                sub_path: l.sub_path,
                first_sample: r.start,
                end_sample: r.end,
                start_t: own.first().map(|s| s.t),
                end_t: own.last().map(|s| s.t),
                pieces: piece_infos(l, jp.points[r.start].s),
            }
        })
        .collect()
}

/// A grind leg's pieces along the path, the leg starting at path position `s0`.
fn piece_infos(leg: &crate::path::Leg, s0: f64) -> Vec<plan_format::PieceInfo> {
    leg.pieces
        .iter()
        .map(|p| plan_format::PieceInfo {
            kind: p.kind,
            pass: p.pass,
            s_start: s0 + p.s0,
            s_end: s0 + p.s0 + p.length(),
        })
        .collect()
}

/// The worked surface and its region.
fn surface_info(problem: &Problem) -> SurfaceInfo {
    let surface = &problem.site.surface;
    SurfaceInfo {
        kind: surface.kind,
        origin: v3(&surface.origin),
        x_axis: v3(&surface.x_axis),
        y_axis: v3(&surface.y_axis),
        normal: v3(&surface.normal),
        region: [
            problem.region.min.x,
            problem.region.min.y,
            problem.region.max.x,
            problem.region.max.y,
        ],
        region_polygon: problem.region.shape.as_ref().map(|r| r.to_info()),
    }
}

/// How the path was laid out: strokes, split, disc, overlap and overruns.
fn path_info(model: &Model, problem: &Problem) -> PathInfo {
    PathInfo {
        stroke: problem.stroke,
        split: problem.split,
        disc_diameter_m: problem.tool.disc_diameter_m,
        disc_thickness_m: model.description.disc_thickness_m,
        overlap_m: problem.tool.overlap_m,
        overrun_m: problem.region.overrun_m,
        step_axis: match problem.stroke {
            crate::settings::Stroke::Vertical => [1.0, 0.0],
            crate::settings::Stroke::Horizontal => [0.0, 1.0],
        },
    }
}

fn robot_info(model: &Model) -> RobotInfo {
    let r = &model.robot;
    let d = &model.description;
    let n = r.dof();
    let names: Vec<String> = r.joint_names().map(String::from).collect();
    RobotInfo {
        name: d.display_name.clone(),
        urdf: absolute(&d.urdf_path),
        sidecar: absolute(&d.path),
        joint_names: names.clone(),
        tool_frame: r.bodies[r.tool_body].name.clone(),
        support_polygon: d.support_polygon.clone(),
        locked: (0..n)
            .filter(|&i| r.is_locked(i))
            .map(|i| (names[i].clone(), r.lower[i]))
            .collect(),
        velocity_limits: r.velocity_limit.as_slice()[..n].to_vec(),
        effort_limits: finite_or_none(&r.effort_limit, n),
        accel_limits: finite_or_none(&r.accel_limit, n),
        lower_limits: d.robot.lower.as_slice()[..n].to_vec(),
        upper_limits: d.robot.upper.as_slice()[..n].to_vec(),
    }
}

/// The first `n` entries, `None` where infinite (no limit).
fn finite_or_none(v: &JointVector, n: usize) -> Vec<Option<f64>> {
    v.as_slice()[..n]
        .iter()
        .map(|&e| e.is_finite().then_some(e))
        .collect()
}

/// Absolute form of a path (so that `verify` works from any directory); as given if the
/// file system cannot resolve it.
fn absolute(p: &std::path::Path) -> String {
    std::fs::canonicalize(p)
        .unwrap_or_else(|_| p.to_path_buf())
        .display()
        .to_string()
}

/// A plan with a non-finite number is never returned (JSON cannot even hold it).
pub(crate) fn check_finite(plan: &Plan) -> Result<(), PlanError> {
    if !plan.summary.duration_s.is_finite() {
        return Err(PlanError::NonFinite {
            what: "duration",
            sample: plan.samples.len(),
        });
    }
    for (i, s) in plan.samples.iter().enumerate() {
        let scalars = [
            s.t,
            s.s,
            s.sd,
            s.sdd,
            s.normal_force,
            s.s_long,
            s.s_lat,
            s.stop_s_long,
            s.stop_s_lat,
        ];
        let vectors =
            s.q.iter()
                .chain(&s.tau)
                .chain(&s.qd)
                .chain(&s.qdd)
                .chain(&s.dq_ds)
                .chain(&s.d2q_ds2);
        if scalars.iter().chain(vectors).any(|v| !v.is_finite()) {
            return Err(PlanError::NonFinite {
                what: "value",
                sample: i,
            });
        }
    }
    Ok(())
}
