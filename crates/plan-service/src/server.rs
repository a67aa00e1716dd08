//! The plan service: one iceoryx2 request-response server answering `PlanRequest`s with a
//! header and a zero-copy slice of `PlanSample`s. The same planning function as the CLI.
//!
//! No request can stall the others. The iceoryx2 ports are not `Send`, so they stay on the
//! thread that calls [`serve`]: it receives requests, answers at once what needs no planning
//! (malformed requests, cached replies), and hands an owned copy of every other request to
//! a pool of worker threads over channels, keeping the `ActiveRequest` until the worker's
//! result comes back. It owns the clock: a computation that exceeds the compute budget is
//! answered [`Status::Timeout`] and its cancel flag is set (the planner checks it between
//! legs, see `planner::plan_cancellable`); one whose clients all went away is cancelled
//! too. A reply is sized before it is made: an oversize resampled plan is refused from its
//! duration and rate, before resampling.

use std::collections::{HashMap, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

use iceoryx2::prelude::*;
use planner::{Plan, PlanError};

use crate::request::{reply_samples, request_key, request_scenario, scenario_text, RequestKey};
use crate::wire::{
    overrides, PlanRequest, PlanResponseHeader, PlanSample, Status, MAX_SAMPLES, PROTOCOL_VERSION,
};
use crate::{open_node, open_service, reap_dead_nodes, reap_dead_nodes_of, ServiceError};

/// Default compute budget of one request (`serve --max-compute-ms`).
pub const DEFAULT_MAX_COMPUTE: Duration = Duration::from_millis(2000);

/// How often dead nodes (killed clients) are reaped while serving.
const REAP_EVERY: Duration = Duration::from_secs(1);

/// How often the server looks for requests whose client went away.
const CHECK_CLIENTS_EVERY: Duration = Duration::from_millis(10);

/// How the server runs.
pub struct ServerOptions {
    /// iceoryx2 `global.prefix`: isolates a domain (tests run in parallel with their own).
    pub prefix: Option<String>,
    /// Directory relative `robot:` paths of inline scenarios are resolved against.
    pub root: PathBuf,
    /// Replies kept for identical requests.
    pub cache_entries: usize,
    /// Threads that plan (0: one per core).
    pub workers: usize,
    /// Compute budget of one request: past it the reply is [`Status::Timeout`].
    pub max_compute: Duration,
    /// A line on stderr when a request is handed to a worker and one per reply.
    pub log_requests: bool,
    /// When set, the server also stops as soon as this becomes true (in-process use).
    pub stop: Option<Arc<AtomicBool>>,
}

impl ServerOptions {
    /// Defaults (iceoryx2's default domain, 8 cached replies, one worker per core, a 2 s
    /// budget, no request log) with relative robot paths resolved against `root`.
    pub fn new(root: PathBuf) -> ServerOptions {
        ServerOptions {
            prefix: None,
            root,
            cache_entries: 8,
            workers: 0,
            max_compute: DEFAULT_MAX_COMPUTE,
            log_requests: false,
            stop: None,
        }
    }
}

/// What happened while serving.
#[derive(Debug, Default, Clone)]
pub struct ServeStats {
    /// Requests received.
    pub requests: u64,
    /// Replies with an error status (any but Ok).
    pub errors: u64,
    /// Requests answered from the cache.
    pub cached: u64,
    /// Requests that joined an identical computation in progress.
    pub joined: u64,
    /// Computations handed to a worker.
    pub computed: u64,
    /// Resampled plans built (requests with a rate whose reply fits).
    pub resampled: u64,
    /// Replies answered `TooLarge`.
    pub too_large: u64,
    /// Of those, refused from the plan's duration and rate: the resampled plan was never
    /// built.
    pub resamples_skipped: u64,
    /// Replies answered `Timeout` (compute budget exceeded).
    pub timeouts: u64,
    /// Requests whose client went away before its reply.
    pub abandoned: u64,
    /// Computations a worker gave up because their cancel flag was set.
    pub cancelled: u64,
    /// Dead nodes whose resources were removed (at start-up, while serving, at the end).
    pub dead_nodes_reaped: u64,
}

impl std::fmt::Display for ServeStats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "requests {}, errors {}, cached {}, joined {}, computed {}, resampled {}, \
             too_large {} (resamples_skipped {}), timeouts {}, abandoned {}, cancelled {}, \
             dead_nodes_reaped {}",
            self.requests,
            self.errors,
            self.cached,
            self.joined,
            self.computed,
            self.resampled,
            self.too_large,
            self.resamples_skipped,
            self.timeouts,
            self.abandoned,
            self.cancelled,
            self.dead_nodes_reaped
        )
    }
}

