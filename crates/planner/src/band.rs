//! The rows of a force band's corners (docs/robust-band.md). The wrench enters a point's rows
//! only through their constant terms (the ZMP sums and torques at rest), so each corner's
//! rows are the nominal rows' motion terms with the constant terms of the corner's wrench,
//! evaluated at the point's pose. The time scaling then keeps every corner's rows, each
//! corner through the same row sources as a single value ([`crate::leg_constraints::LegConstraints::band`]).

use kinematics::{forward_kinematics, static_torques, KinState};
use plan_format::band::{Corner, ForceBand};
use zmp::rows::rows_from_terms;
use zmp::{static_terms, TorqueTerms, Wrench};

use crate::joint_path::{JointPath, PathPoint};
use crate::model::Model;
use crate::path::Leg;
use crate::point_rows::{actuator_slack, wrench_under, PathRows, PointRows, MIN_NORMAL_FORCE_N};
use crate::problem::Problem;

/// The rows of every corner of a band, in [`ForceBand::corners`] order.
pub(crate) struct BandRows {
    pub(crate) corners: Vec<Corner>,
    pub(crate) rows: Vec<PathRows>,
}

impl BandRows {
    /// The corners' rows along `path` (legs `legs`) from its nominal rows `nominal`, for the
    /// critical line `lambda` (%) the nominal rows keep.
    pub(crate) fn build(
        model: &Model,
        problem: &Problem,
        band: &ForceBand,
        path: &JointPath,
        legs: &[Leg],
        nominal: &PathRows,
        lambda: f64,
    ) -> Self {
        let corners = band.corners();
        let rows = corners
            .iter()
            .map(|c| corner_rows(model, problem, c, path, legs, nominal, lambda))
            .collect();
        BandRows { corners, rows }
    }
}

/// The wrench at a point of `leg` at `corner`: none off the surface.
fn corner_wrench(problem: &Problem, corner: &Corner, leg: &Leg, p: &PathPoint) -> Wrench {
    if !corner.contact {
        return Wrench::zero(p.tool);
    }
    let process = zmp::ProcessParams {
        normal_force_n: corner.normal_force_n,
        friction_coefficient: corner.friction_coefficient,
        ..problem.process
    };
    wrench_under(&problem.site.surface, &process, leg, p)
}

fn corner_rows(
    model: &Model,
    problem: &Problem,
    corner: &Corner,
    path: &JointPath,
    legs: &[Leg],
    nominal: &PathRows,
    lambda: f64,
) -> PathRows {
    let pairs: Vec<(&PathPoint, &PointRows)> = path.points.iter().zip(nominal.iter()).collect();
    let chunks = crate::parallel::map_chunks(
        &pairs,
        |chunk, ws| {
            chunk
                .iter()
                .map(|(p, r)| {
                    forward_kinematics(&model.robot, ws, &p.q);
                    let w = corner_wrench(problem, corner, &legs[p.leg], p);
                    let z = &r.zmp;
                    let torque = TorqueTerms {
                        constant: static_torques(&model.robot, ws, &w.external()),
                        ..z.torque
                    };
                    let t0 = static_terms(&model.robot, ws, &w);
                    let zmp = rows_from_terms(
                        [z.terms_sdd, z.terms_sd2, t0],
                        torque,
                        &model.polygon,
                        lambda,
                        MIN_NORMAL_FORCE_N,
                    );
                    PointRows {
                        actuator_slack: actuator_slack(
                            &model.actuators,
                            &torque,
                            (&r.dq, &r.ddq),
                            r.stop_torque_use(),
                        ),
                        zmp,
                        wrench: w,
                        ..**r
                    }
                })
                .collect::<Vec<PointRows>>()
        },
        &KinState::new(&model.robot),
    );
    let all: Vec<PointRows> = chunks.into_iter().flatten().collect();
    PathRows::from_legs(
        path.leg_ranges
            .iter()
            .map(|r| all[r.clone()].to_vec())
            .collect(),
    )
}
