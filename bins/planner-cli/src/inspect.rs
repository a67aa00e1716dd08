//! `planner-cli inspect ROBOT --q …`

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use kinematics::{
    forward_kinematics, joint_vector, manipulability_5dof, tool_jacobian, total_com, Jacobian6,
    KinState, Robot, RobotDescription,
};
use serde::Serialize;

#[derive(clap::Args)]
pub struct Args {
    /// Robot: a sidecar YAML (robots/v1.yaml) or a URDF (its tool link is `tool`, or the one
    /// named by a sidecar of the same name next to it).
    robot: PathBuf,
    /// Joint values in URDF chain order, comma-separated (rad or m).
    #[arg(long, allow_hyphen_values = true)]
    q: String,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Report {
    robot: String,
    joints: Vec<JointValue>,
    tool_position: [f64; 3],
    /// Rows of the tool rotation matrix in S.
    tool_rotation: [[f64; 3]; 3],
    tool_axis: [f64; 3],
    link_coms: Vec<LinkCom>,
    total_com: [f64; 3],
    total_mass: f64,
    /// 6 × n: rows vx, vy, vz, wx, wy, wz; columns in joint order.
    tool_jacobian: Vec<Vec<f64>>,
    manipulability: f64,
    inverse_condition: f64,
}

#[derive(Serialize)]
struct JointValue {
    name: String,
    value: f64,
}

#[derive(Serialize)]
struct LinkCom {
    link: String,
    mass: f64,
    com: [f64; 3],
}

/// Loads a robot from a sidecar YAML or a bare URDF.
pub fn load_robot(path: &Path) -> Result<Robot> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if ext == "yaml" || ext == "yml" {
        return Ok(RobotDescription::load(path)?.robot);
    }
    let sidecar = path.with_extension("yaml");
    if sidecar.exists() {
        let d = RobotDescription::load(&sidecar)?;
        if d.urdf_path.canonicalize().ok() == path.canonicalize().ok() {
            return Ok(d.robot);
        }
    }
    Ok(Robot::from_urdf_file(path, "tool")?)
}

/// Parses `--q`: exactly one finite value per movable joint, inside the limits.
pub fn parse_q(robot: &Robot, text: &str) -> Result<kinematics::JointVector> {
    let names: Vec<&str> = robot.joint_names().collect();
    let mut values = Vec::new();
    for (i, part) in text.split(',').enumerate() {
        let v: f64 = part
            .trim()
            .parse()
            .with_context(|| format!("--q: value {} ('{}') is not a number", i + 1, part.trim()))?;
        if !v.is_finite() {
            bail!("--q: value {} is not finite ({v})", i + 1);
        }
        values.push(v);
    }
    if values.len() != robot.dof() {
        bail!(
            "--q: expected {} values ({}), got {}",
            robot.dof(),
            names.join(", "),
            values.len()
        );
    }
    let q = joint_vector(&values);
    if let Some(i) = robot.limit_violation(&q, 0.0) {
        bail!(
            "--q: joint '{}' = {} is outside its limits [{}, {}]",
            names[i],
            q[i],
            robot.lower[i],
            robot.upper[i]
        );
    }
    Ok(q)
}

pub fn run(args: &Args) -> Result<ExitCode> {
    let robot = load_robot(&args.robot)?;
    let q = parse_q(&robot, &args.q)?;
    let mut ws = KinState::new(&robot);
    forward_kinematics(&robot, &mut ws, &q);
    let pose = ws.tool_pose(&robot);
    let rot = pose.rotation.to_rotation_matrix();
    let mut jac = Jacobian6::zeros();
    tool_jacobian(&robot, &ws, &mut jac);
    let idx = manipulability_5dof(&robot, &ws);
    let v3 = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
    let report = Report {
        robot: robot.source.clone(),
        joints: robot
            .joint_names()
            .zip(q.iter())
            .map(|(n, v)| JointValue {
                name: n.to_string(),
                value: *v,
            })
            .collect(),
        tool_position: v3(&pose.translation.vector),
        tool_rotation: [0, 1, 2].map(|r| [rot[(r, 0)], rot[(r, 1)], rot[(r, 2)]]),
        tool_axis: [rot[(0, 2)], rot[(1, 2)], rot[(2, 2)]],
        link_coms: robot
            .bodies
            .iter()
            .zip(&ws.com)
            .map(|(b, c)| LinkCom {
                link: b.name.clone(),
                mass: b.mass,
                com: v3(c),
            })
            .collect(),
        total_com: v3(&total_com(&robot, &ws)),
        total_mass: robot.total_mass(),
        tool_jacobian: (0..6)
            .map(|r| (0..robot.dof()).map(|c| jac[(r, c)]).collect())
            .collect(),
        manipulability: idx.manipulability,
        inverse_condition: idx.inverse_condition,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_text(&report);
    }
    Ok(ExitCode::SUCCESS)
}

fn print_text(r: &Report) {
    let f3 = |v: &[f64; 3]| format!("({:+.4}, {:+.4}, {:+.4})", v[0], v[1], v[2]);
    println!("robot: {}", r.robot);
    for j in &r.joints {
        println!("  {:<14} {:+.5}", j.name, j.value);
    }
    println!("tool position [m, S]: {}", f3(&r.tool_position));
    println!("tool axis (disc normal, +z): {}", f3(&r.tool_axis));
    println!("tool rotation:");
    for row in &r.tool_rotation {
        println!("  {}", f3(row));
    }
    println!("link CoMs [m, S]:");
    for l in &r.link_coms {
        println!("  {:<14} {:7.3} kg  {}", l.link, l.mass, f3(&l.com));
    }
    println!(
        "total CoM [m, S]: {}  (mass {:.3} kg)",
        f3(&r.total_com),
        r.total_mass
    );
    println!("tool Jacobian (rows vx vy vz wx wy wz; columns in joint order):");
    for row in &r.tool_jacobian {
        println!(
            "  {}",
            row.iter()
                .map(|v| format!("{v:+8.4}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    println!(
        "manipulability sqrt(det(J Jt)) of the 5-DoF task: {:.6}",
        r.manipulability
    );
    println!("inverse condition number: {:.6}", r.inverse_condition);
}