type Active = iceoryx2::active_request::ActiveRequest<
    ipc::Service,
    PlanRequest,
    (),
    [PlanSample],
    PlanResponseHeader,
>;

/// A reply that is not specific to one request id (the id is set per client).
#[derive(Clone)]
struct Reply {
    header: PlanResponseHeader,
    samples: Arc<Vec<PlanSample>>,
}

impl Reply {
    fn error(status: Status, message: &str) -> Reply {
        let mut header = PlanResponseHeader {
            status: status as u32,
            ..Default::default()
        };
        header.set_message(message);
        Reply {
            header,
            samples: Arc::new(Vec::new()),
        }
    }
}

struct Cached {
    key: RequestKey,
    reply: Reply,
}

/// A request handed to a worker: owned copies, nothing of shared memory.
struct Work {
    job: u64,
    request: Box<PlanRequest>,
    text: String,
    cancel: Arc<AtomicBool>,
}

/// How a computation ended, for the statistics and the cache.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Ending {
    Ok {
        resampled: bool,
    },
    /// Too many samples; `before_resampling`: refused from the duration and the rate.
    TooLarge {
        before_resampling: bool,
    },
    /// The planner refused (NoPlan): the same request gets the same answer.
    NoPlan,
    /// Bad scenario or override (a scenario's robot file may yet appear: not cached).
    Refused,
    /// The cancel flag was set.
    Cancelled,
    Internal,
}

/// A worker's result.
struct Done {
    worker: usize,
    work: Box<Work>,
    reply: Reply,
    ending: Ending,
    /// The plan sent, for `on_plan` (Ok only).
    plan: Option<Plan>,
    /// Why, in a few words, for the request log.
    note: String,
}

/// A client waiting for a computation.
struct Waiter {
    active: Active,
    request_id: u64,
}

struct Job {
    key: RequestKey,
    waiters: Vec<Waiter>,
    cancel: Arc<AtomicBool>,
    /// Handed to a worker at.
    started: Option<Instant>,
    /// Waiting for a free worker.
    queued: Option<Box<Work>>,
}

struct Worker {
    tx: Option<mpsc::Sender<Box<Work>>>,
    /// The job it computes (also one abandoned by the server: the worker is busy until it
    /// reports back).
    busy: Option<u64>,
    handle: Option<std::thread::JoinHandle<()>>,
}

/// Called with the request (as JSON) and the plan of every Ok reply, for logging; its error
/// stops the server.
pub type OnPlan<'a> = &'a mut dyn FnMut(&serde_json::Value, &Plan) -> Result<(), String>;

