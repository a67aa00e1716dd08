//! The room-wall job end to end (probing, layout, every region's plan, base moves, coverage)
//! and its two dominant stages on their own.

use std::path::Path;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use job::{plan_job, Job};

fn room_wall(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/jobs/room-wall.yaml");
    let job = Job::load(&path).unwrap();
    let mut g = c.benchmark_group("job");
    g.sample_size(10).measurement_time(Duration::from_secs(60));
    g.bench_function("room_wall_end_to_end", |b| {
        b.iter(|| {
            let o = plan_job(&job).unwrap();
            eprintln!(
                "  stages: probing {:.0} ms, planning {:.0} ms, total {:.0} ms",
                o.report.summary.probe_time_s * 1e3,
                o.report.summary.plan_compute_s * 1e3,
                o.report.summary.compute_time_s * 1e3
            );
            o
        })
    });
    g.finish();
}

criterion_group!(benches, room_wall);
criterion_main!(benches);
