//! `planner-cli map SCENARIO.yaml --kind … --out DIR`: stability maps as CSV and pictures.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use planner::Scenario;
use zmp::maps::{
    compute_map, stable_workspace_polygon, MapSetup, PointStatus, StabilityMap, DIRECTIONS,
};

use crate::plot::{write_map, Field, PlotSpec};

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Kind {
    /// Static S_long / S_lat.
    Static,
    /// S_long / S_lat for a tool acceleration along ±x, ±y of the surface, in the air and grinding.
    Dynamic,
    /// Manipulability and inverse condition number.
    Indices,
    /// All of the above.
    All,
}

#[derive(clap::Args)]
pub struct Args {
    scenario: PathBuf,
    #[arg(long, value_enum, default_value = "all")]
    kind: Kind,
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Only write CSV, no pictures.
    #[arg(long)]
    no_pictures: bool,
}

pub fn run(args: &Args) -> Result<ExitCode> {
    let sc = Scenario::load(&args.scenario)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let map = compute(&sc, matches!(args.kind, Kind::Dynamic | Kind::All))?;
    let csv = args.out.join("map.csv");
    std::fs::write(&csv, map_csv(&sc, &map))
        .with_context(|| format!("writing {}", csv.display()))?;
    if let Some(poly) = stable_workspace_polygon(&map, sc.problem.limits.static_percent) {
        let mut s = String::from("u_m,v_m\n");
        for p in &poly {
            let _ = writeln!(s, "{:.5},{:.5}", p.x, p.y);
        }
        std::fs::write(args.out.join("stable_workspace.csv"), s)?;
    }
    if !args.no_pictures {
        pictures(&sc, &map, args)?;
    }
    let ok = map
        .points
        .iter()
        .filter(|p| p.status == PointStatus::Ok)
        .count();
    let colliding = map
        .points
        .iter()
        .filter(|p| p.status == PointStatus::Colliding)
        .count();
    let min_static = map
        .points
        .iter()
        .filter(|p| p.status == PointStatus::Ok)
        .map(|p| p.static_margins)
        .fold((f64::INFINITY, f64::INFINITY), |a, m| {
            (a.0.min(m.s_long), a.1.min(m.s_lat))
        });
    println!(
        "map: {} points, {} reachable, {} colliding, {} unreachable; static min S_long {:.1} %, S_lat {:.1} %; written to {}",
        map.points.len(),
        ok,
        colliding,
        map.points.len() - ok - colliding,
        min_static.0,
        min_static.1,
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Computes the scenario's map with a progress bar on a terminal.
pub fn compute(sc: &Scenario, dynamic: bool) -> Result<StabilityMap> {
    let setup = MapSetup {
        robot: &sc.model.robot,
        collision: sc.model.collision(),
        polygon: &sc.model.polygon,
        surface: &sc.problem.site.surface,
        planes: &sc.problem.site.planes,
        contact_plane: sc.problem.site.contact_plane,
        process: sc.problem.process,
        accel_m_s2: sc.problem.map.accel_m_s2,
        home_q: sc.model.home_q(),
        dynamic,
    };
    let (ni, nj) = sc.problem.map.grid.shape();
    let bar = indicatif::ProgressBar::new((ni * nj) as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} map {bar:40} {pos}/{len} points ({eta})",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let map = compute_map(&setup, sc.problem.map.grid, &mut |done, _| {
        if done % 64 == 0 {
            bar.set_position(done as u64);
        }
    });
    bar.finish_and_clear();
    Ok(map)
}

fn map_csv(sc: &Scenario, map: &StabilityMap) -> String {
    let mut s = String::from("u_m,v_m,status");
    for name in sc.model.robot.joint_names() {
        let _ = write!(s, ",q_{name}");
    }
    s.push_str(",static_s_long,static_s_lat");
    for contact in ["air", "grind"] {
        for (d, _) in DIRECTIONS {
            let _ = write!(s, ",{contact}_{d}_s_long,{contact}_{d}_s_lat");
        }
    }
    s.push_str(",manipulability,inverse_condition\n");
    for p in &map.points {
        let status = match p.status {
            PointStatus::Ok => "ok",
            PointStatus::Unreachable => "unreachable",
            PointStatus::Colliding => "colliding",
        };
        let _ = write!(s, "{:.5},{:.5},{status}", p.uv.x, p.uv.y);
        let ok = p.status == PointStatus::Ok;
        let num = |v: f64| if ok { format!("{v:.4}") } else { String::new() };
        for i in 0..sc.model.robot.dof() {
            let _ = write!(s, ",{}", num(p.q[i]));
        }
        let _ = write!(
            s,
            ",{},{}",
            num(p.static_margins.s_long),
            num(p.static_margins.s_lat)
        );
        for c in 0..2 {
            for d in 0..4 {
                let m = p.dynamic[c][d];
                let _ = write!(s, ",{},{}", num(m.s_long), num(m.s_lat));
            }
        }
        let _ = writeln!(s, ",{},{}", num(p.manipulability), num(p.inverse_condition));
    }
    s
}