/// Serves until SIGTERM or SIGINT (or `opts.stop`). `on_plan` is called on this thread for
/// every plan sent; without it the workers drop their plans as soon as the reply is packed.
pub fn serve(
    opts: &ServerOptions,
    on_plan: Option<OnPlan<'_>>,
) -> Result<ServeStats, ServiceError> {
    // Whatever killed clients and servers of earlier runs left in this domain, before this
    // server's node exists (iceoryx2 would reap them when it creates the node, uncounted).
    let stats = ServeStats {
        dead_nodes_reaped: reap_dead_nodes(opts.prefix.as_deref())?,
        ..Default::default()
    };
    let node = open_node(opts.prefix.as_deref(), "zmpath-plan-server")?;
    let service = open_service(&node)?;
    let server = service
        .server_builder()
        .initial_max_slice_len(1024)
        .allocation_strategy(AllocationStrategy::PowerOfTwo)
        .create()
        .map_err(|e| ServiceError::Port(format!("{e:?}")))?;
    let worker_count = match opts.workers {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    };
    let (done_tx, done_rx) = mpsc::channel::<Done>();
    let mut workers = Vec::with_capacity(worker_count);
    let computing = Arc::new(AtomicUsize::new(0));
    for index in 0..worker_count {
        let keep_plans = on_plan.is_some();
        workers.push(spawn_worker(
            index,
            opts.root.clone(),
            keep_plans,
            Arc::clone(&computing),
            done_tx.clone(),
        )?);
    }
    drop(done_tx);
    let mut state = State {
        opts,
        stats,
        cache: Vec::new(),
        jobs: HashMap::new(),
        queue: VecDeque::new(),
        workers,
        next_job: 0,
        on_plan,
    };
    let result = state.run(&node, &server, &done_rx);
    // Stop: every pending client is dropped (it sees the server go), every computation is
    // cancelled, the workers are joined, the last dead nodes reaped.
    for (_, job) in state.jobs.drain() {
        job.cancel.store(true, Ordering::Relaxed);
    }
    for w in &mut state.workers {
        w.tx = None;
    }
    for w in &mut state.workers {
        if let Some(h) = w.handle.take() {
            // A worker's panic is contained per request; one escaping is a bug in this file.
            let _ = h.join();
        }
    }
    // What the workers finished meanwhile (nobody waits for it any more).
    while let Ok(done) = done_rx.try_recv() {
        if done.ending == Ending::Cancelled {
            state.stats.cancelled += 1;
        }
    }
    let mut stats = state.stats;
    stats.dead_nodes_reaped += reap_dead_nodes_of(&node);
    drop(server);
    drop(service);
    drop(node);
    result.map(|()| stats)
}

fn spawn_worker(
    index: usize,
    root: PathBuf,
    keep_plans: bool,
    computing: Arc<AtomicUsize>,
    done: mpsc::Sender<Done>,
) -> Result<Worker, ServiceError> {
    let (tx, rx) = mpsc::channel::<Box<Work>>();
    let handle = std::thread::Builder::new()
        .name(format!("zmpath-plan-worker-{index}"))
        .spawn(move || {
            while let Ok(work) = rx.recv() {
                computing.fetch_add(1, Ordering::SeqCst);
                let mut finished = compute(&root, work, index);
                if !keep_plans {
                    finished.plan = None;
                }
                let sent = done.send(finished);
                // After the reply is on its way, and only when no other computation runs
                // (trimming takes the allocator's locks from it for milliseconds): the plans'
                // memory is freed by now (unless kept for the log; then after the next one).
                if computing.fetch_sub(1, Ordering::SeqCst) == 1 {
                    give_back_freed_memory();
                }
                if sent.is_err() {
                    break;
                }
            }
        })
        .map_err(|e| ServiceError::Port(format!("worker thread: {e}")))?;
    Ok(Worker {
        tx: Some(tx),
        busy: None,
        handle: Some(handle),
    })
}

/// Makes glibc give freed memory back to the system, for a process that does nothing but
/// serve (`planner-cli serve` calls it; [`serve`] does not, as it changes the whole
/// process's allocator). By default glibc raises its mmap and trim thresholds after every
/// large free (up to 32 / 64 MB) and keeps what lies below them in each thread's arena; with
/// the planner's helper threads on several arenas a server that planned a hundred wall plans
/// kept ~30 MB more than it started with (measured here, with the `malloc_trim` of
/// [`give_back_freed_memory`]; ~60 MB without). Fixed thresholds: blocks over 1 MiB are mapped
/// and unmapped on their own, an arena's free top beyond 1 MiB is returned. The price: big
/// allocations are fresh pages every time (an in-process client copying a 4 MB reply out
/// pays ~1 ms more).
pub fn tune_allocator() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes allocator parameters; these are valid values.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 1 << 20);
    }
}

/// Returns the free pages of every arena to the system. glibc keeps freed memory in its
/// arenas; without this a server that planned a hundred wall plans kept ~40 MB more than it
/// started with (measured here, even with [`tune_allocator`]). It locks each arena while it
/// trims it, so a thread allocating meanwhile waits (the main thread's way to a cached reply
/// allocates nothing).
fn give_back_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim has no preconditions; it only releases free heap pages.
    unsafe {
        libc::malloc_trim(0);
    }
}

