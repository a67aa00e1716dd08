//! The plan service end to end: the server is a separate `planner-cli serve` process in its
//! own iceoryx2 domain; clients are threads of this test process (or killed processes).
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{root, validate_mcap};
use plan_service::client::{ClientError, PlanClient};
use plan_service::wire::{PlanRequest, Status, MAX_SCENARIO_BYTES, PROTOCOL_VERSION};

struct Server {
    child: Child,
}

impl Server {
    fn start(prefix: &str) -> Server {
        let child = Command::new(env!("CARGO_BIN_EXE_planner-cli"))
            .args(["serve", "--prefix", prefix, "--root"])
            .arg(root().join("examples"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("server starts");
        let s = Server { child };
        // Wait until it answers.
        let deadline = Instant::now() + Duration::from_secs(20);
        while Instant::now() < deadline {
            if let Ok(mut c) = PlanClient::connect(Some(prefix)) {
                let req = PlanRequest::new(1, "not: [a scenario").unwrap();
                if c.request(&req, Duration::from_secs(2)).is_ok() {
                    return s;
                }
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        panic!("server did not come up");
    }

    fn signal(&self, sig: &str) {
        Command::new("kill")
            .args([sig, &self.child.id().to_string()])
            .status()
            .unwrap();
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn prefix(tag: &str) -> String {
    format!("zt{}{}", tag, std::process::id())
}

/// Shared-memory files of the iceoryx2 domain `prefix`.
fn shm_files(prefix: &str) -> Vec<String> {
    std::fs::read_dir("/dev/shm")
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.starts_with(prefix))
                .collect()
        })
        .unwrap_or_default()
}

fn example(name: &str) -> String {
    std::fs::read_to_string(root().join("examples").join(name)).unwrap()
}

fn ask(
    client: &mut PlanClient,
    text: &str,
    timeout: Duration,
) -> Result<plan_service::client::PlanReply, ClientError> {
    let id = client.next_request_id();
    client.request(&PlanRequest::new(id, text).unwrap(), timeout)
}

fn cli_plan(name: &str) -> planner::Plan {
    let sc = planner::Scenario::load(&root().join("examples").join(name)).unwrap();
    planner::plan(&sc).unwrap()
}

#[test]
fn replies_match_the_cli_plans_with_four_parallel_clients() {
    let p = prefix("par");
    let _server = Server::start(&p);
    let names = ["ceiling.yaml", "ground.yaml", "wall-v2.yaml"];
    let expected: Vec<planner::Plan> = names.iter().map(|n| cli_plan(n)).collect();
    let texts: Vec<String> = names.iter().map(|n| example(n)).collect();
    std::thread::scope(|scope| {
        for k in 0..4 {
            let (p, expected, texts) = (&p, &expected, &texts);
            scope.spawn(move || {
                let mut client = PlanClient::connect(Some(p)).unwrap();
                for r in 0..50 {
                    let which = (k + r) % names.len();
                    let id = client.next_request_id();
                    let req = PlanRequest::new(id, &texts[which]).unwrap();
                    let reply = client.request(&req, Duration::from_secs(60)).unwrap();
                    assert_eq!(
                        reply.status(),
                        Some(Status::Ok),
                        "{}",
                        reply.header.message()
                    );
                    assert_eq!(reply.header.request_id, id, "reply for another request");
                    let plan = &expected[which];
                    assert_eq!(
                        reply.samples.len(),
                        plan.samples.len(),
                        "client {k} request {r}"
                    );
                    for (a, b) in reply.samples.iter().zip(&plan.samples) {
                        // The same planning function: identical numbers.
                        assert_eq!((a.t, a.s, a.sd, a.sdd), (b.t, b.s, b.sd, b.sdd));
                        assert_eq!(&a.q[..b.q.len()], &b.q[..]);
                        assert_eq!(&a.qdd[..b.qdd.len()], &b.qdd[..]);
                        assert_eq!(
                            (a.s_long, a.s_lat, a.stop_s_long, a.stop_s_lat),
                            (b.s_long, b.s_lat, b.stop_s_long, b.stop_s_lat)
                        );
                        assert_eq!(a.force, b.force);
                    }
                    assert_eq!(reply.header.duration_s, plan.summary.duration_s);
                }
            });
        }
    });
}

#[test]
fn malformed_requests_get_error_statuses_and_the_server_keeps_serving() {
    let p = prefix("bad");
    let _server = Server::start(&p);
    let mut client = PlanClient::connect(Some(&p)).unwrap();
    let good = example("ground.yaml");
    let mut req = PlanRequest::new(client.next_request_id(), &good).unwrap();
    req.protocol_version = PROTOCOL_VERSION + 1;
    let r = client.request(&req, Duration::from_secs(10)).unwrap();
    assert_eq!(r.status(), Some(Status::BadVersion));
    assert!(r.samples.is_empty());
    let req = PlanRequest::new(client.next_request_id(), "robot: [unclosed").unwrap();
    let r = client.request(&req, Duration::from_secs(10)).unwrap();
    assert_eq!(r.status(), Some(Status::BadScenario));
    assert!(
        r.header.message().contains("line"),
        "{}",
        r.header.message()
    );
    let mut req = PlanRequest::new(client.next_request_id(), &good).unwrap();
    req.scenario_len = MAX_SCENARIO_BYTES as u32 + 1;
    let r = client.request(&req, Duration::from_secs(10)).unwrap();
    assert_eq!(r.status(), Some(Status::BadRequest));
    let mut req = PlanRequest::new(client.next_request_id(), &good).unwrap();
    req.overrides = plan_service::wire::overrides::SEGMENT;
    req.segment_m = f64::NAN;
    let r = client.request(&req, Duration::from_secs(10)).unwrap();
    assert_eq!(
        r.status(),
        Some(Status::BadRequest),
        "{}",
        r.header.message()
    );
    let unreachable = example("ground.yaml").replace("u_m: [0.55, 1.05]", "u_m: [4.0, 4.5]");
    let r = ask(&mut client, &unreachable, Duration::from_secs(30)).unwrap();
    assert_eq!(r.status(), Some(Status::NoPlan), "{}", r.header.message());
    // Still serving.
    let r = ask(&mut client, &good, Duration::from_secs(30)).unwrap();
    assert_eq!(r.status(), Some(Status::Ok));
    assert!(r.samples.len() > 1000);
    assert!(
        PlanRequest::new(1, &"x".repeat(MAX_SCENARIO_BYTES + 1)).is_err(),
        "oversize text is refused before sending"
    );
}

#[test]
fn a_killed_client_does_not_disturb_the_others() {
    let p = prefix("kc");
    let _server = Server::start(&p);
    // A client process killed right after sending a request.
    let mut victim = Command::new(env!("CARGO_BIN_EXE_planner-cli"))
        .args(["request", "--prefix", &p])
        .arg(root().join("examples/stress.yaml"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(30));
    victim.kill().unwrap();
    victim.wait().unwrap();
    let mut client = PlanClient::connect(Some(&p)).unwrap();
    for _ in 0..5 {
        let id = client.next_request_id();
        let r = client
            .request(
                &PlanRequest::new(id, &example("ceiling.yaml")).unwrap(),
                Duration::from_secs(30),
            )
            .unwrap();
        assert_eq!((r.status(), r.header.request_id), (Some(Status::Ok), id));
    }
}

#[test]
fn a_killed_server_is_reported_and_a_restarted_one_serves_again() {
    let p = prefix("ks");
    let server = Server::start(&p);
    let mut client = PlanClient::connect(Some(&p)).unwrap();
    // A slow request (0.1 mm segments over the whole stress wall: ~100 000 samples, several
    // hundred ms of planning), then SIGKILL the server 40 ms in.
    let slow = example("stress.yaml").replace("segment_m: 0.001", "segment_m: 0.0001");
    let killer = std::thread::spawn({
        let pid = server.child.id();
        move || {
            std::thread::sleep(Duration::from_millis(40));
            Command::new("kill")
                .args(["-KILL", &pid.to_string()])
                .status()
                .unwrap();
        }
    });
    // The client must notice the death, not wait: within this timeout it reports ServerGone
    // (a Timeout fails the test).
    let r = ask(&mut client, &slow, Duration::from_secs(10));
    killer.join().unwrap();
    assert!(
        matches!(r, Err(ClientError::ServerGone) | Err(ClientError::NoServer)),
        "{r:?}"
    );
    drop(server);
    let _again = Server::start(&p);
    let mut client = PlanClient::connect(Some(&p)).unwrap();
    let r = ask(
        &mut client,
        &example("ground.yaml"),
        Duration::from_secs(30),
    )
    .unwrap();
    assert_eq!(r.status(), Some(Status::Ok));
}

#[test]
fn sigterm_stops_the_server_cleanly_and_leaves_no_node_or_service_files() {
    for sig in ["-TERM", "-INT"] {
        let p = prefix(&format!("st{}", &sig[1..]));
        let mut server = Server::start(&p);
        let files = || shm_files(&p);
        assert!(
            files().iter().any(|f| f.ends_with(".data")),
            "service segments exist while serving: {:?}",
            files()
        );
        server.signal(sig);
        let deadline = Instant::now() + Duration::from_secs(10);
        let status = loop {
            if let Some(s) = server.child.try_wait().unwrap() {
                break s;
            }
            assert!(Instant::now() < deadline, "server did not stop on {sig}");
            std::thread::sleep(Duration::from_millis(20));
        };
        assert!(status.success(), "{sig}: exit {status:?}");
        // Only iceoryx2's per-domain global management segment may remain.
        let left: Vec<String> = files()
            .into_iter()
            .filter(|f| !f.ends_with(".global_mgmt"))
            .collect();
        assert!(left.is_empty(), "{sig}: stale shared memory: {left:?}");
        drop(server);
    }
}

fn serve_with_log(prefix: &str, log: &std::path::Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_planner-cli"))
        .args(["serve", "--prefix", prefix, "--mcap"])
        .arg(log)
        .arg("--root")
        .arg(root().join("examples"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

fn two_plans(prefix: &str) {
    let deadline = Instant::now() + Duration::from_secs(20);
    let mut client = loop {
        if let Ok(c) = PlanClient::connect(Some(prefix)) {
            break c;
        }
        assert!(Instant::now() < deadline);
        std::thread::sleep(Duration::from_millis(50));
    };
    for name in ["ceiling.yaml", "ground.yaml"] {
        let r = loop {
            match ask(&mut client, &example(name), Duration::from_secs(30)) {
                Err(ClientError::NoServer) if Instant::now() < deadline => {
                    std::thread::sleep(Duration::from_millis(50))
                }
                other => break other.unwrap(),
            }
        };
        assert_eq!(r.status(), Some(Status::Ok));
    }
}

#[test]
fn served_plans_are_logged_and_the_log_is_finished_on_sigterm_and_readable_after_sigkill() {
    let dir = std::env::temp_dir().join(format!("zmpath-svc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (sig, finished) in [("-TERM", true), ("-KILL", false)] {
        let log = dir.join(format!("serve{sig}.mcap"));
        let _ = std::fs::remove_file(&log);
        let p = prefix(&format!("log{}", &sig[1..]));
        let mut child = serve_with_log(&p, &log);
        two_plans(&p);
        Command::new("kill")
            .args([sig, &child.id().to_string()])
            .status()
            .unwrap();
        child.wait().unwrap();
        let mut args = vec!["--expect-plans", "2"];
        if !finished {
            args.push("--allow-unfinished");
        }
        if let Some(out) = validate_mcap(&log, &args) {
            let text = String::from_utf8_lossy(&out.stdout);
            assert!(
                out.status.success(),
                "{sig}: {text}{}",
                String::from_utf8_lossy(&out.stderr)
            );
            assert!(text.contains("OK"), "{text}");
        }
        // A second server refuses to overwrite the log.
        let p2 = prefix(&format!("lo2{}", &sig[1..]));
        let status = serve_with_log(&p2, &log).wait().unwrap();
        assert_eq!(
            status.code(),
            Some(2),
            "an existing log must not be overwritten"
        );
    }
}

fn rss_kib(pid: u32) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

#[test]
fn soak_ten_thousand_requests_keep_memory_flat_and_leave_no_files() {
    let p = prefix("soak");
    let mut server = Server::start(&p);
    // Two scenarios, answered from the server's cache after the first time: the soak
    // exercises transport, matching and memory, not planning.
    let texts = [example("ground.yaml"), example("ceiling.yaml")];
    let expected: Vec<usize> = ["ground.yaml", "ceiling.yaml"]
        .iter()
        .map(|n| cli_plan(n).samples.len())
        .collect();
    // This client stays connected through the soak and outlives the server.
    let mut warm = PlanClient::connect(Some(&p)).unwrap();
    for t in &texts {
        ask(&mut warm, t, Duration::from_secs(30)).unwrap();
    }
    let rss_start = rss_kib(server.child.id());
    let started = Instant::now();
    std::thread::scope(|scope| {
        for k in 0..4 {
            let (p, texts, expected) = (&p, &texts, &expected);
            scope.spawn(move || {
                let mut client = PlanClient::connect(Some(p)).unwrap();
                for r in 0..2500 {
                    let which = (k + r) % 2;
                    let id = client.next_request_id();
                    let reply = client
                        .request(
                            &PlanRequest::new(id, &texts[which]).unwrap(),
                            Duration::from_secs(30),
                        )
                        .unwrap();
                    assert_eq!(
                        (reply.status(), reply.header.request_id),
                        (Some(Status::Ok), id)
                    );
                    assert_eq!(
                        reply.samples.len(),
                        expected[which],
                        "client {k} request {r}"
                    );
                }
            });
        }
    });
    let elapsed = started.elapsed();
    let rss_end = rss_kib(server.child.id());
    println!("soak: 10 000 requests in {elapsed:?}; server RSS {rss_start} KiB → {rss_end} KiB");
    assert!(
        rss_start > 0 && rss_end < rss_start + 16 * 1024,
        "server memory grew from {rss_start} to {rss_end} KiB"
    );
    server.signal("-TERM");
    let deadline = Instant::now() + Duration::from_secs(10);
    while server.child.try_wait().unwrap().is_none() {
        assert!(Instant::now() < deadline, "server did not stop");
        std::thread::sleep(Duration::from_millis(20));
    }
    // iceoryx2 keeps one per-domain management segment by design.
    let left = || -> Vec<String> {
        shm_files(&p)
            .into_iter()
            .filter(|n| !n.ends_with(".global_mgmt"))
            .collect()
    };
    // The live client still owns its side of the connection (and keeps the service open).
    assert!(
        left().iter().any(|n| n.ends_with(".connection")),
        "the live client's connection is gone: {:?}",
        left()
    );
    drop(warm);
    assert!(left().is_empty(), "leaked shared memory: {:?}", left());
}
