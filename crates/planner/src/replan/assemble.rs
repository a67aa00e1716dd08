//! The new plan from the continuation's legs and their profiles: one clock running on from
//! the state, the samples of every leg (with the stops from them), the original's header
//! and the remainder's summary.

use std::time::Instant;

use kinematics::JointVector;
use nalgebra::Vector3;
use rayon::prelude::*;

use super::base::Base;
use super::parts::LegWork;
use super::parts::Loc;
use super::request::Conditions;
use crate::estop::leg_stop_margins;
use plan_format::plan::ReplanInfo;
use plan_format::plan::{LegInfo, Plan, Sample, Summary};
use plan_format::PieceInfo;
use zmp::Margins;

impl Base {
    /// The new plan from the legs' profiles.
    pub(super) fn assemble(
        &self,
        c: &Conditions,
        work: &[LegWork],
        loc: &Loc,
        info: ReplanInfo,
        started: Instant,
    ) -> Plan {
        let old = &self.plan;
        let times = clock(work, loc.t);
        let samples = self.samples(c, work, &times);
        let legs = leg_infos(old, work, &samples);
        let mut limits = old.limits;
        limits.tool_speed_m_s = c.tool_speed;
        limits.tool_accel_m_s2 = c.tool_accel;
        limits.critical_percent = c.critical;
        limits.stop_distance_m = c.stop_distance;
        let mut process = old.process.clone();
        process.normal_force_n = c.normal_force;
        process.friction_coefficient = c.friction;
        process.torque_nm = c.disc_torque.abs();
        let summary = summarise(
            old,
            &self.ctx.robot.effort_limit,
            &samples,
            &legs,
            c.critical,
            started,
        );
        Plan {
            limits,
            process,
            legs,
            summary,
            samples,
            knots: Vec::new(),
            resampled_rate_hz: None,
            replan: Some(info),
            ..old_header(old)
        }
    }

    /// Every leg's samples in order (on the pool), at the instants `times`: each leg's stop
    /// margins, then the samples made straight into the plan's list.
    fn samples(&self, c: &Conditions, work: &[LegWork], times: &[Vec<f64>]) -> Vec<Sample> {
        let polygon = &self.ctx.polygon;
        let n_dof = self.ctx.robot.dof();
        let stops: Vec<Vec<Margins>> = work
            .par_iter()
            .map(|w| leg_stop_margins(polygon, &w.rows, &w.points, c.stop_distance, &w.profile.x))
            .collect();
        let at: Vec<(usize, usize)> = (work.iter().enumerate())
            .flat_map(|(j, w)| (0..w.rows.len()).map(move |i| (j, i)))
            .collect();
        at.par_iter()
            .with_min_len(SAMPLES_PER_TASK)
            .map(|&(j, i)| {
                let w = &work[j];
                let (x, u) = (&w.profile.x, &w.profile.u);
                let at = crate::assemble::SampleAt {
                    leg: j,
                    contact: w.contact,
                    t: times[j][i],
                    x: x[i],
                    u: if i + 1 < w.rows.len() { u[i] } else { u[i - 1] },
                    stop: stops[j][i],
                };
                crate::assemble::sample_with(polygon, n_dof, &w.points[i], &w.rows[i], &at).0
            })
            .collect()
    }
}

/// Samples per task of the pool.
const SAMPLES_PER_TASK: usize = 64;

/// Every leg's sample instants from `t` on, in order (a running sum, as the planner's).
fn clock(work: &[LegWork], mut t: f64) -> Vec<Vec<f64>> {
    work.iter()
        .map(|w| {
            let x = &w.profile.x;
            (0..x.len())
                .map(|i| {
                    if i > 0 {
                        let ds = if i == 1 { w.start.first_ds } else { w.ds };
                        t += plan_format::interp::segment_time(ds, x[i - 1].sqrt(), x[i].sqrt());
                    }
                    t
                })
                .collect()
        })
        .collect()
}

/// The legs of the new plan: each one's kind, sub-path, samples and span; a grind leg's
/// pieces those of the original's leg it is (a part of), cut to its samples.
fn leg_infos(old: &Plan, work: &[LegWork], samples: &[Sample]) -> Vec<LegInfo> {
    let mut legs = Vec::with_capacity(work.len());
    let mut first = 0;
    for w in work {
        let run = &samples[first..first + w.rows.len()];
        let pieces = match (w.leg.map(|l| &old.legs[l]), run.first().zip(run.last())) {
            (Some(o), Some((a, b))) => (o.pieces.iter())
                .filter(|p| p.s_end > a.s && p.s_start < b.s)
                .map(|p| PieceInfo {
                    s_start: p.s_start.max(a.s),
                    s_end: p.s_end.min(b.s),
                    ..p.clone()
                })
                .collect(),
            _ => Vec::new(),
        };
        legs.push(LegInfo {
            kind: w.kind,
            sub_path: w.sub_path,
            first_sample: first,
            end_sample: first + run.len(),
            start_t: run.first().map(|s| s.t),
            end_t: run.last().map(|s| s.t),
            pieces,
        });
        first += run.len();
    }
    legs
}

/// The original's header fields (robot, scenario, surface, room, sub-paths, path layout,
/// uncovered areas), with nothing else.
fn old_header(old: &Plan) -> Plan {
    Plan {
        format: old.format.clone(),
        version: old.version,
        robot: old.robot.clone(),
        scenario: old.scenario.clone(),
        mode: old.mode,
        limits: old.limits,
        process: old.process.clone(),
        surface: old.surface.clone(),
        room: old.room.clone(),
        sub_paths: old.sub_paths.clone(),
        path: old.path.clone(),
        legs: Vec::new(),
        uncovered: old.uncovered.clone(),
        summary: Summary::default(),
        resampled_rate_hz: None,
        samples: Vec::new(),
        knots: Vec::new(),
        replan: None,
    }
}

/// The remainder's summary from its samples: its duration and lengths, its worst margins
/// and torques; the region's areas are the original's, and so are the clearances (the
/// remainder is part of the original's path: at least the original's).
fn summarise(
    old: &Plan,
    effort: &JointVector,
    samples: &[Sample],
    legs: &[LegInfo],
    lambda: f64,
    started: Instant,
) -> Summary {
    let o = &old.summary;
    let mut s = Summary {
        region_area_m2: o.region_area_m2,
        uncovered_area_m2: o.uncovered_area_m2,
        min_air_clearance_m: o.min_air_clearance_m,
        min_contact_clearance_m: o.min_contact_clearance_m,
        legs: legs.len(),
        split: o.split.clone(),
        ..Default::default()
    };
    for l in legs {
        let run = &samples[l.first_sample..l.end_sample];
        for w in run.windows(2) {
            let len =
                (Vector3::from(w[1].tool_position) - Vector3::from(w[0].tool_position)).norm();
            s.path_length_m += len;
            if w[0].contact {
                s.grinding_length_m += len;
                s.grinding_time_s += w[1].t - w[0].t;
            }
        }
    }
    crate::resample::summarise(&mut s, samples, effort, lambda);
    s.duration_s = samples.last().map_or(0.0, |l| l.t) - samples.first().map_or(0.0, |f| f.t);
    let covered = s.region_area_m2 - s.uncovered_area_m2;
    s.grinding_time_per_m2_s = if covered > 0.0 {
        s.grinding_time_s / covered
    } else {
        0.0
    };
    s.compute_time_s = started.elapsed().as_secs_f64();
    s
}
