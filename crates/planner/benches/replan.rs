//! Replanning on the demo wall (issue 13): the rest of the current leg after a force change,
//! the rest of the whole plan from its middle after a force change, the "can I stop here?"
//! query, and the once-per-plan preparation they share.
#![allow(missing_docs)] // criterion_group! makes a public fn that cannot carry a doc comment
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use planner::replan::{Base, Changes, From, Scope};

fn replan(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let path = root.join("examples/wall.yaml");
    let text = std::fs::read_to_string(&path).expect("example exists");
    let sc = planner::Scenario::from_str(&text, &path).expect("scenario");
    let plan = sc
        .solve()
        .map(planner::Trajectory::into_plan)
        .expect("plan");
    let base = Base::new(&plan).expect("base");
    // Mid-plan, moving, between two samples.
    let n = plan.samples.len();
    let mut k = n / 2;
    while plan.samples[k].sd <= 0.0 || plan.samples[k + 1].leg != plan.samples[k].leg {
        k += 1;
    }
    let (a, b) = (&plan.samples[k], &plan.samples[k + 1]);
    let t = 0.5 * (a.t + b.t);
    let force = Changes {
        normal_force_n: Some(plan.process.normal_force_n * 1.25),
        ..Default::default()
    };
    let leg = &plan.legs[a.leg];
    eprintln!(
        "wall: {n} samples; replanning from t = {t:.3} s on leg {} ({} samples, {} left), {} samples left in the plan",
        a.leg,
        leg.end_sample - leg.first_sample,
        leg.end_sample - k,
        n - k
    );
    let mut g = c.benchmark_group("replan_v1_wall");
    g.sample_size(30);
    g.bench_function("rest_of_leg_force_change", |bch| {
        bch.iter(|| {
            base.replan_scoped(From::At(black_box(t)), &force, Scope::CurrentLeg)
                .expect("replan")
        })
    });
    g.bench_function("rest_of_plan_from_middle_force_change", |bch| {
        bch.iter(|| base.replan(From::At(black_box(t)), &force).expect("replan"))
    });
    // As a service prepares the plan it keeps (shared, not copied), and from a copy.
    let kept = std::sync::Arc::new(plan.clone());
    g.bench_function("prepare_base_once_per_plan", |bch| {
        bch.iter(|| Base::shared(black_box(std::sync::Arc::clone(&kept))).expect("base"))
    });
    g.bench_function("prepare_base_from_a_copy", |bch| {
        bch.iter(|| Base::new(black_box(&plan)).expect("base"))
    });
    let s = a.s + 0.5 * (b.s - a.s);
    g.bench_function("stop_query", |bch| {
        bch.iter(|| {
            base.stop_query(a.leg, black_box(s), black_box(a.sd))
                .expect("stop")
        })
    });
    g.finish();
}

criterion_group!(benches, replan);
criterion_main!(benches);