struct State<'a, 'p> {
    opts: &'a ServerOptions,
    stats: ServeStats,
    cache: Vec<Cached>,
    jobs: HashMap<u64, Job>,
    /// Jobs waiting for a free worker, oldest first.
    queue: VecDeque<u64>,
    workers: Vec<Worker>,
    next_job: u64,
    on_plan: Option<OnPlan<'p>>,
}

impl State<'_, '_> {
    fn run(
        &mut self,
        node: &Node<ipc::Service>,
        server: &iceoryx2::port::server::Server<
            ipc::Service,
            PlanRequest,
            (),
            [PlanSample],
            PlanResponseHeader,
        >,
        done_rx: &mpsc::Receiver<Done>,
    ) -> Result<(), ServiceError> {
        let mut last_reap = Instant::now();
        let mut last_client_check = Instant::now();
        let mut last_activity = Instant::now() - Duration::from_secs(1);
        // The first wait installs iceoryx2's SIGTERM/SIGINT handling.
        if node.wait(Duration::ZERO).is_err() {
            return Ok(());
        }
        loop {
            let mut active = false;
            loop {
                match server.receive() {
                    Ok(Some(request)) => {
                        active = true;
                        self.accept(request);
                    }
                    Ok(None) => break,
                    Err(e) => return Err(ServiceError::Port(format!("receive: {e:?}"))),
                }
            }
            while let Ok(done) = done_rx.try_recv() {
                active = true;
                self.finish(done)?;
            }
            self.dispatch();
            if last_client_check.elapsed() >= CHECK_CLIENTS_EVERY {
                self.police();
                last_client_check = Instant::now();
            }
            if last_reap.elapsed() >= REAP_EVERY {
                self.stats.dead_nodes_reaped += reap_dead_nodes_of(node);
                last_reap = Instant::now();
            }
            if active {
                last_activity = Instant::now();
            }
            let stop_requested = || {
                self.opts
                    .stop
                    .as_ref()
                    .is_some_and(|s| s.load(Ordering::Relaxed))
            };
            if !self.jobs.is_empty() || self.workers.iter().any(|w| w.busy.is_some()) {
                // Computing: sleep on the workers' channel (a result wakes at once), poll the
                // port every millisecond; no spinning that would take a core from them.
                if node.wait(Duration::ZERO).is_err() || stop_requested() {
                    return Ok(());
                }
                match done_rx.recv_timeout(Duration::from_millis(1)) {
                    Ok(done) => {
                        last_activity = Instant::now();
                        self.finish(done)?;
                    }
                    Err(mpsc::RecvTimeoutError::Timeout) => {}
                    Err(mpsc::RecvTimeoutError::Disconnected) => {
                        return Err(ServiceError::Port("every plan worker is gone".into()))
                    }
                }
                continue;
            }
            // Spin while busy (microsecond latency), sleep 1 ms when idle; both check signals.
            let pause = if last_activity.elapsed() < Duration::from_millis(20) {
                Duration::ZERO
            } else {
                Duration::from_millis(1)
            };
            if node.wait(pause).is_err() || stop_requested() {
                return Ok(());
            }
            if pause.is_zero() {
                std::thread::yield_now();
            }
        }
    }

    fn log(&self, request_id: u64, what: impl std::fmt::Display) {
        if self.opts.log_requests {
            eprintln!("request {request_id}: {what}");
        }
    }

