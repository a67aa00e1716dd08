//! End-to-end planning of the V1 demo wall (scenario parsed, IK, rows, scaling, e-stop) at
//! Δs = 4, 2, 1, 0.5 mm in optimal mode.
#![allow(missing_docs)] // criterion_group! makes a public fn that cannot carry a doc comment
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(root.join("examples/wall.yaml")).expect("example exists");
    let mut group = c.benchmark_group("plan_v1_wall");
    group.sample_size(20);
    for ds in ["0.004", "0.002", "0.001", "0.0005"] {
        let t = text.replace("segment_m: 0.001", &format!("segment_m: {ds}"));
        let path = root.join("examples/wall.yaml");
        group.bench_function(format!("ds_{ds}_m"), |b| {
            b.iter(|| {
                let sc = planner::Scenario::from_str(black_box(&t), &path).expect("scenario");
                black_box(
                    sc.solve()
                        .map(planner::Trajectory::into_plan)
                        .expect("plan"),
                )
            })
        });
    }
    group.finish();
    // The parse alone (YAML, URDF, collision model, polygon): part of every figure above.
    let path = root.join("examples/wall.yaml");
    c.bench_function("parse_v1_wall", |b| {
        b.iter(|| planner::Scenario::from_str(black_box(&text), &path).expect("scenario"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
