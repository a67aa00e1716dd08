//! The plan service: one iceoryx2 request-response server answering `PlanRequest`s with a
//! header and a zero-copy slice of `PlanSample`s. The same planning function as the CLI.
//!
//! No request can stall the others. The iceoryx2 ports are not `Send`, so they stay on the
//! thread that calls [`serve`]: it receives requests, answers at once what needs no planning
//! (malformed requests, cached replies), and hands an owned copy of every other request to
//! a pool of worker threads over channels, keeping the `ActiveRequest` until the worker's
//! result comes back. It owns the clock: a computation that exceeds the compute budget is
//! answered [`Status::Timeout`](crate::wire::Status::Timeout) and its cancel flag is set
//! (the planner checks it between legs, see `planner::solve_cancellable`); one whose
//! clients all went away is cancelled too. A reply is sized before it is made: an oversize
//! resampled plan is refused from its duration and rate, before resampling.
//!
//! The parts: `state` (the main thread's bookkeeping and loop), `requests` (requests in,
//! replies out), `work` (the worker and preparer threads), `compute` (a worker's job on
//! one request), `reply` (replies and their ports), `memory` (the allocator).

/// The index the replan worker reports its results under (the plan workers count from 0).
pub(super) const REPLAN_WORKER: usize = usize::MAX;

mod compute;
mod lanes;
mod memory;
mod reply;
mod requests;
mod state;
mod work;

use std::collections::{HashMap, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

use iceoryx2::prelude::*;
use planner::Plan;

use crate::store::{first_id_of_this_run, Store};
use crate::{
    open_node, open_replan_service, open_service, reap_dead_nodes, reap_dead_nodes_of, ServiceError,
};

pub use compute::{answer_replan_bytes, KeptPlan};
pub use memory::tune_allocator;
use state::State;
use work::{spawn_preparer, spawn_worker, Done, Ending, Keep, Lane};

/// Default compute budget of one request (`serve --max-compute-ms`).
pub(crate) const DEFAULT_MAX_COMPUTE: Duration = Duration::from_millis(2000);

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
    /// Compute budget of one request: past it the reply is [`Status::Timeout`](crate::wire::Status::Timeout).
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
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let lanes = lanes::Lanes::new(cores)?;
    let (preparer_tx, preparer) = spawn_preparer(opts.log_requests, Arc::clone(&lanes.planning))?;
    let worker_count = match opts.workers {
        0 => cores,
        n => n,
    };
    let (done_tx, done_rx) = mpsc::channel::<Done>();
    let mut workers = Vec::with_capacity(worker_count);
    let computing = Arc::new(AtomicUsize::new(0));
    let keep = Keep {
        sent: on_plan.is_some(),
        own: opts.keep_plans > 0,
    };
    for index in 0..worker_count {
        let lane = Lane {
            pool: Arc::clone(&lanes.planning),
            planning: true,
        };
        let (root, computing) = (opts.root.clone(), Arc::clone(&computing));
        workers.push(spawn_worker(
            index,
            root,
            keep,
            computing,
            done_tx.clone(),
            lane,
        )?);
    }
    let lane = Lane {
        pool: Arc::clone(&lanes.replanning),
        planning: false,
    };
    let replan_worker = spawn_worker(
        REPLAN_WORKER,
        opts.root.clone(),
        keep,
        Arc::clone(&computing),
        done_tx.clone(),
        lane,
    )?;
    drop(done_tx);
    let mut state = State {
        opts,
        stats,
        cache: Vec::new(),
        jobs: HashMap::new(),
        queue: VecDeque::new(),
        workers,
        replan_queue: VecDeque::new(),
        replan_worker,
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
    for w in state.workers.iter_mut().chain([&mut state.replan_worker]) {
        w.tx = None;
    }
    state.preparer = None;
    // The preparer finishes the plan it prepares (a fraction of a second), skips the rest.
    let _ = preparer.join();
    for w in state.workers.iter_mut().chain([&mut state.replan_worker]) {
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

/// The root to resolve scenarios against: the given directory, made absolute.
pub fn root_dir(root: &Path) -> PathBuf {
    std::fs::canonicalize(root).unwrap_or_else(|_| root.to_path_buf())
}