    /// A request just received: answered at once (malformed, cached), joined to an
    /// identical computation in progress, or queued for a worker.
    fn accept(&mut self, active: Active) {
        self.stats.requests += 1;
        let req: &PlanRequest = active.payload();
        let id = req.request_id;
        let text = match scenario_text(req) {
            Ok(text) => text,
            Err(r) => {
                self.stats.errors += 1;
                self.log(id, format_args!("{:?}: {}", r.status, r.message));
                respond(&active, id, &Reply::error(r.status, &r.message));
                return;
            }
        };
        // No allocation on the way to a cached reply: a worker trimming the heap holds the
        // allocator's locks for milliseconds (see give_back_freed_memory).
        if let Some(c) = self.cache.iter().find(|c| c.key.matches(req, text)) {
            self.stats.cached += 1;
            let code = c.reply.header.status;
            if code != Status::Ok as u32 {
                self.stats.errors += 1;
            }
            if code == Status::TooLarge as u32 {
                self.stats.too_large += 1;
            }
            let reply = c.reply.clone();
            self.log(
                id,
                format_args!(
                    "{} from the cache ({} samples)",
                    Status::name(code),
                    reply.samples.len()
                ),
            );
            respond(&active, id, &reply);
            return;
        }
        if let Some(job) = self.jobs.values_mut().find(|j| j.key.matches(req, text)) {
            self.stats.joined += 1;
            job.waiters.push(Waiter {
                active,
                request_id: id,
            });
            self.log(id, "joins an identical computation in progress");
            return;
        }
        let key = request_key(req, text);
        let job = self.next_job;
        self.next_job += 1;
        let cancel = Arc::new(AtomicBool::new(false));
        let work = Box::new(Work {
            job,
            request: Box::new(*req),
            text: text.to_owned(),
            cancel: Arc::clone(&cancel),
        });
        self.jobs.insert(
            job,
            Job {
                key,
                waiters: vec![Waiter {
                    active,
                    request_id: id,
                }],
                cancel,
                started: None,
                queued: Some(work),
            },
        );
        self.queue.push_back(job);
    }

    /// Hands queued jobs to free workers.
    fn dispatch(&mut self) {
        while let Some(&next) = self.queue.front() {
            let Some(free) = self.workers.iter().position(|w| w.busy.is_none()) else {
                return;
            };
            self.queue.pop_front();
            let Some(job) = self.jobs.get_mut(&next) else {
                continue;
            };
            let Some(work) = job.queued.take() else {
                continue;
            };
            let Some(tx) = &self.workers[free].tx else {
                return;
            };
            if let Err(mpsc::SendError(work)) = tx.send(work) {
                // The worker's thread ended (it cannot, short of a bug outside the contained
                // computation): never use it again, the job waits for another.
                job.queued = Some(work);
                self.queue.push_front(next);
                self.workers[free].tx = None;
                self.workers[free].busy = Some(u64::MAX);
                continue;
            }
            self.stats.computed += 1;
            job.started = Some(Instant::now());
            self.workers[free].busy = Some(next);
            let ids: Vec<u64> = job.waiters.iter().map(|w| w.request_id).collect();
            for id in ids {
                self.log(id, format_args!("computing on worker {free}"));
            }
        }
    }

    /// A worker's result: replied to every client waiting for it, cached if deterministic.
    fn finish(&mut self, done: Done) -> Result<(), ServiceError> {
        if let Some(w) = self.workers.get_mut(done.worker) {
            w.busy = None;
        }
        if done.ending == Ending::Cancelled {
            self.stats.cancelled += 1;
            self.log(
                done.work.request.request_id,
                format_args!(
                    "computation stopped by its cancel flag after {:.1} ms",
                    done.reply.header.compute_time_s * 1e3
                ),
            );
        }
        let Some(job) = self.jobs.remove(&done.work.job) else {
            // Timed out or abandoned meanwhile: nobody waits for it.
            return Ok(());
        };
        if done.ending == Ending::Cancelled {
            // Cancelled while clients still wait (cannot happen: the flag is only set once
            // nobody waits); answer them rather than leave them hanging.
            for w in job.waiters {
                self.stats.errors += 1;
                respond(
                    &w.active,
                    w.request_id,
                    &Reply::error(Status::Internal, "the computation was cancelled"),
                );
            }
            return Ok(());
        }
        if let (Some(plan), Some(on_plan)) = (&done.plan, self.on_plan.as_mut()) {
            let request_json = request_json(&done.work.request, &done.work.text);
            on_plan(&request_json, plan).map_err(ServiceError::Log)?;
        }
        drop(done.plan);
        match done.ending {
            Ending::Ok { resampled: true } => self.stats.resampled += 1,
            Ending::TooLarge { before_resampling } => {
                self.stats.too_large += job.waiters.len() as u64;
                if before_resampling {
                    self.stats.resamples_skipped += 1;
                }
            }
            _ => {}
        }
        let ok = matches!(done.ending, Ending::Ok { .. });
        for w in &job.waiters {
            if !ok {
                self.stats.errors += 1;
            }
            self.log(
                w.request_id,
                format_args!(
                    "{} in {:.1} ms: {}",
                    Status::name(done.reply.header.status),
                    done.reply.header.compute_time_s * 1e3,
                    done.note
                ),
            );
            respond(&w.active, w.request_id, &done.reply);
        }
        let deterministic = matches!(
            done.ending,
            Ending::Ok { .. } | Ending::TooLarge { .. } | Ending::NoPlan
        );
        if self.opts.cache_entries > 0 && deterministic {
            if self.cache.len() >= self.opts.cache_entries {
                self.cache.remove(0);
            }
            self.cache.push(Cached {
                key: job.key,
                reply: done.reply,
            });
        }
        Ok(())
    }