fn describe(sc: &Scenario) -> String {
    let surface = format!("{:?}", sc.problem.site.surface.kind).to_lowercase();
    let place = match sc.problem.site.surface.kind {
        zmp::SurfaceKind::Wall | zmp::SurfaceKind::Plane => {
            format!("b = {:.2} m", sc.problem.site.surface.distance_of_s())
        }
        zmp::SurfaceKind::Ceiling => format!("height {:.2} m", sc.problem.site.surface.origin.z),
        zmp::SurfaceKind::Ground => "ground".to_string(),
    };
    let slider = sc
        .model
        .slider_m
        .map(|h| format!(", h = {h:.3} m"))
        .unwrap_or_default();
    format!(
        "{} · {surface} · {place}{slider}",
        sc.model.description.display_name
    )
}

fn pictures(sc: &Scenario, map: &StabilityMap, args: &Args) -> Result<()> {
    let head = describe(sc);
    let colliding: Vec<bool> = map
        .points
        .iter()
        .map(|p| p.status == PointStatus::Colliding)
        .collect();
    let value = |f: &dyn Fn(&zmp::maps::MapPoint) -> f64| -> Vec<f64> {
        map.points
            .iter()
            .map(|p| {
                if p.status == PointStatus::Ok {
                    f(p)
                } else {
                    f64::NAN
                }
            })
            .collect()
    };
    let axes = surface_axes(sc);
    let lines = vec![
        (0.0, "0 %".to_string()),
        (
            sc.problem.limits.critical_percent,
            format!("{} % (critical)", sc.problem.limits.critical_percent),
        ),
    ];
    let static_lines = vec![
        (0.0, "0 %".to_string()),
        (
            sc.problem.limits.static_percent,
            format!("{} % (static limit)", sc.problem.limits.static_percent),
        ),
    ];
    let draw = |stem: &str,
                title: String,
                values: Vec<f64>,
                unit: &str,
                levels: &[(f64, String)]|
     -> Result<()> {
        let field = Field {
            grid: map.grid,
            values: &values,
            colliding: &colliding,
        };
        let spec = PlotSpec {
            title: &title,
            unit,
            x_label: &axes.0,
            y_label: &axes.1,
            levels,
            range: None,
        };
        write_map(&args.out, stem, &field, &spec)
    };
    if matches!(args.kind, Kind::Static | Kind::All) {
        draw(
            "static_s_long",
            format!("{head} · static S_long"),
            value(&|p| p.static_margins.s_long),
            "%",
            &static_lines,
        )?;
        draw(
            "static_s_lat",
            format!("{head} · static S_lat"),
            value(&|p| p.static_margins.s_lat),
            "%",
            &static_lines,
        )?;
    }
    if matches!(args.kind, Kind::Dynamic | Kind::All) {
        for (c, contact) in ["air", "grind"].iter().enumerate() {
            for (d, (dir, _)) in DIRECTIONS.iter().enumerate() {
                let a = sc.problem.map.accel_m_s2;
                let what = if c == 0 { "in the air" } else { "grinding" };
                let dn = dir.replace('+', "p").replace('-', "m");
                draw(
                    &format!("dyn_{contact}_{dn}_s_long"),
                    format!("{head} · S_long, a = {a} m/s² along {dir}, {what}"),
                    value(&|p| p.dynamic[c][d].s_long),
                    "%",
                    &lines,
                )?;
                draw(
                    &format!("dyn_{contact}_{dn}_s_lat"),
                    format!("{head} · S_lat, a = {a} m/s² along {dir}, {what}"),
                    value(&|p| p.dynamic[c][d].s_lat),
                    "%",
                    &lines,
                )?;
            }
        }
    }
    if matches!(args.kind, Kind::Indices | Kind::All) {
        draw(
            "manipulability",
            format!("{head} · manipulability"),
            value(&|p| p.manipulability),
            "w",
            &[],
        )?;
        draw(
            "inverse_condition",
            format!("{head} · inverse condition number"),
            value(&|p| p.inverse_condition),
            "1/κ",
            &[],
        )?;
    }
    Ok(())
}

fn surface_axes(sc: &Scenario) -> (String, String) {
    let n = match sc.problem.site.surface.kind {
        zmp::SurfaceKind::Wall => "W",
        zmp::SurfaceKind::Ceiling => "C",
        zmp::SurfaceKind::Ground => "G",
        zmp::SurfaceKind::Plane => "P",
    };
    (format!("x_{n} [m]"), format!("y_{n} [m]"))
}
