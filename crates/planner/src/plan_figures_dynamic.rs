//! The phase plane's torque and ZMP caps: for each sample, the largest ṡ at which its state
//! (its q, q′, q″, its own s̈ and process wrench) keeps every joint torque within its effort
//! limit and both margins at or above λ_DC. They need the robot's masses, loaded from the
//! URDF and sidecar the plan names (as verify does).

use kinematics::joint_vector;

use crate::plan::Plan;
use verify::{load, wrench_at};

/// Per sample (in plan order): the torque cap and the ZMP cap on ṡ; +∞ where the limit is
/// not reached below `2 ·` the tool-speed limit (far above the picture), NaN where the
/// sample's own state is already past it.
pub struct DynamicCaps {
    pub torque: Vec<f64>,
    pub zmp: Vec<f64>,
}

pub fn dynamic_caps(plan: &Plan) -> Result<DynamicCaps, String> {
    let mut c = load(plan).map_err(|e| e.to_string())?;
    let n = c.robot.dof();
    let effort = c.robot.effort_limit;
    let lam = plan.limits.critical_percent;
    let x_top = (2.0 * plan.limits.tool_speed_m_s).powi(2);
    let mut out = DynamicCaps {
        torque: Vec::with_capacity(plan.samples.len()),
        zmp: Vec::with_capacity(plan.samples.len()),
    };
    for s in &plan.samples {
        let (q, d1, d2) = (
            joint_vector(&s.q),
            joint_vector(&s.dq_ds),
            joint_vector(&s.d2q_ds2),
        );
        let w = wrench_at(s, nalgebra::Vector3::from(s.contact_point));
        // The state at ṡ² = x with the sample's s̈: q̇ = q′ṡ, q̈ = q′s̈ + q″ṡ².
        let mut at = |x: f64| {
            let (m, _) = c.margins(&q, &(d1 * x.sqrt()), &(d1 * s.sdd + d2 * x), &w);
            (m.min(), c.torques(&w))
        };
        // Torques are affine in x: the cap is where the first joint reaches ±effort.
        let (_, tau0) = at(0.0);
        let (_, tau1) = at(1.0);
        let mut x_tau = f64::INFINITY;
        for k in 0..n {
            let (e, a, b) = (effort[k], tau0[k], tau1[k] - tau0[k]);
            if !e.is_finite() || b == 0.0 {
                continue;
            }
            let x = if b > 0.0 { (e - a) / b } else { (-e - a) / b };
            x_tau = x_tau.min(x);
        }
        out.torque
            .push(if x_tau < 0.0 { f64::NAN } else { x_tau.sqrt() });
        // The margins are not affine in x (the ZMP is a ratio): bisect from the sample's own
        // ṡ² for the first x where the worse margin drops below λ_DC.
        let x0 = s.sd * s.sd;
        let cap = if at(x0).0 < lam {
            f64::NAN
        } else if at(x_top).0 >= lam {
            f64::INFINITY
        } else {
            let (mut lo, mut hi) = (x0, x_top);
            // Step up first so a dip and recovery between x0 and x_top is not skipped.
            let steps = 16;
            for k in 1..=steps {
                let x = x0 + (x_top - x0) * k as f64 / steps as f64;
                if at(x).0 < lam {
                    hi = x;
                    break;
                }
                lo = x;
            }
            for _ in 0..50 {
                let mid = 0.5 * (lo + hi);
                if at(mid).0 >= lam {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo.sqrt()
        };
        out.zmp.push(cap);
    }
    Ok(out)
}
