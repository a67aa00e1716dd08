//! A job's removal: every placement's plan over its own region, and the job's whole surface
//! with the placements' removals added where they overlap. A placement's plan has its own
//! surface frame; `uv_offset_m` shifts its surface coordinates into the job's (job = plan +
//! offset), so every plan's contact motion lands on one raster of the job's surface.

use std::path::Path;

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use verify::removal::{
    figures, surface_coordinates, trajectory, Class, Raster, Region, RemovalFigures,
    RemovalSummary, Tool, REMOVAL_CELL_M,
};

use super::{describe, lenient, measure_plan, per_cleared, share, PlanRemoval, Settings};

/// What the command reads of a `job.json` (job format 2 or 3).
#[derive(Deserialize)]
struct JobFile {
    format: String,
    version: u32,
    surface: String,
    wall: Rect,
    #[serde(default)]
    outline_m: Option<Vec<[f64; 2]>>,
    #[serde(default)]
    keep_outs: Vec<KeepOut>,
    placements: Vec<Placement>,
    summary: Option<JobSummary>,
}

#[derive(Deserialize)]
struct Rect {
    u: [f64; 2],
    v: [f64; 2],
}

#[derive(Deserialize)]
struct KeepOut {
    polygon_m: Vec<[f64; 2]>,
}

#[derive(Deserialize)]
struct Placement {
    index: usize,
    plan_file: Option<String>,
    uv_offset_m: [f64; 2],
}

#[derive(Deserialize)]
struct JobSummary {
    total_time_s: f64,
}

/// One placement's figures.
#[derive(Serialize)]
pub(crate) struct PlacementRemoval {
    index: usize,
    #[serde(flatten)]
    removal: PlanRemoval,
}

/// A job's figures.
#[derive(Serialize)]
pub(crate) struct JobRemoval {
    file: String,
    version: u32,
    surface: String,
    placements: Vec<PlacementRemoval>,
    /// Placements the planner returned no plan for.
    unplanned: Vec<usize>,
    /// The whole surface (its outline less the keep-outs), every plan's removal added.
    whole_surface: RemovalFigures,
    /// Σ of the placements' plan durations (s).
    plans_time_s: f64,
    plans_s_per_cleared_m2: Option<f64>,
    /// The job's total time: plans, arm moves, base drives, set-ups (s).
    total_time_s: Option<f64>,
    total_s_per_cleared_m2: Option<f64>,
}

/// Measures the job whose `job.json` is `file`; `settings` picks the influence and targets
/// from the first plan's reported removal (every placement shares the job's scenario).
pub(crate) fn measure(
    file: &Path,
    settings: impl Fn(Option<&RemovalSummary>) -> Result<Settings>,
) -> Result<JobRemoval> {
    let text = lenient::read(file)?;
    let job: JobFile = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a zmpath job", file.display()))?;
    if job.format != "zmpath-job" {
        bail!(
            "{}: format is '{}', expected 'zmpath-job'",
            file.display(),
            job.format
        );
    }
    let dir = file.parent().unwrap_or(Path::new("."));
    let bounds = [job.wall.u[0], job.wall.v[0], job.wall.u[1], job.wall.v[1]];
    let mut whole =
        Raster::new(bounds, REMOVAL_CELL_M).with_context(|| file.display().to_string())?;
    let mut chosen: Option<Settings> = None;
    let (mut placements, mut unplanned) = (Vec::new(), Vec::new());
    for p in &job.placements {
        let Some(name) = &p.plan_file else {
            unplanned.push(p.index);
            continue;
        };
        let path = dir.join(name);
        let plan = lenient::read_plan(&path)?;
        let s = match chosen {
            Some(s) => s,
            None => *chosen.insert(settings(plan.summary.removal.as_ref())?),
        };
        placements.push(PlacementRemoval {
            index: p.index,
            removal: measure_plan(&path, &plan, s)?,
        });
        let tool = Tool::of_plan(&plan, s.influence).with_context(|| path.display().to_string())?;
        let to_uv = surface_coordinates(&plan.surface);
        let o = p.uv_offset_m;
        let to_job = |x: &[f64; 3]| {
            let uv = to_uv(x);
            [uv[0] + o[0], uv[1] + o[1]]
        };
        whole.add_contact_motion(trajectory(&plan), &to_job, &tool);
    }
    let Some(s) = chosen else {
        bail!("{}: placements: no placement has a plan", file.display());
    };
    let region = Region {
        bounds,
        outline: job.outline_m,
        keep_outs: job.keep_outs.into_iter().map(|k| k.polygon_m).collect(),
    };
    let whole_surface = figures(&whole, &region, s.targets, s.influence);
    let plans_time_s = placements.iter().map(|p| p.removal.duration_s).sum();
    let total_time_s = job.summary.map(|s| s.total_time_s);
    Ok(JobRemoval {
        file: file.display().to_string(),
        version: job.version,
        surface: job.surface,
        placements,
        unplanned,
        plans_s_per_cleared_m2: per_cleared(plans_time_s, &whole_surface),
        total_s_per_cleared_m2: total_time_s.and_then(|t| per_cleared(t, &whole_surface)),
        whole_surface,
        plans_time_s,
        total_time_s,
    })
}

/// The job's figures as text: a line per placement, then the whole surface.
pub(crate) fn print(r: &JobRemoval) {
    let w = &r.whole_surface;
    println!(
        "removal: {} (job format {}, {}, {} placements with a plan; {}; verify's raster, {} mm cells)",
        r.file,
        r.version,
        r.surface,
        r.placements.len(),
        describe(w),
        w.cell_m * 1e3
    );
    println!("  placement  region     cleared            under              untouched          over               p95 / peak   duration  s per cleared m²");
    for p in &r.placements {
        let f = &p.removal.figures;
        println!(
            "  {:02}         {:.4} m²  {}  {}  {}  {}  {:.2} / {:.2}  {:7.2} s  {}",
            p.index,
            f.region_m2,
            share(f, Class::Cleared),
            share(f, Class::Under),
            share(f, Class::Untouched),
            share(f, Class::Over),
            f.p95,
            f.peak,
            p.removal.duration_s,
            seconds(p.removal.s_per_cleared_m2)
        );
    }
    for i in &r.unplanned {
        println!("  {i:02}         no plan");
    }
    println!(
        "  whole surface (the placements' removals added where they overlap): region {:.4} m²",
        w.region_m2
    );
    println!(
        "    cleared {}, under {}, untouched {}, over {}; p95 / peak {:.2} / {:.2}",
        share(w, Class::Cleared),
        share(w, Class::Under),
        share(w, Class::Untouched),
        share(w, Class::Over),
        w.p95,
        w.peak
    );
    println!(
        "    time: the plans {:.1} s ({} per cleared m²); the job in all {} ({} per cleared m²)",
        r.plans_time_s,
        seconds(r.plans_s_per_cleared_m2),
        r.total_time_s.map_or("–".into(), |t| format!("{t:.1} s")),
        seconds(r.total_s_per_cleared_m2)
    );
}

fn seconds(s: Option<f64>) -> String {
    s.map_or("–".into(), |s| format!("{s:.1} s"))
}
