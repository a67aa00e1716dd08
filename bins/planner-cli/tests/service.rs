//! The plan service end to end: the server is a separate `planner-cli serve` process in its
//! own iceoryx2 domain; clients are threads of this test process (or killed processes).
//! Every test stops its server with SIGTERM and checks that nothing of its domain is left in
//! /dev/shm but iceoryx2's per-domain `…global_mgmt` segment.
use std::io::BufRead;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

mod common;
use common::{root, validate_mcap};
use plan_service::client::{ClientError, PlanClient};
use plan_service::wire::{overrides, PlanRequest, Status, MAX_SCENARIO_BYTES, PROTOCOL_VERSION};

/// A `planner-cli serve` process; its stderr (one line per request) is collected.
struct Server {
    child: Child,
    log: Arc<Mutex<Vec<String>>>,
    reader: Option<std::thread::JoinHandle<()>>,
}

impl Server {
    fn start(prefix: &str) -> Server {
        Server::start_with(prefix, &[])
    }

    fn start_with(prefix: &str, extra: &[&str]) -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_planner-cli"))
            .args(["serve", "--prefix", prefix, "--root"])
            .arg(root().join("examples"))
            .args(extra)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("server starts");
        let log = Arc::new(Mutex::new(Vec::new()));
        let reader = child.stderr.take().map(|stderr| {
            let log = Arc::clone(&log);
            std::thread::spawn(move || {
                for line in std::io::BufReader::new(stderr).lines() {
                    let Ok(line) = line else { break };
                    log.lock().unwrap().push(line);
                }
            })
        });
        let s = Server { child, log, reader };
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

    fn pid(&self) -> u32 {
        self.child.id()
    }

    fn signal(&self, sig: &str) {
        Command::new("kill")
            .args([sig, &self.child.id().to_string()])
            .status()
            .unwrap();
    }

    fn log_lines(&self) -> Vec<String> {
        self.log.lock().unwrap().clone()
    }

