//! The plan service: one iceoryx2 request-response server answering `PlanRequest`s with a
//! header and a zero-copy slice of `PlanSample`s. The same planning function as the CLI.
//!
//! No request can stall the others. The iceoryx2 ports are not `Send`, so they stay on the
//! thread that calls [`serve`]: it receives requests, answers at once what needs no planning
//! (malformed requests, cached replies), and hands an owned copy of every other request to
//! a pool of worker threads over channels, keeping the `ActiveRequest` until the worker's
//! result comes back. It owns the clock: a computation that exceeds the compute budget is
//! answered [`Status::Timeout`] and its cancel flag is set (the planner checks it between
//! legs, see `planner::solve_cancellable`); one whose clients all went away is cancelled
//! too. A reply is sized before it is made: an oversize resampled plan is refused from its
//! duration and rate, before resampling.

use std::collections::{HashMap, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

use iceoryx2::prelude::*;
use planner::{Plan, PlanError};

use crate::replan_request::{parse as parse_replan, Replan};
use crate::request::{reply_samples, request_key, request_scenario, scenario_text, RequestKey};
use crate::store::{first_id_of_this_run, replannable, Kept, Store};
use crate::wire::{
    overrides, replan_outcome, transition_kind, PlanRequest, PlanResponseHeader, PlanSample,
    ReplanRequest, Status, MAX_SAMPLES, PROTOCOL_VERSION,
};
use crate::{
    open_node, open_replan_service, open_service, reap_dead_nodes, reap_dead_nodes_of, ServiceError,
};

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
    /// Plans kept (with their prepared `replan::Base`) for replan requests: the last ones
    /// served or replanned, least recently used out first (0: replans are all UnknownPlan).
    pub keep_plans: usize,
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
            keep_plans: 8,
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
    /// Of the requests, replan requests.
    pub replans: u64,
    /// Replan requests naming a plan the server does not keep.
    pub unknown_plans: u64,
}

impl std::fmt::Display for ServeStats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "requests {}, errors {}, cached {}, joined {}, computed {}, resampled {}, \
             too_large {} (resamples_skipped {}), timeouts {}, abandoned {}, cancelled {}, \
             dead_nodes_reaped {}, replans {}, unknown_plans {}",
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
            self.dead_nodes_reaped,
            self.replans,
            self.unknown_plans
        )
    }
}

type Active<Req> = iceoryx2::active_request::ActiveRequest<
    ipc::Service,
    Req,
    (),
    [PlanSample],
    PlanResponseHeader,
>;

/// A request waiting for its reply, on the port it came from.
enum Port {
    Plan(Active<PlanRequest>),
    Replan(Active<ReplanRequest>),
}

impl Port {
    fn is_connected(&self) -> bool {
        match self {
            Port::Plan(a) => a.is_connected(),
            Port::Replan(a) => a.is_connected(),
        }
    }

    fn respond(&self, request_id: u64, reply: &Reply) {
        match self {
            Port::Plan(a) => respond(a, request_id, reply),
            Port::Replan(a) => respond(a, request_id, reply),
        }
    }
}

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
    request_id: u64,
    task: Task,
    cancel: Arc<AtomicBool>,
}

enum Task {
    Plan {
        request: Box<PlanRequest>,
        text: String,
    },
    /// A replan of the kept plan `plan_id`.
    Replan {
        replan: Replan,
        plan_id: u64,
        kept: Arc<Kept>,
    },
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
    /// The plan sent, for `on_plan` (Ok replies to plan requests only).
    plan: Option<Plan>,
    /// The planner's own plan of an Ok reply (not resampled), to keep for replans, and the
    /// scenario it comes from.
    own: Option<Plan>,
    scenario: Option<Arc<planner::Scenario>>,
    /// Why, in a few words, for the request log.
    note: String,
}

/// A client waiting for a computation.
struct Waiter {
    active: Port,
    request_id: u64,
}

