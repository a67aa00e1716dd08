//! ZMP costs: one full evaluation, one set of linear rows, a 100 × 100 static map.
use criterion::{black_box, criterion_main, Criterion};
use kinematics::{JointVector, KinState, RobotDescription};
use nalgebra::{Vector2, Vector3};
use zmp::maps::{compute_map, Grid, MapSetup};
use zmp::{evaluate, ProcessParams, SupportCondition, SupportPolygon, Surface, Wrench};

fn bench(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/v1.yaml");
    let d = RobotDescription::load(&path).expect("robot loads");
    let r = &d.robot;
    let poly = SupportPolygon::new(&d.support_polygon).unwrap();
    let mut ws = KinState::new(r);
    let q = d.home_q;
    let mut qd = JointVector::zeros();
    let mut qdd = JointVector::zeros();
    for i in 1..r.dof() {
        qd[i] = 0.3;
        qdd[i] = -0.7;
    }
    let wall = Surface::wall(1.14, 0.0);
    let process = ProcessParams {
        normal_force_n: 80.0,
        friction_coefficient: 0.3,
        torque_nm: 2.0,
        spindle_sign: 1.0,
    };
    let w = Wrench::grinding(
        &wall,
        &process,
        &Vector3::new(0.0, 0.0, 1.0),
        Vector3::new(0.7, 0.0, 1.6),
    );
    c.bench_function("v1/zmp_full_evaluation", |b| {
        b.iter(|| black_box(evaluate(r, &mut ws, black_box(&q), &qd, &qdd, &w, &poly)))
    });
    c.bench_function("v1/zmp_linear_rows", |b| {
        b.iter(|| {
            let condition = SupportCondition {
                polygon: &poly,
                line_percent: 25.0,
                min_normal_n: 50.0,
            };
            black_box(condition.rows(r, &mut ws, black_box(&q), &qd, &qdd, &w))
        })
    });
    let robot = r.with_locked_joint(0, 1.675);
    let planes = [kinematics::Plane::new("wall", wall.origin, wall.normal)];
    let setup = MapSetup {
        robot: &robot,
        collision: &d.collision,
        polygon: &poly,
        surface: &wall,
        planes: &planes,
        contact_plane: 0,
        process,
        accel_m_s2: 2.0,
        home_q: q,
        dynamic: false,
    };
    let grid = Grid::Rect {
        min: Vector2::new(-0.6, 1.2),
        max: Vector2::new(0.6, 2.2),
        nu: 100,
        nv: 100,
    };
    let mut group = c.benchmark_group("v1/map_100x100");
    group.sample_size(10);
    group.bench_function("static_and_indices", |b| {
        b.iter(|| black_box(compute_map(&setup, grid, &mut |_, _| {})))
    });
    let full = MapSetup {
        dynamic: true,
        ..setup
    };
    group.bench_function("static_dynamic_indices", |b| {
        b.iter(|| black_box(compute_map(&full, grid, &mut |_, _| {})))
    });
    group.finish();
}

/// The group `criterion_main!` runs (a module of its own: `criterion_group!` defines a public
/// function it gives no doc comment).
mod group {
    criterion::criterion_group!(benches, super::bench);
}
criterion_main!(group::benches);
