//! The demo wall's planning stages one by one (V1, optimal, Δs = 1 mm), so that the end-to-end
//! `plan_v1_wall/ds_0.001_m` can be read as a sum: parse, probes, path layout, tracking with
//! rows and checks overlapped (and tracking alone, its serial floor), time scaling (speed
//! and e-stop caps, backward and forward passes), assembly.
#![allow(missing_docs)] // criterion_group! makes a public fn that cannot carry a doc comment
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use kinematics::KinState;
use planner::assemble::assemble;
use planner::joint_path::LegsToTrack;
use planner::path::AirMoves;
use planner::path_layout::build_path;
use planner::pipeline::track_and_build;
use planner::point_rows::GUARD_BAND_PERCENT;
use planner::probing::probe_region;
use planner::timing::time_scale;

fn stages(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let path = root.join("examples/wall.yaml");
    let text = std::fs::read_to_string(&path).expect("example exists");
    let sc = planner::Scenario::from_str(&text, &path).expect("scenario");
    let never = AtomicBool::new(false);
    let mut ws = KinState::new(&sc.model.robot);
    let lambda = sc.problem.limits.critical_percent + GUARD_BAND_PERCENT;
    let probed = probe_region(&sc.model, &sc.problem);
    let air = AirMoves::default();
    let cov = build_path(&sc.model, &sc.problem, &mut ws, &probed, &air).expect("path");
    let to_track = LegsToTrack {
        legs: &cov.legs,
        start_q: &cov.start_q,
        reference: &cov.reference_q,
        ds_max: sc.problem.limits.segment_m,
    };
    let tracked = track_and_build(&sc.model, &sc.problem, &mut ws, to_track, lambda, &never)
        .expect("tracked");
    let profile =
        time_scale(&sc.model, &sc.problem, &mut ws, &cov, &tracked, &never).expect("scaled");

    let mut g = c.benchmark_group("stages_v1_wall_1mm");
    g.sample_size(20);
    g.bench_function("1_parse", |b| {
        b.iter(|| planner::Scenario::from_str(black_box(&text), &path).expect("scenario"))
    });
    g.bench_function("2_probe_region", |b| {
        b.iter(|| probe_region(&sc.model, &sc.problem))
    });
    g.bench_function("3_build_path", |b| {
        b.iter(|| build_path(&sc.model, &sc.problem, &mut ws, &probed, &air).expect("path"))
    });
    g.bench_function("4_track_rows_checks", |b| {
        b.iter(|| {
            track_and_build(&sc.model, &sc.problem, &mut ws, to_track, lambda, &never)
                .expect("tracked")
        })
    });
    g.bench_function("4a_track_only", |b| {
        b.iter(|| {
            planner::joint_path::track_legs(
                &sc.model,
                &sc.problem,
                &mut ws,
                to_track,
                &never,
                |_, _| {},
            )
            .expect("tracked")
        })
    });
    g.bench_function("5_time_scale", |b| {
        b.iter(|| {
            time_scale(&sc.model, &sc.problem, &mut ws, &cov, &tracked, &never).expect("scaled")
        })
    });
    g.bench_function("6_assemble", |b| {
        b.iter(|| {
            assemble(
                &sc.model,
                &sc.problem,
                &cov,
                &tracked,
                &profile,
                Instant::now(),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, stages);
criterion_main!(benches);