    /// Waits (at most `timeout`) for a log line `pred` accepts among those after the first
    /// `skip`; returns its index and text.
    fn wait_for_line(
        &self,
        skip: usize,
        timeout: Duration,
        pred: impl Fn(&str) -> bool,
    ) -> Option<(usize, String)> {
        let deadline = Instant::now() + timeout;
        loop {
            let found = self
                .log
                .lock()
                .unwrap()
                .iter()
                .enumerate()
                .skip(skip)
                .find(|(_, l)| pred(l))
                .map(|(i, l)| (i, l.clone()));
            if found.is_some() || Instant::now() > deadline {
                return found;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    /// SIGTERM, then waits for a clean exit; returns everything it printed on stderr.
    fn stop(mut self) -> Vec<String> {
        self.signal("-TERM");
        let deadline = Instant::now() + Duration::from_secs(20);
        let status = loop {
            if let Some(s) = self.child.try_wait().unwrap() {
                break s;
            }
            assert!(Instant::now() < deadline, "server did not stop on SIGTERM");
            std::thread::sleep(Duration::from_millis(20));
        };
        if let Some(r) = self.reader.take() {
            let _ = r.join();
        }
        let lines = self.log_lines();
        assert!(status.success(), "exit {status:?}: {lines:#?}");
        lines
    }
}

impl Drop for Server {
    /// SIGTERM (a SIGKILL would leave the server's files behind), SIGKILL only if that fails.
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            self.signal("-TERM");
            let deadline = Instant::now() + Duration::from_secs(10);
            while let Ok(None) = self.child.try_wait() {
                if Instant::now() > deadline {
                    let _ = self.child.kill();
                    break;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
        }
        let _ = self.child.wait();
    }
}

/// The statistics line a stopped server printed (`stopped: requests …`), as (name, value).
fn stats_of(lines: &[String]) -> std::collections::HashMap<String, u64> {
    let line = lines
        .iter()
        .find_map(|l| l.strip_prefix("stopped: "))
        .unwrap_or_else(|| panic!("no statistics in {lines:#?}"));
    line.replace(['(', ')'], ",")
        .split(',')
        .filter_map(|kv| {
            let (k, v) = kv.trim().rsplit_once(' ')?;
            Some((k.trim().to_string(), v.parse().ok()?))
        })
        .collect()
}

/// Asserts that only iceoryx2's per-domain `…global_mgmt` segment of `prefix` is left.
fn assert_no_files_left(prefix: &str) {
    let left: Vec<String> = shm_files(prefix)
        .into_iter()
        .filter(|f| !f.ends_with(".global_mgmt"))
        .collect();
    assert!(left.is_empty(), "stale shared memory of {prefix}: {left:?}");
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
    sc.solve().map(planner::Trajectory::into_plan).unwrap()
}

#[test]
fn replies_match_the_cli_plans_with_four_parallel_clients() {
    let p = prefix("par");
    let server = Server::start(&p);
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
    server.stop();
    assert_no_files_left(&p);
}

#[test]
fn malformed_requests_get_error_statuses_and_the_server_keeps_serving() {
    let p = prefix("bad");
    let server = Server::start(&p);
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
    // An inline scenario is named <request>, not after a file that does not exist.
    assert!(
        r.header.message().starts_with("<request>: line 1"),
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
    // Bounds as docs/ipc.md writes them.
    req.segment_m = 0.0;
    req.request_id = client.next_request_id();
    let r = client.request(&req, Duration::from_secs(10)).unwrap();
    assert_eq!(
        r.header.message(),
        "<request>: limits.segment_m (override): 0 must be positive and at most 0.05"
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
    drop(client);
    server.stop();
    assert_no_files_left(&p);
}

#[test]
fn clients_killed_mid_request_a_hundred_times_disturb_nobody_and_leave_no_files() {
    let p = prefix("kc");
    let server = Server::start(&p);
    let dir = common::tmp_in("kc", "");
    let wall = example("wall.yaml");
    let mut mid_request = 0;
    for i in 0..100 {
        // A request the server has not seen (no cache hit): the wall at 100 kHz, answered
        // TooLarge once its plan (tens of ms) is done.
        let file = dir.join("victim.yaml");
        std::fs::write(&file, format!("{wall}\n# victim {i}\n")).unwrap();
        let seen = server.log_lines().len();
        let mut victim = Command::new(env!("CARGO_BIN_EXE_planner-cli"))
            .args(["request", "--rate", "100000", "--prefix", &p])
            .arg(&file)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // Killed as soon as the server is computing its request.
        let started = server.wait_for_line(seen, Duration::from_secs(20), |l| {
            l.contains(": computing on worker")
        });
        let id = started.map(|(_, l)| l.split(':').next().unwrap_or_default().to_string());
        victim.kill().unwrap();
        victim.wait().unwrap();
        if let Some(id) = id {
            let answered = server
                .log_lines()
                .iter()
                .any(|l| l.starts_with(&id) && l.contains("TooLarge"));
            if !answered {
                mid_request += 1;
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    println!("{mid_request} of 100 clients killed while the server computed their request");
    assert!(
        mid_request >= 90,
        "only {mid_request} kills were mid-request"
    );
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
    drop(client);
    let lines = server.stop();
    let stats = stats_of(&lines);
    println!("server after 100 killed clients: {stats:?}");
    assert_no_files_left(&p);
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
    // The new server reaps what the killed one left.
    let again = Server::start(&p);
    let mut client2 = PlanClient::connect(Some(&p)).unwrap();
    let r = ask(
        &mut client2,
        &example("ground.yaml"),
        Duration::from_secs(30),
    )
    .unwrap();
    assert_eq!(r.status(), Some(Status::Ok));
    drop((client, client2));
    again.stop();
    assert_no_files_left(&p);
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
    let dir = common::tmp_in("svc", "");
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
        if !finished {
            // Nobody else runs in this domain to reap the killed server: do it here.
            plan_service::reap_dead_nodes(Some(&p)).unwrap();
        }
        assert_no_files_left(&p);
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

/// A `/proc/PID/status` field in KiB (`VmRSS:`, `VmHWM:`), 0 if unreadable.
fn status_kib(pid: u32, field: &str) -> u64 {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix(field))
        .and_then(|v| v.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

fn rss_kib(pid: u32) -> u64 {
    status_kib(pid, "VmRSS:")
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

/// The wall plan resampled at `rate_hz`: millions of samples at 100 kHz.
fn wall_at(client: &mut PlanClient, rate_hz: f64) -> PlanRequest {
    let mut req = PlanRequest::new(client.next_request_id(), &example("wall.yaml")).unwrap();
    req.overrides = overrides::RATE;
    req.rate_hz = rate_hz;
    req
}

/// The stress wall at 0.1 mm segments: ~92 000 samples, over a second of planning.
fn slow_scenario() -> String {
    example("stress.yaml").replace("segment_m: 0.001", "segment_m: 0.0001")
}

#[test]
fn a_100_khz_wall_request_is_refused_too_large_without_building_the_resampled_plan() {
    let p = prefix("big");
    let server = Server::start(&p);
    let mut client = PlanClient::connect(Some(&p)).unwrap();
    let req = wall_at(&mut client, 100_000.0);
    let r = client.request(&req, Duration::from_secs(60)).unwrap();
    assert_eq!(r.status(), Some(Status::TooLarge), "{}", r.header.message());
    assert!(r.samples.is_empty());
    let message = r.header.message();
    assert!(
        message.contains("resampled at 100000 Hz would have 38") && message.contains("65536"),
        "{message}"
    );
    // Asked again: answered from the cache.
    let again = wall_at(&mut client, 100_000.0);
    let r = client.request(&again, Duration::from_secs(60)).unwrap();
    assert_eq!(
        (r.status(), r.header.request_id),
        (Some(Status::TooLarge), again.request_id)
    );
    // 3.86 M resampled samples would take ~1.2 GB; the server never held more than a plan.
    let peak = status_kib(server.pid(), "VmHWM:");
    println!("server peak RSS {peak} KiB");
    assert!(peak > 0 && peak < 400 * 1024, "server peak RSS {peak} KiB");
    drop(client);
    let lines = server.stop();
    let line = lines
        .iter()
        .find(|l| l.starts_with(&format!("request {}: TooLarge", req.request_id)))
        .unwrap_or_else(|| panic!("no reply line in {lines:#?}"));
    assert!(line.contains("not resampled"), "{line}");
    let stats = stats_of(&lines);
    assert_eq!(stats["resampled"], 0, "{stats:?}");
    assert_eq!(stats["resamples_skipped"], 1, "{stats:?}");
    // The request asked again is answered from the cache (once more if the client had to
    // send it again: a request dropped with a dead client's state in its slot, docs/ipc.md).
    assert_eq!(stats["computed"], 2, "{stats:?}");
    assert!(stats["cached"] >= 1, "{stats:?}");
    assert_eq!(
        stats["requests"],
        stats["computed"] + stats["cached"],
        "{stats:?}"
    );
    assert_eq!(stats["too_large"], 1 + stats["cached"], "{stats:?}");
    assert_no_files_left(&p);
}

#[test]
fn a_ground_request_sent_while_a_long_plan_computes_is_answered_first() {
    let p = prefix("ord");
    // Two workers whatever the machine; a budget the long plan cannot exceed.
    let server = Server::start_with(&p, &["--workers", "2", "--max-compute-ms", "600000"]);
    // An id of the test's choosing (the client sends it as given).
    let mut slow = PlanRequest::new(
        0x510e_0000_0000 + u64::from(std::process::id()),
        &slow_scenario(),
    )
    .unwrap();
    slow.overrides = overrides::RATE;
    slow.rate_hz = 500.0;
    let slow_done = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let seen = server.log_lines().len();
    let waiter = std::thread::spawn({
        let (slow_done, p) = (Arc::clone(&slow_done), p.clone());
        move || {
            let mut slow_client = PlanClient::connect(Some(&p)).unwrap();
            let r = slow_client.request(&slow, Duration::from_secs(600));
            slow_done.store(true, std::sync::atomic::Ordering::SeqCst);
            r
        }
    });
    let computing = format!("request {}: computing", slow.request_id);
    server
        .wait_for_line(seen, Duration::from_secs(60), |l| l.starts_with(&computing))
        .expect("the long plan is being computed");
    let mut fast = PlanClient::connect(Some(&p)).unwrap();
    let ground = PlanRequest::new(fast.next_request_id(), &example("ground.yaml")).unwrap();
    let r = fast.request(&ground, Duration::from_secs(600)).unwrap();
    assert_eq!(r.status(), Some(Status::Ok), "{}", r.header.message());
    assert!(
        !slow_done.load(std::sync::atomic::Ordering::SeqCst),
        "the long plan was answered before the ground request"
    );
    let slow_reply = waiter.join().unwrap().unwrap();
    assert_eq!(
        slow_reply.status(),
        Some(Status::Ok),
        "{}",
        slow_reply.header.message()
    );
    assert!(slow_reply.samples.len() > 5000);
    drop(fast);
    let lines = server.stop();
    let at = |id: u64| {
        lines
            .iter()
            .position(|l| l.starts_with(&format!("request {id}: Ok")))
            .unwrap_or_else(|| panic!("no reply to {id} in {lines:#?}"))
    };
    assert!(at(ground.request_id) < at(slow.request_id), "{lines:#?}");
    assert_no_files_left(&p);
}

#[test]
fn server_memory_stays_flat_over_a_hundred_oversize_requests() {
    let p = prefix("rss");
    let server = Server::start(&p);
    let pid = server.pid();
    let rss_up = rss_kib(pid);
    // One first, to show what first use costs (models, worker arenas).
    let mut client = PlanClient::connect(Some(&p)).unwrap();
    let req = wall_at(&mut client, 100_000.0);
    let r = client.request(&req, Duration::from_secs(60)).unwrap();
    assert_eq!(r.status(), Some(Status::TooLarge));
    let rss_start = rss_kib(pid);
    // 100 different oversize requests (a different rate each: no cache hit), 4 clients.
    std::thread::scope(|scope| {
        for k in 0..4 {
            let p = &p;
            scope.spawn(move || {
                let mut client = PlanClient::connect(Some(p)).unwrap();
                for i in 0..25 {
                    let req = wall_at(&mut client, 99_000.0 - f64::from(k * 25 + i));
                    let r = client.request(&req, Duration::from_secs(120)).unwrap();
                    assert_eq!(r.status(), Some(Status::TooLarge), "{}", r.header.message());
                }
            });
        }
    });
    // The last worker gives the memory back just after its reply: give it a moment.
    let mut rss_end = rss_kib(pid);
    for _ in 0..20 {
        if rss_end <= rss_up + 10 * 1024 {
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
        rss_end = rss_kib(pid);
    }
    let peak = status_kib(pid, "VmHWM:");
    println!(
        "server RSS: {rss_up} KiB serving, {rss_start} KiB after one oversize request, \
         {rss_end} KiB after 100 more (peak {peak} KiB)"
    );
    assert!(
        rss_up > 0 && rss_end <= rss_up + 10 * 1024,
        "server memory grew from {rss_up} to {rss_end} KiB"
    );
    drop(client);
    let stats = stats_of(&server.stop());
    // Every one refused from its duration and rate; no resampled plan was built.
    assert_eq!(
        (stats["resamples_skipped"], stats["resampled"]),
        (101, 0),
        "{stats:?}"
    );
    assert_no_files_left(&p);
}

#[test]
fn a_plan_over_the_compute_budget_is_answered_timeout_and_the_server_still_answers() {
    let p = prefix("bud");
    // One worker: the next request is computed only once the cancelled plan has stopped. A
    // budget well inside the slow plan's tracking (~0.4 s of its ~0.9 s here), so that the
    // flag is set before the planner's last check whatever the load.
    let server = Server::start_with(&p, &["--workers", "1", "--max-compute-ms", "150"]);
    let mut client = PlanClient::connect(Some(&p)).unwrap();
    let mut slow_ids = Vec::new();
    for round in 0..2 {
        let slow = PlanRequest::new(client.next_request_id(), &slow_scenario()).unwrap();
        slow_ids.push(slow.request_id);
        let r = client.request(&slow, Duration::from_secs(60)).unwrap();
        assert_eq!(r.status(), Some(Status::Timeout), "{}", r.header.message());
        assert!(r.samples.is_empty());
        assert!(
            r.header.message().contains("compute budget of 150 ms"),
            "{}",
            r.header.message()
        );
        // A quick plan (the ground at 5 mm segments, ~20 ms) with a text of its own (no
        // cache hit): the worker must be free again. Only a machine too loaded to plan it
        // within the budget may answer Timeout: then it is asked again.
        let quick = example("ground.yaml").replace("segment_m: 0.001", "segment_m: 0.005");
        let mut attempt = 0;
        let r = loop {
            let text = format!("{quick}\n# round {round}, attempt {attempt}\n");
            let r = ask(&mut client, &text, Duration::from_secs(60)).unwrap();
            if r.status() != Some(Status::Timeout) || attempt == 4 {
                break r;
            }
            attempt += 1;
        };
        assert_eq!(
            r.status(),
            Some(Status::Ok),
            "round {round}: {}",
            r.header.message()
        );
    }
    drop(client);
    let lines = server.stop();
    // The worker gave the slow plans up (the planner saw the cancel flag) rather than
    // finishing them.
    for id in slow_ids {
        let stopped = format!("request {id}: computation stopped by its cancel flag");
        assert!(
            lines.iter().any(|l| l.starts_with(&stopped)),
            "{id} not cancelled: {lines:#?}"
        );
    }
    let stats = stats_of(&lines);
    println!("server with a 150 ms budget: {stats:?}");
    assert!(stats["timeouts"] >= 2, "{stats:?}");
    assert_no_files_left(&p);
}

// ---- Replan requests (service zmpath/replan/v3) ----

use plan_service::wire::{changes as change_bits, from as from_code, ReplanRequest};
use planner::replan::{Base, Changes, From, ReplanOutcome, Scope};

/// The in-process replan a replan request asks for, its outcome as the reply's status and
/// the reply's `transition_kind` code.
fn in_process(
    base: &Base,
    from: From,
    changes: &Changes,
    scope: Scope,
) -> (
    Status,
    Vec<plan_service::wire::PlanSample>,
    planner::Plan,
    u32,
) {
    use plan_service::wire::transition_kind as code;
    use planner::replan::TransitionKind;
    let outcome = base.replan_scoped(from, changes, scope).unwrap();
    let (status, transition) = match &outcome {
        ReplanOutcome::Safe(r) => (Status::Ok, r.transition.as_ref()),
        ReplanOutcome::UnsafeFromHere { transition, .. } => {
            (Status::UnsafeFromHere, Some(transition))
        }
    };
    let kind = transition.map_or(code::NONE, |t| match t.kind {
        TransitionKind::SlowingDown => code::SLOWING_DOWN,
        TransitionKind::BelowCritical => code::BELOW_CRITICAL,
        TransitionKind::StopBraking => code::STOP_BRAKING,
    });
    let plan = outcome.into_plan();
    let samples = plan
        .samples
        .iter()
        .map(plan_service::wire::PlanSample::from)
        .collect();
    (status, samples, plan, kind)
}

/// Asserts that `reply` carries exactly `samples` (every field, every bit) and the plan's
/// summary.
fn assert_same_reply(
    reply: &plan_service::client::PlanReply,
    status: Status,
    samples: &[plan_service::wire::PlanSample],
    plan: &planner::Plan,
    what: &str,
) {
    assert_eq!(
        reply.status(),
        Some(status),
        "{what}: {}",
        reply.header.message()
    );
    assert_eq!(reply.samples.len(), samples.len(), "{what}");
    for (i, (a, b)) in reply.samples.iter().zip(samples).enumerate() {
        assert!(a == b, "{what}: sample {i} differs:\n{a:?}\n{b:?}");
    }
    let h = &reply.header;
    let s = &plan.summary;
    assert_eq!(
        (
            h.duration_s,
            h.min_s_long,
            h.min_stop_s_lat,
            h.max_torque_ratio
        ),
        (
            s.duration_s,
            s.min_s_long,
            s.min_stop_s_lat,
            s.max_torque_ratio
        ),
        "{what}"
    );
    assert_eq!(h.sample_count as usize, samples.len(), "{what}");
    assert_ne!(h.plan_id, 0, "{what}: a replanned plan is kept too");
}

#[test]
fn replans_over_ipc_equal_the_in_process_replans_bit_for_bit() {
    let p = prefix("rpl");
    let server = Server::start(&p);
    let mut client = PlanClient::connect(Some(&p)).unwrap();
    let reply = ask(
        &mut client,
        &example("ground.yaml"),
        Duration::from_secs(60),
    )
    .unwrap();
    assert_eq!(reply.status(), Some(Status::Ok));
    let plan_id = reply.header.plan_id;
    assert_ne!(plan_id, 0);
    let plan = cli_plan("ground.yaml");
    let base = Base::new(&plan).unwrap();
    let end = plan.samples.last().unwrap().t;
    // Instants between samples, on different legs; a force jump, a feed override, a resume,
    // a measured state, the current leg alone.
    let force = Changes {
        normal_force_n: Some(plan.process.normal_force_n * 1.5),
        ..Default::default()
    };
    let feed = Changes {
        feed_percent: Some(50.0),
        friction_coefficient: Some(0.3),
        ..Default::default()
    };
    let mid = &plan.samples[plan.samples.len() / 2];
    let state = From::State {
        t: mid.t + 0.001,
        leg: mid.leg,
        s: mid.s + 1e-4,
        sd: mid.sd * 0.9,
    };
    let cases = [
        (From::At(end * 0.3 + 0.0007), force, Scope::All),
        (From::At(end * 0.55 + 0.0003), feed, Scope::All),
        (
            From::Resume(end * 0.4 + 0.0011),
            Changes::default(),
            Scope::All,
        ),
        (state, force, Scope::All),
        (From::At(end * 0.7 + 0.0002), force, Scope::CurrentLeg),
    ];
    let mut statuses = Vec::new();
    for (k, (from, changes, scope)) in cases.iter().enumerate() {
        let mut req =
            ReplanRequest::at_time(client.next_request_id(), plan_id, 0.0).with_changes(changes);
        match *from {
            From::At(t) => req.t = t,
            From::Resume(t) => {
                req.t = t;
                req.from = from_code::RESUME;
            }
            From::State { t, leg, s, sd } => {
                req.from = from_code::STATE;
                (req.t, req.leg, req.s, req.sd) = (t, leg as u32, s, sd);
            }
        }
        if *scope == Scope::CurrentLeg {
            req.scope = plan_service::wire::scope::CURRENT_LEG;
        }
        let r = client.replan(&req, Duration::from_secs(60)).unwrap();
        let (status, samples, new, kind) = in_process(&base, *from, changes, *scope);
        assert_same_reply(&r, status, &samples, &new, &format!("case {k} {from:?}"));
        assert_eq!(r.header.transition_kind, kind, "case {k} {from:?}");
        let info = new.replan.as_ref().unwrap();
        assert_eq!(r.header.first_leg as usize, info.first_leg);
        assert_eq!(r.header.resumed == 1, matches!(from, From::Resume(_)));
        assert_ne!(r.header.plan_id, plan_id);
        statuses.push(status);
    }
    // A replan of the replan: the kept remainder under its own id.
    let mut req = ReplanRequest::at_time(client.next_request_id(), plan_id, end * 0.3 + 0.0007)
        .with_changes(&force);
    let first = client.replan(&req, Duration::from_secs(60)).unwrap();
    let (_, _, remainder, _) = in_process(&base, From::At(req.t), &force, Scope::All);
    let t2 = (req.t + end) / 2.0 + 0.0005;
    req = ReplanRequest::at_time(client.next_request_id(), first.header.plan_id, t2).with_changes(
        &Changes {
            feed_percent: Some(60.0),
            ..Default::default()
        },
    );
    req.changes |= change_bits::RATE;
    req.rate_hz = 250.0;
    let second = client.replan(&req, Duration::from_secs(60)).unwrap();
    let base2 = Base::new(&remainder).unwrap();
    let changes2 = Changes {
        feed_percent: Some(60.0),
        ..Default::default()
    };
    let (status2, _, new2, _) = in_process(&base2, From::At(t2), &changes2, Scope::All);
    // Asked at 250 Hz: the in-process remainder resampled on the same grid.
    let resampled = planner::resample::resample(&new2, 250.0).unwrap();
    let samples2: Vec<_> = resampled
        .samples
        .iter()
        .map(plan_service::wire::PlanSample::from)
        .collect();
    assert_same_reply(
        &second,
        status2,
        &samples2,
        &resampled,
        "replan of a replan at 250 Hz",
    );
    let first_t = second.samples[0].t;
    assert!(
        first_t >= t2 && first_t < t2 + 1.0 / 250.0 + 1e-9,
        "the 250 Hz grid starts at the remainder ({t2} s), not at {first_t} s"
    );
    // A skip to the next pass from the middle of the first stroke: the server planned
    // from the request's scenario and kept it with the plan for the air moves.
    let stroke = plan
        .legs
        .iter()
        .find(|l| l.kind == planner::path::LegKind::Stroke)
        .unwrap();
    let t_skip = 0.5 * (stroke.start_t.unwrap() + stroke.end_t.unwrap()) + 0.0003;
    let skip = Changes {
        skip: Some(planner::replan::Skip::NextPass),
        ..Default::default()
    };
    let req = ReplanRequest::at_time(client.next_request_id(), plan_id, t_skip).with_changes(&skip);
    assert_eq!(req.skip, plan_service::wire::skip::NEXT_PASS);
    let r = client.replan(&req, Duration::from_secs(60)).unwrap();
    let sc = planner::Scenario::load(&root().join("examples/ground.yaml")).unwrap();
    let skipped = base
        .replan_skipping(&sc.model, &sc.problem, From::At(t_skip), &skip)
        .unwrap()
        .into_plan();
    let samples: Vec<_> = skipped
        .samples
        .iter()
        .map(plan_service::wire::PlanSample::from)
        .collect();
    assert_same_reply(&r, Status::Ok, &samples, &skipped, "skip to the next pass");
    assert!(skipped
        .replan
        .as_ref()
        .unwrap()
        .legs_of_original
        .contains(&None));
    println!("replan statuses over IPC: {statuses:?}");
    drop(client);
    let lines = server.stop();
    let stats = stats_of(&lines);
    // Eight replans, each counted once more if the client had to send it again (a request
    // dropped with a dead client's state in its slot, docs/ipc.md): as many as the distinct
    // request ids computed, the plan's aside.
    let computed: std::collections::BTreeSet<&str> = (lines.iter())
        .filter_map(|l| {
            l.strip_prefix("request ")?
                .strip_suffix(": computing on worker 0")
        })
        .chain(lines.iter().filter_map(|l| {
            l.strip_prefix("request ")?
                .strip_suffix(": computing on worker 1")
        }))
        .chain(lines.iter().filter_map(|l| {
            l.strip_prefix("request ")?
                .strip_suffix(": computing on the replan worker")
        }))
        .collect();
    assert_eq!(
        computed.len(),
        1 + 1 + 8,
        "the bad scenario, the plan, 8 replans: {lines:#?}"
    );
    let resent = lines
        .iter()
        .filter(|l| {
            l.ends_with(": computing on worker 0")
                || l.ends_with(": computing on worker 1")
                || l.ends_with(": computing on the replan worker")
        })
        .count()
        - computed.len();
    assert_eq!(stats["replans"], 8 + resent as u64, "{lines:#?}");
    assert_no_files_left(&p);
}

#[test]
fn replans_of_unknown_evicted_or_earlier_runs_plans_are_answered_unknown_plan() {
    let p = prefix("stale");
    let server = Server::start_with(&p, &["--keep-plans", "1"]);
    let mut client = PlanClient::connect(Some(&p)).unwrap();
    let ground = ask(
        &mut client,
        &example("ground.yaml"),
        Duration::from_secs(60),
    )
    .unwrap();
    let a = ground.header.plan_id;
    let ceiling = ask(
        &mut client,
        &example("ceiling.yaml"),
        Duration::from_secs(60),
    )
    .unwrap();
    let b = ceiling.header.plan_id;
    assert!(a != 0 && b != 0 && a != b);
    let replan = |client: &mut PlanClient, id: u64, t: f64| {
        let req = ReplanRequest::at_time(client.next_request_id(), id, t);
        client.replan(&req, Duration::from_secs(60)).unwrap()
    };
    // a was evicted by b (one plan kept); ids never served are unknown; 0 names no plan.
    for id in [a, 0, b + 1000, u64::MAX] {
        let r = replan(&mut client, id, 1.0);
        assert_eq!(r.status(), Some(Status::UnknownPlan), "id {id}");
        assert!(r.samples.is_empty());
        assert!(
            r.header
                .message()
                .contains(&format!("plan id {id} is not kept")),
            "{}",
            r.header.message()
        );
    }
    let r = replan(&mut client, b, 1.0);
    assert_eq!(r.status(), Some(Status::Ok), "{}", r.header.message());
    // The cached ground reply would carry the evicted id: it is planned again, a new id.
    let again = ask(
        &mut client,
        &example("ground.yaml"),
        Duration::from_secs(60),
    )
    .unwrap();
    assert_eq!(again.status(), Some(Status::Ok));
    let a2 = again.header.plan_id;
    assert!(a2 != a && a2 != 0);
    assert_eq!(replan(&mut client, a2, 1.0).status(), Some(Status::Ok));
    drop(client);
    let lines = server.stop();
    let stats = stats_of(&lines);
    assert_eq!(stats["unknown_plans"], 4, "{lines:#?}");
    assert_eq!(stats["cached"], 0, "the stale cached reply was not served");
    // A server of a later run does not know the ids of this one.
    let server = Server::start(&p);
    let mut client = PlanClient::connect(Some(&p)).unwrap();
    assert_eq!(
        replan(&mut client, a2, 1.0).status(),
        Some(Status::UnknownPlan)
    );
    drop(client);
    server.stop();
    assert_no_files_left(&p);
}

#[test]
fn malformed_replan_requests_get_error_statuses_and_the_server_keeps_serving() {
    let p = prefix("rbad");
    let server = Server::start(&p);
    let mut client = PlanClient::connect(Some(&p)).unwrap();
    let reply = ask(
        &mut client,
        &example("ground.yaml"),
        Duration::from_secs(60),
    )
    .unwrap();
    let id = reply.header.plan_id;
    let end = reply.samples.last().unwrap().t;
    type Edit = Box<dyn Fn(&mut ReplanRequest)>;
    let cases: Vec<(Edit, Status, &str)> = vec![
        (
            Box::new(|r| r.protocol_version = PROTOCOL_VERSION + 1),
            Status::BadVersion,
            "protocol_version",
        ),
        // A version-3 client reaches the same services (the layouts did not change) and is
        // told, rather than misreading a slow-down's Ok.
        (
            Box::new(|r| r.protocol_version = 3),
            Status::BadVersion,
            "protocol_version 3 is not supported; this server speaks 4",
        ),
        (Box::new(|r| r.t = f64::NAN), Status::BadRequest, "t = NaN"),
        (
            Box::new(|r| r.changes = 1 << 30),
            Status::BadRequest,
            "change bits",
        ),
        (Box::new(|r| r.from = 7), Status::BadRequest, "from 7"),
        (Box::new(|r| r.scope = 2), Status::BadRequest, "scope 2"),
        (
            Box::new(|r| {
                r.changes = change_bits::NORMAL_FORCE;
                r.normal_force_n = f64::NAN;
            }),
            Status::BadRequest,
            "normal_force_n: NaN",
        ),
        (
            Box::new(|r| {
                r.changes = change_bits::FEED;
                r.feed_percent = 150.0;
            }),
            Status::BadRequest,
            "feed_percent: 150 % is above 100 %: the plan's tool speed limit V_tmax is the process's limit (a feed override can only lower it)",
        ),
        (
            Box::new(|r| {
                r.changes = change_bits::RATE;
                r.rate_hz = -1.0;
            }),
            Status::BadRequest,
            "rate_hz",
        ),
        (
            Box::new(|r| r.t = -5.0),
            Status::BadRequest,
            "is not on the plan",
        ),
        (
            Box::new(|r| r.t = 1e9),
            Status::BadRequest,
            "is not on the plan",
        ),
        (
            Box::new(|r| {
                r.from = from_code::STATE;
                r.leg = 999;
            }),
            Status::BadRequest,
            "leg 999 is not in the plan",
        ),
        (
            Box::new(|r| {
                r.from = from_code::STATE;
                r.s = 1e6;
            }),
            Status::BadRequest,
            "is not on leg 0",
        ),
        (
            Box::new(|r| {
                r.from = from_code::STATE;
                r.sd = f64::INFINITY;
            }),
            Status::BadRequest,
            "not a path position and a speed",
        ),
        (
            Box::new(move |r| r.t = end),
            Status::BadRequest,
            "nothing is left to plan",
        ),
        (
            Box::new(|r| {
                // The force at which not even the support polygon's edge can be kept.
                r.changes = change_bits::NORMAL_FORCE | change_bits::CRITICAL_PERCENT;
                r.normal_force_n = 500.0;
                r.critical_percent = 99.0;
            }),
            Status::NoPlan,
            "",
        ),
    ];
    for (k, (edit, status, needle)) in cases.iter().enumerate() {
        let mut req = ReplanRequest::at_time(client.next_request_id(), id, end / 2.0);
        edit(&mut req);
        let r = client.replan(&req, Duration::from_secs(60)).unwrap();
        assert_eq!(
            r.status(),
            Some(*status),
            "case {k}: {}",
            r.header.message()
        );
        assert!(r.samples.is_empty() && r.header.plan_id == 0, "case {k}");
        assert!(
            r.header.message().contains(needle),
            "case {k}: '{}' lacks '{needle}'",
            r.header.message()
        );
    }
    // Still serving plans and replans.
    let req = ReplanRequest::at_time(client.next_request_id(), id, end / 2.0);
    let r = client.replan(&req, Duration::from_secs(60)).unwrap();
    assert_eq!(r.status(), Some(Status::Ok), "{}", r.header.message());
    assert_eq!(
        ask(
            &mut client,
            &example("ground.yaml"),
            Duration::from_secs(60)
        )
        .unwrap()
        .status(),
        Some(Status::Ok)
    );
    drop(client);
    server.stop();
    assert_no_files_left(&p);
}

#[path = "../../../examples/controller_demo.rs"]
mod controller_demo;

#[test]
fn the_controller_example_replans_through_a_force_jump_a_feed_override_and_an_emergency_stop() {
    let p = prefix("ctl");
    // The wall at 250 Hz takes ~0.1 s alone, but other tests plan in parallel on two cores.
    let server = Server::start_with(&p, &["--max-compute-ms", "60000"]);
    let script = controller_demo::Script::default();
    // `run` itself fails unless every tick was sent once, every switch is exact to 1e-9 in
    // q and q̇ and q is continuous from tick to tick.
    let run = controller_demo::run(Some(&p), &example("wall.yaml"), &script).unwrap();
    let steps = &run.steps;
    assert_eq!(steps.len(), 4, "the plan and three replans");
    assert!(run.max_switch_gap <= controller_demo::JOIN_TOL);
    let original = &steps[0];
    assert_ne!(original.header.plan_id, 0);
    assert!(
        original.attempts.is_empty(),
        "attempts belong to the trajectory they led to"
    );
    // The continuity check sees a step of 1 mrad in one joint, and a tick sent twice.
    controller_demo::check_continuity(&run).unwrap();
    let mut stepped = run.clone();
    stepped.executed[3000].q[2] += 1e-3;
    assert!(controller_demo::check_continuity(&stepped).is_err());
    let mut twice = run.clone();
    twice.executed.insert(2000, twice.executed[2000]);
    twice.stop_gap = twice.stop_gap.map(|g| g + 1);
    assert!(controller_demo::check_continuity(&twice).is_err());
    let tick = 1.0 / controller_demo::RATE_HZ;
    for (k, s) in steps.iter().enumerate().skip(1) {
        let h = &s.header;
        assert!(h.plan_id != 0 && h.plan_id != steps[k - 1].header.plan_id);
        // Every limit kept: the force jump is admissible, the lower feed a slow-down.
        assert_eq!(Status::from_code(h.status), Some(Status::Ok), "step {k}");
        assert!(
            s.executed_min_margin >= 10.0 - 1e-9,
            "step {k}: {}",
            s.executed_min_margin
        );
        if k < 3 {
            // A replan one tick ahead is late (a replan of the wall's rest takes longer than
            // 4 ms): dropped, the old trajectory goes on, and the one asked further ahead is
            // taken at its switch tick, where the old trajectory was moving.
            let tried = &s.attempts;
            assert!(tried.len() >= 2 && !tried[0].taken, "step {k}: {tried:?}");
            let taken = tried.last().unwrap();
            assert!(taken.taken && taken.arrived_tick <= taken.switch_tick);
            assert!(tried[..tried.len() - 1].iter().all(|t| !t.taken));
            assert!((s.first.t - taken.switch_tick as f64 * tick).abs() <= 1e-9);
            assert!(s.first.sd > 0.0, "step {k}: the switch is at speed");
        } else {
            // The resume: from rest where the planned stop from the press ends, when it ends;
            // its first sample the first tick of the grid from there.
            assert_eq!(h.resumed, 1);
            assert!(h.stop_length > 0.0 && h.stop_duration_s > 0.0);
            let last_sent = run.executed[run.stop_gap.unwrap() - 1];
            assert!((last_sent.t + tick - script.stop_at_s).abs() <= 1e-9);
            let stop_end = script.stop_at_s + h.stop_duration_s;
            assert!(
                s.first.t >= stop_end - 1e-9 && s.first.t < stop_end + tick + 1e-9,
                "{:?}",
                s.first
            );
        }
    }
    // The feed override slowed down (a transition, every limit kept).
    assert_eq!(
        steps[2].header.transition_kind,
        plan_service::wire::transition_kind::SLOWING_DOWN
    );
    // 120 N from 10 s, then half the feed: the job ends later than planned.
    assert!(steps[3].last.t > original.header.duration_s + 1.0);
    assert!(steps[3].last.sd == 0.0);
    server.stop();
    assert_no_files_left(&p);
}
