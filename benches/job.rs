//! The room-wall job end to end (probing, layout, every region's plan, base moves, coverage),
//! with the stages of every run printed (the job's own timers), and the room-ceiling job.

use std::path::Path;
use std::time::Duration;

use criterion::{criterion_main, Criterion};
use job::{plan_job, Job};

fn stages(o: &job::JobOutcome) {
    let s = &o.report.summary;
    let regions: Vec<String> = o
        .report
        .placements
        .iter()
        .map(|p| format!("{:.0}", p.compute_s * 1e3))
        .collect();
    eprintln!(
        "  stages: probing {:.0} ms, layout {:.1} ms, planning {:.0} ms (regions in parallel: [{}] ms), stow + base + arm moves {:.1} ms, coverage {:.0} ms, total {:.0} ms",
        s.probe_time_s * 1e3,
        s.layout_time_s * 1e3,
        s.plan_compute_s * 1e3,
        regions.join(", "),
        s.moves_time_s * 1e3,
        s.coverage_time_s * 1e3,
        s.compute_time_s * 1e3
    );
}

fn bench_job(c: &mut Criterion, name: &str, file: &str) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/jobs")
        .join(file);
    let job = Job::load(&path).unwrap();
    let mut g = c.benchmark_group("job");
    g.sample_size(10).measurement_time(Duration::from_secs(40));
    g.bench_function(name, |b| {
        b.iter(|| {
            let o = plan_job(&job).unwrap();
            stages(&o);
            o
        })
    });
    g.finish();
}

fn jobs(c: &mut Criterion) {
    bench_job(c, "room_wall_end_to_end", "room-wall.yaml");
    bench_job(c, "room_ceiling_end_to_end", "room-ceiling.yaml");
}

/// The group `criterion_main!` runs (a module of its own: `criterion_group!` defines a public
/// function it gives no doc comment).
mod group {
    criterion::criterion_group!(benches, super::jobs);
}
criterion_main!(group::benches);
