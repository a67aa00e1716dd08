//! `planner-cli removal PLAN.json|JOBDIR [--min M] [--max M] [--influence uniform|preston]
//! [--json]`: verify's removal raster of any plan file (plan format 2 or 3, so that plans of
//! older builds can be measured), or of every placement of a job and of its whole surface.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use serde::Serialize;
use verify::removal::{Class, Influence, RemovalFigures, RemovalSummary, Targets};

mod job;
mod lenient;

#[derive(clap::Args)]
pub struct Args {
    /// A plan file (format 2 or 3), or a job directory (or its job.json).
    path: PathBuf,
    /// Least removal that clears a cell (default: the plan's own, else 0.75).
    #[arg(long)]
    min: Option<f64>,
    /// Most removal before a cell is over-ground (default: the plan's own, else 1.5).
    #[arg(long)]
    max: Option<f64>,
    /// Influence function (default: the plan's own, else uniform).
    #[arg(long, value_enum)]
    influence: Option<InfluenceArg>,
    /// Print the figures as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum InfluenceArg {
    Uniform,
    Preston,
}

/// What the figures are counted with: the flags, else what the plan reports, else the
/// scenario defaults.
#[derive(Clone, Copy)]
pub(crate) struct Settings {
    pub(crate) influence: Influence,
    pub(crate) targets: Targets,
}

impl Args {
    fn settings(&self, reported: Option<&RemovalSummary>) -> Result<Settings> {
        let influence = match self.influence {
            Some(InfluenceArg::Uniform) => Influence::Uniform,
            Some(InfluenceArg::Preston) => Influence::Preston,
            None => reported.map_or(Influence::Uniform, |r| r.influence),
        };
        let defaults = reported.map_or(Targets::default(), |r| Targets {
            min: r.min,
            max: r.max,
        });
        let targets = Targets {
            min: self.min.unwrap_or(defaults.min),
            max: self.max.unwrap_or(defaults.max),
        };
        let targets = verify::removal::check_targets(targets).context("--min/--max")?;
        Ok(Settings { influence, targets })
    }
}

/// One plan's figures with its time.
#[derive(Serialize)]
pub(crate) struct PlanRemoval {
    /// The file.
    pub(crate) file: String,
    /// Its plan format version.
    pub(crate) version: u32,
    /// Verify's figures.
    pub(crate) figures: RemovalFigures,
    /// First to last sample (s).
    pub(crate) duration_s: f64,
    /// `duration_s` per cleared m² (None when nothing is cleared).
    pub(crate) s_per_cleared_m2: Option<f64>,
}

pub fn run(args: &Args) -> Result<ExitCode> {
    let plan = match lenient::open(&args.path)? {
        lenient::Input::Plan(plan) => plan,
        lenient::Input::Job(file) => {
            let report = job::measure(&file, |summary| args.settings(summary))?;
            if args.json {
                println!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                job::print(&report);
            }
            return Ok(ExitCode::SUCCESS);
        }
    };
    let settings = args.settings(plan.summary.removal.as_ref())?;
    let measured = measure_plan(&args.path, &plan, settings)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&measured)?);
    } else {
        println!(
            "removal: {} (plan format {}; {}; verify's raster, {} mm cells)",
            measured.file,
            measured.version,
            describe(&measured.figures),
            measured.figures.cell_m * 1e3
        );
        print_figures(&measured);
    }
    Ok(ExitCode::SUCCESS)
}

/// Verify's figures of one plan over its own region.
pub(crate) fn measure_plan(path: &Path, plan: &planner::Plan, s: Settings) -> Result<PlanRemoval> {
    let figures = verify::removal::measure(plan, s.influence, s.targets)
        .with_context(|| format!("{}", path.display()))?;
    let trajectory = verify::removal::trajectory(plan);
    let duration_s = match (trajectory.first(), trajectory.last()) {
        (Some(a), Some(b)) => b.t - a.t,
        _ => 0.0,
    };
    if !duration_s.is_finite() {
        bail!("{}: the samples' times are not finite", path.display());
    }
    Ok(PlanRemoval {
        file: path.display().to_string(),
        version: plan.version,
        s_per_cleared_m2: per_cleared(duration_s, &figures),
        figures,
        duration_s,
    })
}

/// Seconds per cleared m² (None when nothing is cleared).
pub(crate) fn per_cleared(seconds: f64, f: &RemovalFigures) -> Option<f64> {
    (f.cleared_m2 > 0.0).then(|| seconds / f.cleared_m2)
}

/// The model and targets in words.
pub(crate) fn describe(f: &RemovalFigures) -> String {
    let model = match f.influence {
        Influence::Uniform => "uniform",
        Influence::Preston => "Preston",
    };
    format!(
        "{model} model, cleared ≥ {}, over > {}",
        f.targets.min, f.targets.max
    )
}

/// One area with its share.
pub(crate) fn share(f: &RemovalFigures, class: Class) -> String {
    format!("{:.4} m² {:5.1} %", f.area_m2(class), f.percent(class))
}

fn print_figures(m: &PlanRemoval) {
    let f = &m.figures;
    println!("  region      {:.4} m²", f.region_m2);
    println!("  cleared     {}", share(f, Class::Cleared));
    println!("  under       {}", share(f, Class::Under));
    println!("  untouched   {}", share(f, Class::Untouched));
    println!("  over        {}", share(f, Class::Over));
    println!("  p95 / peak  {:.2} / {:.2}", f.p95, f.peak);
    println!(
        "  duration    {:.2} s, {} per cleared m²",
        m.duration_s,
        m.s_per_cleared_m2
            .map_or("–".to_string(), |s| format!("{s:.1} s"))
    );
}
