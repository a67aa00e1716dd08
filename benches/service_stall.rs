//! What a slow or oversize request costs the others (issue 11, item 5), with the server in a
//! thread of this process (its own iceoryx2 domain, default workers, a 60 s budget):
//! - oversize answer: the wall plan asked at ~100 kHz (3.86 M samples), a rate of its own
//!   each time (no cache hit), answered TooLarge once the plan's duration is known, without
//!   resampling; and the same request again, from the cache;
//! - fast behind slow: a ground request sent while an uncached wall request (resampled at
//!   500 Hz, ~0.4 s of work) computes — its round trip minus its own compute time (the
//!   reply's `compute_time_s`), i.e. what waiting behind the slow request cost it; and a
//!   cached request's round trip in the same situation; and, for comparison, the same
//!   difference for a ground request with nothing else running.
//!
//! Prints p50 / p99 of its own loops first, then criterion's estimates of the same loops.
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

use criterion::{criterion_main, Criterion};
use plan_service::client::PlanClient;
use plan_service::server::{serve, ServerOptions};
use plan_service::wire::{overrides, PlanRequest, Status};

const TIMEOUT: Duration = Duration::from_secs(60);

struct Bench {
    prefix: String,
    wall: String,
    ground: String,
    /// Makes every uncached request unique.
    counter: u64,
}

impl Bench {
    fn example(root: &std::path::Path, name: &str) -> String {
        std::fs::read_to_string(root.join("examples").join(name)).expect("example")
    }

    fn fresh(&mut self, text: &str) -> String {
        self.counter += 1;
        format!("{text}\n# bench {}\n", self.counter)
    }

    /// The wall at ~100 kHz, a rate never asked before.
    fn oversize(&mut self, client: &mut PlanClient) -> PlanRequest {
        self.counter += 1;
        let mut r = PlanRequest::new(client.next_request_id(), &self.wall).expect("fits");
        r.overrides = overrides::RATE;
        r.rate_hz = 100_000.0 - self.counter as f64 * 1e-3;
        r
    }

    /// Round trip of an oversize request (uncached, or the one of `cached`).
    fn oversize_latency(
        &mut self,
        client: &mut PlanClient,
        cached: Option<&PlanRequest>,
    ) -> Duration {
        let mut req = match cached {
            Some(r) => *r,
            None => self.oversize(client),
        };
        req.request_id = client.next_request_id();
        let t = Instant::now();
        let reply = client.request(&req, TIMEOUT).expect("reply");
        let dt = t.elapsed();
        assert_eq!(
            reply.status(),
            Some(Status::TooLarge),
            "{}",
            reply.header.message()
        );
        dt
    }

    /// Sends an uncached wall request at 500 Hz from another thread and waits until the server
    /// has had it for 20 ms (so that it computes); the returned receiver yields its reply.
    fn start_slow(&mut self) -> mpsc::Receiver<Status> {
        let mut req = PlanRequest::new(0, &self.fresh(&self.wall.clone())).expect("fits");
        req.overrides = overrides::RATE;
        req.rate_hz = 500.0;
        let prefix = self.prefix.clone();
        let (tx, rx) = mpsc::channel();
        let (sent_tx, sent_rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut client = PlanClient::connect(Some(&prefix)).expect("client");
            req.request_id = client.next_request_id();
            let _ = sent_tx.send(());
            let reply = client.request(&req, TIMEOUT).expect("slow reply");
            let _ = tx.send(reply.status().unwrap_or(Status::Internal));
        });
        sent_rx.recv().expect("slow client started");
        std::thread::sleep(Duration::from_millis(20));
        rx
    }

    /// Round trip − compute time of an uncached ground request with nothing else running:
    /// what transport, hand-over and the 0.9 MB reply cost by themselves.
    fn fast_alone(&mut self, client: &mut PlanClient) -> Duration {
        let (rtt, compute) = self.fresh_ground(client);
        rtt.saturating_sub(compute)
    }

    /// (round trip, the server's compute time) of an uncached ground request.
    fn fresh_ground(&mut self, client: &mut PlanClient) -> (Duration, Duration) {
        let req = PlanRequest::new(client.next_request_id(), &self.fresh(&self.ground.clone()))
            .expect("fits");
        let t = Instant::now();
        let reply = client.request(&req, TIMEOUT).expect("reply");
        let rtt = t.elapsed();
        assert_eq!(
            reply.status(),
            Some(Status::Ok),
            "{}",
            reply.header.message()
        );
        (rtt, Duration::from_secs_f64(reply.header.compute_time_s))
    }

    /// (round trip − compute time, compute time) of an uncached ground request sent while a
    /// slow one computes; and the round trip of a cached one meanwhile.
    fn fast_behind_slow(
        &mut self,
        client: &mut PlanClient,
        cached: &PlanRequest,
    ) -> (Duration, Duration, Duration) {
        let slow = self.start_slow();
        let (rtt, compute) = self.fresh_ground(client);
        let mut c = *cached;
        c.request_id = client.next_request_id();
        let t = Instant::now();
        let r = client.request(&c, TIMEOUT).expect("cached reply");
        let cached_rtt = t.elapsed();
        assert_eq!(r.status(), Some(Status::Ok));
        let slow_status = slow.recv_timeout(TIMEOUT).expect("slow reply");
        assert_eq!(
            slow_status,
            Status::Ok,
            "the slow request must have been computing"
        );
        (rtt.saturating_sub(compute), compute, cached_rtt)
    }
}

