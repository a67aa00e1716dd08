//! Plan service round trips through shared memory, with the server (2 plan workers) in a
//! thread of this process (its own iceoryx2 domain): a 1-sample reply and a cached 10 000-
//! sample plan (transport and copy-out only; the plan is computed once and then served from
//! the cache), 2 000 round trips each; a replan of the rest of the demo wall's current leg; and
//! the whole wall replanned from t = 1 s at 100 N while a second client keeps the plan
//! workers busy. Prints p50 / p99 of each, then criterion's estimates.
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use criterion::{criterion_main, Criterion};
use plan_service::client::PlanClient;
use plan_service::server::{serve, ServerOptions};
use plan_service::wire::{overrides, PlanRequest, Status};

fn request(root: &std::path::Path, rate_hz: f64) -> PlanRequest {
    let yaml = std::fs::read_to_string(root.join("examples/ceiling.yaml")).expect("example");
    let mut r = PlanRequest::new(0, &yaml).expect("fits");
    r.overrides = overrides::RATE;
    r.rate_hz = rate_hz;
    r
}

fn percentiles(
    client: &mut PlanClient,
    req: &mut PlanRequest,
    n: usize,
) -> (Duration, Duration, usize) {
    let mut times = Vec::with_capacity(n);
    let mut samples = 0;
    for _ in 0..n {
        req.request_id = client.next_request_id();
        let t = Instant::now();
        let reply = client.request(req, Duration::from_secs(30)).expect("reply");
        times.push(t.elapsed());
        assert_eq!(reply.status(), Some(Status::Ok));
        samples = reply.samples.len();
    }
    times.sort();
    (times[n / 2], times[n * 99 / 100], samples)
}

fn bench(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let prefix = format!("zbench{}", std::process::id());
    let stop = Arc::new(AtomicBool::new(false));
    let opts = ServerOptions {
        prefix: Some(prefix.clone()),
        stop: Some(stop.clone()),
        workers: 2,
        ..ServerOptions::new(root.join("examples"))
    };
    let server = std::thread::spawn(move || serve(&opts, None));
    std::thread::sleep(Duration::from_millis(300));
    let mut client = PlanClient::connect(Some(&prefix)).expect("client");
    // Ceiling plan: 11.42 s; 0.0876 Hz gives 2 samples (start and end), 875.6 Hz ≈ 10 000.
    let mut one = request(&root, 1e-9);
    let mut big = request(&root, 875.6);
    for (name, req) in [("1-sample", &mut one), ("10k-sample", &mut big)] {
        let _ = percentiles(&mut client, req, 20); // compute and cache
        let (p50, p99, n) = percentiles(&mut client, req, 2000);
        println!("service round trip, {name} reply ({n} samples): p50 {p50:?}, p99 {p99:?}");
    }
    c.bench_function("service/round_trip_1_sample", |b| {
        b.iter(|| {
            one.request_id = client.next_request_id();
            client
                .request(&one, Duration::from_secs(30))
                .expect("reply")
        })
    });
    c.bench_function("service/round_trip_10k_samples_cached", |b| {
        b.iter(|| {
            big.request_id = client.next_request_id();
            client
                .request(&big, Duration::from_secs(30))
                .expect("reply")
        })
    });
    replan_round_trip(c, &root, &mut client);
    replan_under_load(c, &root, &prefix, &mut client);
    stop.store(true, Ordering::Relaxed);
    let _ = server.join();
}

/// The demo wall planned by the server (its plan id) and in process (the plan), and its text.
fn demo_wall(root: &std::path::Path, client: &mut PlanClient) -> (u64, planner::Plan, String) {
    let path = root.join("examples/wall.yaml");
    let text = std::fs::read_to_string(&path).expect("example");
    let wall = PlanRequest::new(client.next_request_id(), &text).expect("fits");
    let reply = client
        .request(&wall, Duration::from_secs(60))
        .expect("reply");
    assert_eq!(reply.status(), Some(Status::Ok));
    let sc = planner::Scenario::from_str(&text, &path).expect("scenario");
    let plan = sc
        .solve()
        .map(planner::Trajectory::into_plan)
        .expect("plan");
    (reply.header.plan_id, plan, text)
}