    /// Budgets and clients that went away: a computation past its budget is answered
    /// Timeout; one nobody waits for any more is cancelled (or taken out of the queue).
    fn police(&mut self) {
        let budget = self.opts.max_compute;
        let mut finished = Vec::new();
        let mut log = Vec::new();
        for (&id, job) in self.jobs.iter_mut() {
            let before = job.waiters.len();
            job.waiters.retain(|w| w.active.is_connected());
            let gone = before - job.waiters.len();
            self.stats.abandoned += gone as u64;
            if gone > 0 {
                log.push((id, format!("{gone} client(s) went away")));
            }
            let over_budget = job.started.is_some_and(|t| t.elapsed() > budget);
            if over_budget && !job.waiters.is_empty() {
                let message = format!(
                    "no plan within the server's compute budget of {} ms; the computation is cancelled",
                    budget.as_millis()
                );
                let reply = Reply::error(Status::Timeout, &message);
                for w in job.waiters.drain(..) {
                    self.stats.timeouts += 1;
                    self.stats.errors += 1;
                    log.push((
                        w.request_id,
                        format!("Timeout after {} ms", budget.as_millis()),
                    ));
                    respond(&w.active, w.request_id, &reply);
                }
            }
            if job.waiters.is_empty() {
                job.cancel.store(true, Ordering::Relaxed);
                finished.push(id);
            }
        }
        for id in finished {
            self.jobs.remove(&id);
            self.queue.retain(|&j| j != id);
        }
        for (id, what) in log {
            self.log(id, what);
        }
    }
}

/// Sends the header (with `request_id`) and samples; a client that went away in between is
/// not an error.
fn respond(active: &Active, request_id: u64, reply: &Reply) {
    let samples = &reply.samples;
    let Ok(mut response) = active.loan_slice_uninit(samples.len()) else {
        return;
    };
    *response.user_header_mut() = PlanResponseHeader {
        request_id,
        ..reply.header
    };
    let response = response.write_from_fn(|i| samples[i]);
    let _ = response.send();
}

/// A worker's whole job on one request; panics (planner bugs) become `Internal`.
fn compute(root: &Path, work: Box<Work>, worker: usize) -> Done {
    let started = Instant::now();
    let outcome = kinematics::contain::contain_panic(|| plan_reply(root, &work));
    let (mut reply, ending, plan, note) = match outcome {
        Ok(o) => o,
        Err(panic) => {
            let message = format!("internal error while planning (a bug): {panic}");
            (
                Reply::error(Status::Internal, &message),
                Ending::Internal,
                None,
                message,
            )
        }
    };
    reply.header.compute_time_s = started.elapsed().as_secs_f64();
    Done {
        worker,
        work,
        reply,
        ending,
        plan,
        note,
    }
}

type Outcome = (Reply, Ending, Option<Plan>, String);

fn refused(status: Status, message: String) -> Outcome {
    (
        Reply::error(status, &message),
        Ending::Refused,
        None,
        message,
    )
}