struct Job {
    /// Plan requests only: identical ones join, their replies are cached.
    key: Option<RequestKey>,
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
    let replan_service = open_replan_service(&node)?;
    let replan_server = replan_service
        .server_builder()
        .initial_max_slice_len(1024)
        .allocation_strategy(AllocationStrategy::PowerOfTwo)
        .create()
        .map_err(|e| ServiceError::Port(format!("{e:?}")))?;
    let (preparer_tx, preparer) = spawn_preparer(opts.log_requests)?;
    let worker_count = match opts.workers {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    };
    let (done_tx, done_rx) = mpsc::channel::<Done>();
    let mut workers = Vec::with_capacity(worker_count);
    let computing = Arc::new(AtomicUsize::new(0));
    for index in 0..worker_count {
        let keep = Keep {
            sent: on_plan.is_some(),
            own: opts.keep_plans > 0,
        };
        workers.push(spawn_worker(
            index,
            opts.root.clone(),
            keep,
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
        store: Store::new(opts.keep_plans, first_id_of_this_run()),
        preparer: Some(preparer_tx),
    };
    let result = state.run(&node, &server, &replan_server, &done_rx);
    // Stop: every pending client is dropped (it sees the server go), every computation is
    // cancelled, the workers are joined, the last dead nodes reaped.
    for (_, job) in state.jobs.drain() {
        job.cancel.store(true, Ordering::Relaxed);
    }
    for w in &mut state.workers {
        w.tx = None;
    }
    state.preparer = None;
    // The preparer finishes the plan it prepares (a fraction of a second), skips the rest.
    let _ = preparer.join();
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
    drop(replan_server);
    drop(replan_service);
    drop(server);
    drop(service);
    drop(node);
    result.map(|()| stats)
}

/// Which plans a worker hands back with its result.
#[derive(Clone, Copy)]
struct Keep {
    /// The plan sent (for `on_plan`).
    sent: bool,
    /// The planner's own plan (for the store).
    own: bool,
}

/// Where kept plans (by id) are handed to the preparer thread.
type PrepareQueue = mpsc::Sender<(u64, Arc<Kept>)>;

/// The thread that prepares every kept plan for replanning (`replan::Base::new`: ~0.1 s for
/// the wall demo) right after its reply is sent, so that the first replan of a plan does not
/// pay for it. It skips plans the store dropped meanwhile; a replan arriving before it is
/// done waits for it or, if it has not started, prepares the plan itself. It runs at the
/// workers' priority: a replan may wait for it, so a lower one would be a priority inversion.
fn spawn_preparer(log: bool) -> Result<(PrepareQueue, std::thread::JoinHandle<()>), ServiceError> {
    let (tx, rx) = mpsc::channel::<(u64, Arc<Kept>)>();
    let handle = std::thread::Builder::new()
        .name("zmpath-replan-preparer".into())
        .spawn(move || {
            while let Ok((id, kept)) = rx.recv() {
                // Only the channel's copy and the store's: not dropped yet.
                if Arc::strong_count(&kept) < 2 || kept.is_prepared() {
                    continue;
                }
                let started = Instant::now();
                let result = kinematics::contain::contain_panic(|| kept.base().map(|_| ()));
                if log {
                    let ms = started.elapsed().as_secs_f64() * 1e3;
                    match result {
                        Ok(Ok(())) => eprintln!("plan {id}: prepared for replanning in {ms:.1} ms"),
                        Ok(Err(e)) => eprintln!("plan {id}: cannot be replanned: {e}"),
                        Err(panic) => eprintln!("plan {id}: preparing panicked (a bug): {panic}"),
                    }
                }
            }
        })
        .map_err(|e| ServiceError::Port(format!("preparer thread: {e}")))?;
    Ok((tx, handle))
}

fn spawn_worker(
    index: usize,
    root: PathBuf,
    keep: Keep,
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
                if !keep.sent {
                    finished.plan = None;
                }
                if !keep.own {
                    finished.own = None;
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
    store: Store,
    /// To the preparer thread (None once stopping).
    preparer: Option<mpsc::Sender<(u64, Arc<Kept>)>>,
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
        replan_server: &iceoryx2::port::server::Server<
            ipc::Service,
            ReplanRequest,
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
            loop {
                match replan_server.receive() {
                    Ok(Some(request)) => {
                        active = true;
                        self.accept_replan(request);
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
    fn accept(&mut self, active: Active<PlanRequest>) {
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
        let hit = self.cache.iter().position(|c| c.key.matches(req, text));
        // A cached plan whose kept copy is gone would carry a stale plan id: plan it again.
        if let Some(at) = hit {
            let plan_id = self.cache[at].reply.header.plan_id;
            if plan_id != 0 && self.store.get(plan_id).is_none() {
                self.cache.remove(at);
            }
        }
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
        if let Some(job) = self
            .jobs
            .values_mut()
            .find(|j| j.key.as_ref().is_some_and(|k| k.matches(req, text)))
        {
            self.stats.joined += 1;
            job.waiters.push(Waiter {
                active: Port::Plan(active),
                request_id: id,
            });
            self.log(id, "joins an identical computation in progress");
            return;
        }
        let key = request_key(req, text);
        let task = Task::Plan {
            request: Box::new(*req),
            text: text.to_owned(),
        };
        self.enqueue(Some(key), Port::Plan(active), id, task);
    }

    /// A replan request just received: answered at once when malformed or when it names a
    /// plan that is not kept, else queued for a worker (never joined or cached: the state
    /// differs every time).
    fn accept_replan(&mut self, active: Active<ReplanRequest>) {
        self.stats.requests += 1;
        self.stats.replans += 1;
        let req: &ReplanRequest = active.payload();
        let id = req.request_id;
        let replan = match parse_replan(req) {
            Ok(r) => r,
            Err(r) => {
                self.stats.errors += 1;
                self.log(id, format_args!("replan: {:?}: {}", r.status, r.message));
                respond(&active, id, &Reply::error(r.status, &r.message));
                return;
            }
        };
        let plan_id = replan.plan_id;
        let Some(kept) = self.store.get(plan_id) else {
            self.stats.errors += 1;
            self.stats.unknown_plans += 1;
            let message = format!(
                "plan id {plan_id} is not kept by this server (it keeps the last {} plans it served or replanned, of this run only): request the plan again",
                self.opts.keep_plans
            );
            self.log(id, format_args!("replan: UnknownPlan {plan_id}"));
            respond(&active, id, &Reply::error(Status::UnknownPlan, &message));
            return;
        };
        let task = Task::Replan {
            replan,
            plan_id,
            kept,
        };
        self.enqueue(None, Port::Replan(active), id, task);
    }

    /// A new computation, waiting for a free worker.
    fn enqueue(&mut self, key: Option<RequestKey>, active: Port, request_id: u64, task: Task) {
        let job = self.next_job;
        self.next_job += 1;
        let cancel = Arc::new(AtomicBool::new(false));
        let work = Box::new(Work {
            job,
            request_id,
            task,
            cancel: Arc::clone(&cancel),
        });
        self.jobs.insert(
            job,
            Job {
                key,
                waiters: vec![Waiter { active, request_id }],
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
    fn finish(&mut self, mut done: Done) -> Result<(), ServiceError> {
        if let Some(w) = self.workers.get_mut(done.worker) {
            w.busy = None;
        }
        if done.ending == Ending::Cancelled {
            self.stats.cancelled += 1;
            self.log(
                done.work.request_id,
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
                w.active.respond(
                    w.request_id,
                    &Reply::error(Status::Internal, "the computation was cancelled"),
                );
            }
            return Ok(());
        }
        if let Task::Plan { request, text } = &done.work.task {
            let sent = done.plan.as_ref().or(done.own.as_ref());
            if let (Some(plan), Some(on_plan)) = (sent, self.on_plan.as_mut()) {
                let request_json = request_json(request, text);
                on_plan(&request_json, plan).map_err(ServiceError::Log)?;
            }
        }
        drop(done.plan.take());
        // Kept for replans under a new id, which the reply (and its cached copy) carries.
        if let Some(own) = done.own.take().filter(replannable) {
            if let Some((plan_id, kept)) = self.store.insert(own, done.scenario.take()) {
                done.reply.header.plan_id = plan_id;
                if let Some(tx) = &self.preparer {
                    let _ = tx.send((plan_id, kept));
                }
            }
        }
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
            w.active.respond(w.request_id, &done.reply);
        }
        let deterministic = matches!(
            done.ending,
            Ending::Ok { .. } | Ending::TooLarge { .. } | Ending::NoPlan
        );
        if let (true, true, Some(key)) = (self.opts.cache_entries > 0, deterministic, job.key) {
            if self.cache.len() >= self.opts.cache_entries {
                self.cache.remove(0);
            }
            self.cache.push(Cached {
                key,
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
                    w.active.respond(w.request_id, &reply);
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
fn respond<Req: std::fmt::Debug + ZeroCopySend>(
    active: &Active<Req>,
    request_id: u64,
    reply: &Reply,
) {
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
    let outcome = kinematics::contain::contain_panic(|| match &work.task {
        Task::Plan { request, text } => plan_reply(root, request, text, &work.cancel),
        Task::Replan {
            replan,
            plan_id,
            kept,
        } => replan_reply(replan, *plan_id, kept),
    });
    let mut o = outcome.unwrap_or_else(|panic| {
        let message = format!("internal error while planning (a bug): {panic}");
        Outcome::failed(Status::Internal, Ending::Internal, message)
    });
    o.reply.header.compute_time_s = started.elapsed().as_secs_f64();
    Done {
        worker,
        work,
        reply: o.reply,
        ending: o.ending,
        plan: o.sent,
        own: o.own,
        scenario: o.scenario,
        note: o.note,
    }
}

/// What a worker's computation gives.
struct Outcome {
    reply: Reply,
    ending: Ending,
    /// The plan sent when it differs from `own` (resampled).
    sent: Option<Plan>,
    /// The planner's own plan (Ok replies), and its scenario.
    own: Option<Plan>,
    scenario: Option<Arc<planner::Scenario>>,
    note: String,
}

impl Outcome {
    fn failed(status: Status, ending: Ending, message: String) -> Outcome {
        Outcome {
            reply: Reply::error(status, &message),
            ending,
            sent: None,
            own: None,
            scenario: None,
            note: message,
        }
    }
}

fn refused(status: Status, message: String) -> Outcome {
    Outcome::failed(status, Ending::Refused, message)
}

fn cancelled() -> Outcome {
    Outcome::failed(Status::Internal, Ending::Cancelled, "cancelled".into())
}

/// Scenario, plan, then the reply.
fn plan_reply(root: &Path, req: &PlanRequest, text: &str, cancel: &AtomicBool) -> Outcome {
    let sc = match request_scenario(req, text, root) {
        Ok(sc) => sc,
        Err(r) => return refused(r.status, r.message),
    };
    let plan = match planner::solve_cancellable(&sc.model, &sc.problem, cancel) {
        Ok(t) => t.into_plan(),
        Err(PlanError::Cancelled) => return cancelled(),
        Err(e) => return Outcome::failed(Status::NoPlan, Ending::NoPlan, e.to_string()),
    };
    // The scenario's robot, so that resampling reads no file.
    let model = sc.model.checker_model();
    let rate = (req.overrides & overrides::RATE != 0).then_some(req.rate_hz);
    let header = PlanResponseHeader {
        status: Status::Ok as u32,
        ..Default::default()
    };
    Outcome {
        scenario: Some(Arc::new(sc)),
        ..packed(plan, Some(&model), rate, cancel, header)
    }
}

/// A replan of a kept plan, then the reply; its header says how the new plan begins.
fn replan_reply(r: &Replan, plan_id: u64, kept: &Kept) -> Outcome {
    use planner::replan::{ReplanError, ReplanOutcome, TransitionKind};
    let base = match kept.base() {
        Ok(b) => b,
        Err(e) => {
            let message = format!("plan {plan_id} cannot be replanned: {e}");
            return Outcome::failed(Status::NoPlan, Ending::NoPlan, message);
        }
    };
    let outcome = match (r.changes.skip, &kept.scenario) {
        (Some(_), Some(sc)) => base.replan_skipping(&sc.model, &sc.problem, r.from, &r.changes),
        _ => base.replan_scoped(r.from, &r.changes, r.scope),
    };
    let outcome = match outcome {
        Ok(o) => o,
        Err(e) => {
            let status = match e {
                ReplanError::BadChange { .. }
                | ReplanError::BadState(_)
                | ReplanError::TimeOutside { .. }
                | ReplanError::NothingLeft { .. } => Status::BadRequest,
                _ => Status::NoPlan,
            };
            return refused(status, format!("plan {plan_id}: {e}"));
        }
    };
    let mut header = PlanResponseHeader {
        status: Status::Ok as u32,
        replan_outcome: replan_outcome::SAFE,
        ..Default::default()
    };
    let replanned = match outcome {
        ReplanOutcome::Safe(r) => r,
        ReplanOutcome::UnsafeFromHere {
            replanned,
            transition: t,
        } => {
            header.status = Status::UnsafeFromHere as u32;
            header.replan_outcome = replan_outcome::UNSAFE_FROM_HERE;
            header.transition_kind = match t.kind {
                TransitionKind::SlowingDown => transition_kind::SLOWING_DOWN,
                TransitionKind::BelowCritical => transition_kind::BELOW_CRITICAL,
            };
            header.transition_relaxed_by_percent = t.relaxed_by_percent;
            header.transition_worst_margin_percent = t.worst_margin_percent;
            header.transition_worst_stop_margin_percent = t.worst_stop_margin_percent;
            header.transition_length = t.transition_s;
            header.transition_time_s = t.transition_time_s;
            header.transition_samples = t.samples as u64;
            replanned
        }
    };
    if let Some(stop) = &replanned.stop {
        header.stop_length = stop.distance;
        header.stop_duration_s = stop.duration_s;
        header.stop_min_margin_percent = stop.margins.min();
    }
    if let Some(info) = &replanned.plan.replan {
        header.first_leg = info.first_leg as u32;
        header.resumed = u32::from(info.resume);
    }
    let never = AtomicBool::new(false);
    Outcome {
        scenario: kept.scenario.clone(),
        ..packed(replanned.plan, None, r.rate_hz, &never, header)
    }
}

/// The reply carrying `plan` (resampled at `rate` if given, on `model` when the caller has
/// the plan's robot loaded, else on the robot its files name), sized before it is made; the
/// summary goes into `header`, whose status and replan fields are kept.
fn packed(
    plan: Plan,
    model: Option<&model::Model>,
    rate: Option<f64>,
    cancel: &AtomicBool,
    header: PlanResponseHeader,
) -> Outcome {
    let first_t = plan.samples.first().map_or(0.0, |s| s.t);
    let last_t = plan.samples.last().map_or(0.0, |s| s.t);
    // The reply's size is known from the duration: refuse before building it.
    let n = reply_samples(plan.samples.len(), first_t, last_t, rate);
    let duration = last_t - first_t;
    if n > MAX_SAMPLES as f64 {
        let (message, note) = match rate {
            Some(r) => (
                format!(
                    "the plan ({duration:.2} s) resampled at {r} Hz would have {n:.0} samples, the service returns at most {MAX_SAMPLES}: ask for a lower rate_hz"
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
        return Outcome {
            note,
            ..Outcome::failed(Status::TooLarge, ending, message)
        };
    }
    if cancel.load(Ordering::Relaxed) {
        return cancelled();
    }
    let resampled = match rate {
        Some(r) => match match model {
            Some(m) => planner::resample::resample_on(m, &plan, r),
            None => planner::resample::resample(&plan, r),
        } {
            Ok(p) => Some(p),
            Err(e) => return Outcome::failed(Status::Internal, Ending::Internal, e.to_string()),
        },
        None => None,
    };
    let sent = resampled.as_ref().unwrap_or(&plan);
    if sent.samples.len() > MAX_SAMPLES {
        // reply_samples is exact; this guards against a change of resample's instants.
        let message = format!(
            "the plan has {} samples, the service returns at most {MAX_SAMPLES}",
            sent.samples.len()
        );
        let ending = Ending::TooLarge {
            before_resampling: false,
        };
        return Outcome::failed(Status::TooLarge, ending, message);
    }
    let s = &sent.summary;
    let header = PlanResponseHeader {
        protocol_version: PROTOCOL_VERSION,
        request_id: 0,
        sample_count: sent.samples.len() as u64,
        joint_count: sent.robot.joint_names.len() as u32,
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
        plan_id: 0,
        ..header
    };
    let samples: Arc<Vec<PlanSample>> =
        Arc::new(sent.samples.iter().map(PlanSample::from).collect());
    let note = match rate {
        Some(r) => format!("{} samples at {r} Hz", samples.len()),
        None => format!("{} samples", samples.len()),
    };
    Outcome {
        reply: Reply { header, samples },
        ending: Ending::Ok {
            resampled: resampled.is_some(),
        },
        sent: resampled,
        own: Some(plan),
        scenario: None,
        note,
    }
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
