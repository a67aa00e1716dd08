//! `planner-cli verify plan.json`: independent re-evaluation; exit 1 on any violation.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use planner::Plan;

#[derive(clap::Args)]
pub struct Args {
    plan: PathBuf,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
    /// PLAN is a replanned remainder (`planner-cli replan`) of this plan: check it as its
    /// continuation (continuity at the switch, the same joint path) besides its own checks.
    #[arg(long, value_name = "OLD.json")]
    splice_of: Option<PathBuf>,
}

pub fn run(args: &Args) -> Result<ExitCode> {
    let plan = Plan::read(&args.plan)?;
    let Some(old) = &args.splice_of else {
        let rep = verify::verify(&plan)?;
        if args.json {
            println!("{}", serde_json::to_string_pretty(&rep)?);
        } else {
            print_report(args, &plan, &rep);
        }
        return Ok(exit(rep.ok()));
    };
    let old = Plan::read(old)?;
    let splice = verify::verify_splice(&old, &plan)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&splice)?);
    } else {
        println!(
            "splice: continues leg {} of the old plan at t = {:.6} s; gaps Δt {:.1e} s, Δs {:.1e} m, Δṡ {:.1e} m/s, Δq {:.1e}; off the old joint path by at most {:.1e}",
            splice.first_leg, splice.switch_t, splice.gap_t, splice.gap_s, splice.gap_sd, splice.gap_q, splice.max_path_deviation
        );
        if let Some(m) = splice.resume_stop_margin {
            println!("  the planned stop before the resume: worst margin {m:.3} %");
        }
        for p in &splice.problems {
            println!("  SPLICE PROBLEM: {p}");
        }
        print_report(args, &plan, &splice.report);
    }
    Ok(exit(splice.ok()))
}

fn exit(ok: bool) -> ExitCode {
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

fn print_report(args: &Args, plan: &Plan, rep: &verify::VerifyReport) {
    {
        let lam = plan.limits.critical_percent;
        let samples = match plan.resampled_rate_hz {
            Some(r) => format!("{} samples at {r} Hz from {} knots", rep.samples, rep.knots),
            None => format!("{} samples", rep.samples),
        };
        println!(
            "verify: {} ({samples}, {} interpolated points, {} stop points; critical line {lam} %)",
            args.plan.display(),
            rep.interpolated_points,
            rep.stop_points
        );
        println!(
            "  worst at samples        S_long {:.3} %, S_lat {:.3} %",
            rep.worst_s_long, rep.worst_s_lat
        );
        let pair = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => format!("S_long {a:.3} %, S_lat {b:.3} %"),
            _ => "not evaluated".to_string(),
        };
        println!(
            "  worst between samples   {}",
            pair(rep.worst_between_s_long, rep.worst_between_s_lat)
        );
        println!(
            "  worst emergency stop    {}",
            pair(rep.worst_stop_s_long, rep.worst_stop_s_lat)
        );
        println!(
            "  max tool speed          {:.4} m/s (limit {})",
            rep.max_tool_speed_m_s, plan.limits.tool_speed_m_s
        );
        println!(
            "  max joint speed         {:.1} % of its limit",
            rep.max_joint_speed_ratio * 100.0
        );
        println!(
            "  max joint torque        {:.1} % of its effort limit",
            rep.max_torque_ratio * 100.0
        );
        println!(
            "  min air clearance       {} (needs {:.1} mm){}",
            rep.min_air_clearance_m
                .map_or("no air move".to_string(), crate::plan_cmd::millimetres),
            plan.limits.clearance_m * 1e3,
            if rep.collision_checked {
                ""
            } else {
                "; NOT CHECKED: the robot sidecar did not load"
            }
        );
        println!(
            "  max tool position error {:.2e} m; max reported-margin error {:.2e} %",
            rep.max_tool_position_error_m, rep.max_reported_margin_error
        );
        print_removal(rep);
        if plan.resampled_rate_hz.is_some() {
            println!("  resampled plan: every sample checked on the trajectory of the planner's knots (time, time law, joint path, wrench); the states between knots and the stops from every knot and sample checked as well");
        }
        for c in &rep.band_corners {
            let r = &c.report;
            let k = &c.corner;
            let state = if k.contact {
                format!("F_N {} N, μ {}", k.normal_force_n, k.friction_coefficient)
            } else {
                "disc off the surface".to_string()
            };
            println!(
                "  band corner {state}: worst at samples S_long {:.3} %, S_lat {:.3} %; between {}; stop {}; torque {:.1} %; {}",
                r.worst_s_long,
                r.worst_s_lat,
                pair(r.worst_between_s_long, r.worst_between_s_lat),
                pair(r.worst_stop_s_long, r.worst_stop_s_lat),
                r.max_torque_ratio * 100.0,
                if r.ok() { "no violation".to_string() } else { format!("VIOLATIONS {:?}", r.violation_counts) }
            );
        }
        if rep.ok() {
            println!("  no violation");
        } else {
            for (kind, n) in &rep.violation_counts {
                println!("  VIOLATION {kind}: {n}");
            }
            for v in rep.violations.iter().take(10) {
                if let Some(tol) = v.tolerance {
                    println!(
                        "    {}: verify {:.6} vs the plan's {:.6} (|Δ| {:.6}, tolerance {:.6})",
                        v.kind,
                        v.value,
                        v.limit,
                        (v.value - v.limit).abs(),
                        tol
                    );
                    continue;
                }
                println!(
                    "    {} at {} {} (t = {:.3} s): {:.4} vs limit {:.4}",
                    v.kind,
                    if v.knot { "knot" } else { "sample" },
                    v.sample,
                    v.t,
                    v.value,
                    v.limit
                );
            }
        }
    }
}

/// Verify's removal figures and how far the plan's are from them.
fn print_removal(rep: &verify::VerifyReport) {
    use verify::removal::Class;
    let Some(check) = &rep.removal else {
        println!("  removal                 not checked: the plan reports none (no summary.removal: a replanned remainder)");
        return;
    };
    let Some(f) = &check.figures else {
        println!(
            "  removal                 NO RASTER: {}",
            check.problem.as_deref().unwrap_or("")
        );
        return;
    };
    println!(
        "  removal (verify's)      cleared {:.1} %, under {:.1} %, untouched {:.1} %, over {:.1} % of {:.4} m² ({}, ≥ {}, > {}); p95 {:.2}, peak {:.2}",
        f.percent(Class::Cleared),
        f.percent(Class::Under),
        f.percent(Class::Untouched),
        f.percent(Class::Over),
        f.region_m2,
        f.influence.name(),
        f.targets.min,
        f.targets.max,
        f.p95,
        f.peak
    );
    let diffs: Vec<String> = check
        .areas
        .iter()
        .map(|a| format!("{} {:.6}", a.class, a.difference_m2()))
        .collect();
    println!(
        "    vs the plan's         |Δ| m²: {}; tolerance {:.6} m² ({:.3} m of piece outlines × 5 mm)",
        diffs.join(", "),
        check.tolerance_m2,
        check.boundary_m
    );
    if let Some(m) = &check.map {
        println!(
            "    vs the plan's pieces  cells of another class {:.6} m²; off the plan's boundaries (verify's class): cleared {:.6}, under {:.6}, untouched {:.6}, over {:.6} m² (tolerance {:.6} m² each)",
            m.differing_m2,
            m.unexplained_m2.cleared,
            m.unexplained_m2.under,
            m.unexplained_m2.untouched,
            m.unexplained_m2.over,
            verify::removal::MAP_TOLERANCE_M2
        );
    }
}