/// A replan over IPC of the rest of the current leg of the demo wall after a force change
/// (the state and change of the planner's `replan` bench), next to the same replan in
/// process: the difference is the service's share.
fn replan_round_trip(c: &mut Criterion, root: &std::path::Path, client: &mut PlanClient) {
    use plan_service::wire::{scope, ReplanRequest};
    use planner::replan::{Base, Changes, From, Scope};
    let (plan_id, plan, _) = demo_wall(root, client);
    let base = Base::new(&plan).expect("base");
    // Mid-plan, moving, between two samples (as crates/planner/benches/replan.rs).
    let mut k = plan.samples.len() / 2;
    while plan.samples[k].sd <= 0.0 || plan.samples[k + 1].leg != plan.samples[k].leg {
        k += 1;
    }
    let t = 0.5 * (plan.samples[k].t + plan.samples[k + 1].t);
    let force = Changes {
        normal_force_n: Some(plan.process.normal_force_n * 1.25),
        ..Default::default()
    };
    let mut req = ReplanRequest::at_time(0, plan_id, t).with_changes(&force);
    req.scope = scope::CURRENT_LEG;
    let mut ask = |client: &mut PlanClient| {
        req.request_id = client.next_request_id();
        let r = client.replan(&req, Duration::from_secs(30)).expect("reply");
        assert!(
            matches!(r.status(), Some(Status::Ok | Status::UnsafeFromHere)),
            "{}",
            r.header.message()
        );
        r.samples.len()
    };
    ask(client); // waits for the plan's preparation
    let n = 300;
    let mut ipc = Vec::with_capacity(n);
    let mut local = Vec::with_capacity(n);
    let mut samples = 0;
    for _ in 0..n {
        let started = Instant::now();
        samples = ask(client);
        ipc.push(started.elapsed());
        let started = Instant::now();
        let _ = base
            .replan_scoped(From::At(t), &force, Scope::CurrentLeg)
            .expect("replan");
        local.push(started.elapsed());
    }
    ipc.sort();
    local.sort();
    println!(
        "replan round trip, rest of the current leg ({samples} samples) after a force change: p50 {:?}, p99 {:?}; the same replan in process: p50 {:?}, p99 {:?}",
        ipc[n / 2],
        ipc[n * 99 / 100],
        local[n / 2],
        local[n * 99 / 100]
    );
    c.bench_function("service/replan_round_trip_rest_of_leg", |b| {
        b.iter(|| ask(client))
    });
}

/// The controller scenario: the whole demo wall replanned from t = 1 s after the
/// normal force changes to 100 N, over IPC to the server (2 plan workers), while a second
/// client keeps the workers busy with walls not in the cache; next to the same replan in
/// process with nothing else running.
fn replan_under_load(
    c: &mut Criterion,
    root: &std::path::Path,
    prefix: &str,
    client: &mut PlanClient,
) {
    use plan_service::wire::ReplanRequest;
    use planner::replan::{Base, Changes, From};
    let (plan_id, plan, text) = demo_wall(root, client);
    let force = Changes {
        normal_force_n: Some(100.0),
        ..Default::default()
    };
    let base = Base::new(&plan).expect("base");
    let n = 200;
    let mut local: Vec<Duration> = (0..n)
        .map(|_| {
            let started = Instant::now();
            let _ = base.replan(From::At(1.0), &force).expect("replan");
            started.elapsed()
        })
        .collect();
    local.sort();
    let mut req = ReplanRequest::at_time(0, plan_id, 1.0).with_changes(&force);
    let mut computed = Vec::new();
    let mut ask = |client: &mut PlanClient| {
        req.request_id = client.next_request_id();
        let r = client.replan(&req, Duration::from_secs(30)).expect("reply");
        assert_eq!(r.status(), Some(Status::Ok), "{}", r.header.message());
        computed.push(r.header.compute_time_s);
        r.samples.len()
    };
    ask(client); // waits for the plan's preparation
                 // The second client: a wall the cache has not seen (a comment makes it new), again and
                 // again, until the measurement is over.
    let loading = Arc::new(AtomicBool::new(true));
    let loader = {
        let (loading, prefix, text) = (Arc::clone(&loading), prefix.to_string(), text.clone());
        std::thread::spawn(move || {
            let mut other = PlanClient::connect(Some(&prefix)).expect("second client");
            let mut planned = 0u64;
            while loading.load(Ordering::Relaxed) {
                let yaml = format!("{text}\n# load {planned}\n");
                let r = PlanRequest::new(other.next_request_id(), &yaml).expect("fits");
                let reply = other.request(&r, Duration::from_secs(60)).expect("reply");
                assert_eq!(reply.status(), Some(Status::Ok));
                planned += 1;
            }
            planned
        })
    };
    std::thread::sleep(Duration::from_millis(200));
    let mut ipc = Vec::with_capacity(n);
    let mut samples = 0;
    for _ in 0..n {
        let started = Instant::now();
        samples = ask(client);
        ipc.push(started.elapsed());
    }
    ipc.sort();
    c.bench_function("service/replan_round_trip_whole_wall_under_load", |b| {
        b.iter(|| ask(client))
    });
    loading.store(false, Ordering::Relaxed);
    let planned = loader.join().expect("second client");
    computed.sort_by(f64::total_cmp);
    let ms = |q: usize| computed[computed.len() * q / 100] * 1e3;
    println!(
        "replan round trip, the demo wall from t = 1 s at 100 N ({samples} samples) while a second client planned {planned} uncached walls: p50 {:?}, p99 {:?} (the server's compute time p50 {:.2} ms, p99 {:.2} ms); the same replan in process, alone: p50 {:?}, p99 {:?}",
        ipc[n / 2],
        ipc[n * 99 / 100],
        ms(50),
        ms(99),
        local[n / 2],
        local[n * 99 / 100]
    );
}

/// The group `criterion_main!` runs (a module of its own: `criterion_group!` defines a public
/// function it gives no doc comment).
mod group {
    criterion::criterion_group!(benches, super::bench);
}
criterion_main!(group::benches);