fn p50_p99(mut v: Vec<Duration>) -> (Duration, Duration) {
    v.sort();
    let n = v.len();
    (v[n / 2], v[(n * 99 / 100).min(n - 1)])
}

fn bench(c: &mut Criterion) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let prefix = format!("zbstall{}", std::process::id());
    let stop = Arc::new(AtomicBool::new(false));
    let opts = ServerOptions {
        prefix: Some(prefix.clone()),
        stop: Some(stop.clone()),
        // Latencies, not the budget, are measured: a loaded machine must not turn the slow
        // request into a Timeout.
        max_compute: Duration::from_secs(60),
        ..ServerOptions::new(root.join("examples"))
    };
    let server = std::thread::spawn(move || serve(&opts, None));
    std::thread::sleep(Duration::from_millis(300));
    let mut b = Bench {
        wall: Bench::example(&root, "wall.yaml"),
        ground: Bench::example(&root, "ground.yaml"),
        prefix: prefix.clone(),
        counter: 0,
    };
    let mut client = PlanClient::connect(Some(&prefix)).expect("client");
    // Warm-up, and the requests answered from the cache below.
    let cached_oversize = b.oversize(&mut client);
    b.oversize_latency(&mut client, Some(&cached_oversize));
    let cached_ground = PlanRequest::new(client.next_request_id(), &b.ground).expect("fits");
    client.request(&cached_ground, TIMEOUT).expect("ground");

    let uncached: Vec<Duration> = (0..30)
        .map(|_| b.oversize_latency(&mut client, None))
        .collect();
    let (p50, p99) = p50_p99(uncached);
    println!("oversize answer (wall at ~100 kHz, uncached: plan, then TooLarge): p50 {p50:?}, p99 {p99:?} [target < 100 ms]");
    let hits: Vec<Duration> = (0..200)
        .map(|_| b.oversize_latency(&mut client, Some(&cached_oversize)))
        .collect();
    let (p50, p99) = p50_p99(hits);
    println!("oversize answer from the cache: p50 {p50:?}, p99 {p99:?}");
    let alone: Vec<Duration> = (0..20).map(|_| b.fast_alone(&mut client)).collect();
    let (p50, p99) = p50_p99(alone);
    println!("ground request alone (round trip − its compute time): p50 {p50:?}, p99 {p99:?}");
    let mut waits = Vec::new();
    let mut computes = Vec::new();
    let mut cached_rtts = Vec::new();
    for _ in 0..20 {
        let (wait, compute, cached) = b.fast_behind_slow(&mut client, &cached_ground);
        waits.push(wait);
        computes.push(compute);
        cached_rtts.push(cached);
    }
    let (p50, p99) = p50_p99(waits);
    let (c50, _) = p50_p99(computes);
    let (h50, h99) = p50_p99(cached_rtts);
    println!("fast behind slow (ground round trip − its compute time, while a wall request computes): p50 {p50:?}, p99 {p99:?} [target < 20 ms]; the ground's own compute p50 {c50:?}");
    println!(
        "cached ground request while a wall request computes: round trip p50 {h50:?}, p99 {h99:?}"
    );

    let mut g = c.benchmark_group("service_stall");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    g.bench_function("oversize_answer_uncached", |bch| {
        bch.iter_custom(|iters| {
            (0..iters)
                .map(|_| b.oversize_latency(&mut client, None))
                .sum()
        })
    });
    g.bench_function("fast_behind_slow_minus_compute", |bch| {
        bch.iter_custom(|iters| {
            (0..iters)
                .map(|_| b.fast_behind_slow(&mut client, &cached_ground).0)
                .sum()
        })
    });
    g.finish();
    drop(client);
    stop.store(true, Ordering::Relaxed);
    let _ = server.join();
}

/// The group `criterion_main!` runs (a module of its own: `criterion_group!` defines a public
/// function it gives no doc comment).
mod group {
    criterion::criterion_group!(benches, super::bench);
}
criterion_main!(group::benches);