/// Scenario, plan, size check, resampling: the reply to one request.
fn plan_reply(root: &Path, work: &Work) -> Outcome {
    let req = &work.request;
    let sc = match request_scenario(req, &work.text, root) {
        Ok(sc) => sc,
        Err(r) => return refused(r.status, r.message),
    };
    let cancelled = || {
        (
            Reply::error(Status::Internal, "cancelled"),
            Ending::Cancelled,
            None,
            "cancelled".to_string(),
        )
    };
    let trajectory = match planner::solve_cancellable(&sc, &work.cancel) {
        Ok(t) => t,
        Err(PlanError::Cancelled) => return cancelled(),
        Err(e) => {
            let message = e.to_string();
            return (
                Reply::error(Status::NoPlan, &message),
                Ending::NoPlan,
                None,
                message,
            );
        }
    };
    drop(sc);
    let plan = trajectory.plan();
    let rate = (req.overrides & overrides::RATE != 0).then_some(req.rate_hz);
    let last_t = plan.samples.last().map_or(0.0, |s| s.t);
    // The reply's size is known from the duration: refuse before building it.
    let n = reply_samples(plan.samples.len(), last_t, rate);
    if n > MAX_SAMPLES as f64 {
        let (message, note) = match rate {
            Some(r) => (
                format!(
                    "the plan ({last_t:.2} s) resampled at {r} Hz would have {n:.0} samples, the service returns at most {MAX_SAMPLES}: ask for a lower rate_hz"
                ),
                format!("{n:.0} samples at {r} Hz > {MAX_SAMPLES}, refused before resampling (not resampled)"),
            ),
            None => (
                format!(
                    "the plan has {n:.0} samples, the service returns at most {MAX_SAMPLES}: use a coarser segment_m or a rate_hz"
                ),
                format!("{n:.0} samples > {MAX_SAMPLES}"),
            ),
        };
        let ending = Ending::TooLarge {
            before_resampling: rate.is_some(),
        };
        return (Reply::error(Status::TooLarge, &message), ending, None, note);
    }
    if work.cancel.load(Ordering::Relaxed) {
        return cancelled();
    }
    // The trajectory's robot is the scenario's: resampling reads no file.
    let (plan, resampled) = match rate {
        Some(r) => match trajectory.resample(r) {
            Ok(t) => (t.into_plan(), true),
            Err(e) => {
                let message = e.to_string();
                let reply = Reply::error(Status::Internal, &message);
                return (reply, Ending::Internal, None, message);
            }
        },
        None => (trajectory.into_plan(), false),
    };
    if plan.samples.len() > MAX_SAMPLES {
        // reply_samples is exact; this guards against a change of resample's instants.
        let message = format!(
            "the plan has {} samples, the service returns at most {MAX_SAMPLES}",
            plan.samples.len()
        );
        let reply = Reply::error(Status::TooLarge, &message);
        let ending = Ending::TooLarge {
            before_resampling: false,
        };
        return (reply, ending, None, message);
    }
    let s = &plan.summary;
    let header = PlanResponseHeader {
        protocol_version: PROTOCOL_VERSION,
        status: Status::Ok as u32,
        request_id: 0,
        sample_count: plan.samples.len() as u64,
        joint_count: plan.robot.joint_names.len() as u32,
        message_len: 0,
        duration_s: s.duration_s,
        path_length_m: s.path_length_m,
        min_s_long: s.min_s_long,
        min_s_lat: s.min_s_lat,
        min_stop_s_long: s.min_stop_s_long,
        min_stop_s_lat: s.min_stop_s_lat,
        compute_time_s: 0.0,
        max_torque_ratio: s.max_torque_ratio,
        min_air_clearance_m: s.min_air_clearance_m.unwrap_or(-1.0),
        message: [0; crate::wire::MESSAGE_BYTES],
    };
    let samples: Arc<Vec<PlanSample>> =
        Arc::new(plan.samples.iter().map(PlanSample::from).collect());
    let note = match rate {
        Some(r) => format!("{} samples at {r} Hz", samples.len()),
        None => format!("{} samples", samples.len()),
    };
    (
        Reply { header, samples },
        Ending::Ok { resampled },
        Some(plan),
        note,
    )
}

fn request_json(req: &PlanRequest, text: &str) -> serde_json::Value {
    serde_json::json!({
        "request_id": req.request_id,
        "protocol_version": req.protocol_version,
        "overrides": req.overrides,
        "mode": req.mode,
        "tool_speed_m_s": req.tool_speed_m_s,
        "critical_percent": req.critical_percent,
        "stop_distance_m": req.stop_distance_m,
        "segment_m": req.segment_m,
        "rate_hz": req.rate_hz,
        "scenario_yaml": text,
    })
}

/// The root to resolve scenarios against: the given directory, made absolute.
pub fn root_dir(root: &Path) -> PathBuf {
    std::fs::canonicalize(root).unwrap_or_else(|_| root.to_path_buf())
}
