//! The main thread's bookkeeping: the computations in progress with the clients waiting
//! for them, the queue for free workers, the cache of replies, and the loop that polls the
//! ports, hands out work, collects results and polices budgets and clients.

use super::REPLAN_WORKER;
use std::collections::{HashMap, VecDeque};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

use iceoryx2::prelude::*;

use crate::request::RequestKey;
use crate::store::{Kept, Store};
use crate::wire::{PlanRequest, PlanResponseHeader, PlanSample, ReplanRequest, Status};
use crate::{reap_dead_nodes_of, ServiceError};

use super::reply::{Port, Reply};
use super::work::{Done, Work, Worker};
use super::{OnPlan, ServeStats, ServerOptions};

/// How often dead nodes (killed clients) are reaped while serving.
const REAP_EVERY: Duration = Duration::from_secs(1);

/// How often the server looks for requests whose client went away.
const CHECK_CLIENTS_EVERY: Duration = Duration::from_millis(10);

/// A reply kept for identical plan requests.
pub(super) struct Cached {
    pub(super) key: RequestKey,
    pub(super) reply: Reply,
}

/// A client waiting for a computation.
pub(super) struct Waiter {
    pub(super) active: Port,
    pub(super) request_id: u64,
}

/// A computation and the clients waiting for it.
pub(super) struct Job {
    /// Plan requests only: identical ones join, their replies are cached.
    pub(super) key: Option<RequestKey>,
    pub(super) waiters: Vec<Waiter>,
    pub(super) cancel: Arc<AtomicBool>,
    /// Handed to a worker at.
    pub(super) started: Option<Instant>,
    /// Waiting for a free worker.
    pub(super) queued: Option<Box<Work>>,
}

/// Everything the main thread keeps while serving.
pub(super) struct State<'a, 'p> {
    pub(super) opts: &'a ServerOptions,
    pub(super) stats: ServeStats,
    pub(super) cache: Vec<Cached>,
    pub(super) jobs: HashMap<u64, Job>,
    /// Plan jobs waiting for a free plan worker, oldest first.
    pub(super) queue: VecDeque<u64>,
    pub(super) workers: Vec<Worker>,
    /// Replan jobs waiting for the replan worker, oldest first: they never wait behind plans.
    pub(super) replan_queue: VecDeque<u64>,
    pub(super) replan_worker: Worker,
    pub(super) next_job: u64,
    pub(super) on_plan: Option<OnPlan<'p>>,
    pub(super) store: Store,
    /// To the preparer thread (None once stopping).
    pub(super) preparer: Option<mpsc::Sender<(u64, Arc<Kept>)>>,
}

/// How often the ports are polled while the workers compute: a tenth of a millisecond keeps
/// a replan's wait to start well inside the controller's budget, at a few percent of a core.
const POLL_WHILE_COMPUTING: Duration = Duration::from_micros(100);

impl State<'_, '_> {
    pub(super) fn run(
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
            let busy = self
                .workers
                .iter()
                .chain([&self.replan_worker])
                .any(|w| w.busy.is_some());
            if !self.jobs.is_empty() || busy {
                // Computing: sleep on the workers' channel (a result wakes at once), poll the
                // ports every POLL_WHILE_COMPUTING (a replan arriving meanwhile waits no
                // longer to start); no spinning that would take a core from the workers.
                if node.wait(Duration::ZERO).is_err() || stop_requested() {
                    return Ok(());
                }
                match done_rx.recv_timeout(POLL_WHILE_COMPUTING) {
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

    pub(super) fn log(&self, request_id: u64, what: impl std::fmt::Display) {
        if self.opts.log_requests {
            eprintln!("request {request_id}: {what}");
        }
    }

    /// Hands queued jobs to free workers: replans to the replan worker, plans to the plan
    /// workers.
    pub(super) fn dispatch(&mut self) {
        while let Some(&next) = self.replan_queue.front() {
            if self.replan_worker.busy.is_some() {
                break;
            }
            self.replan_queue.pop_front();
            if !Self::hand_over(&mut self.jobs, &mut self.replan_worker, next) {
                self.replan_queue.push_front(next);
                break;
            }
            self.started(next, REPLAN_WORKER);
        }
        while let Some(&next) = self.queue.front() {
            let Some(free) = self.workers.iter().position(|w| w.busy.is_none()) else {
                return;
            };
            self.queue.pop_front();
            if !Self::hand_over(&mut self.jobs, &mut self.workers[free], next) {
                self.queue.push_front(next);
                continue;
            }
            self.started(next, free);
        }
    }

    /// Sends job `next` (if it still waits) to `worker`; false if the worker's thread is
    /// gone (it cannot end, short of a bug outside the contained computation): it is never
    /// used again, and the job waits for another.
    fn hand_over(jobs: &mut HashMap<u64, Job>, worker: &mut Worker, next: u64) -> bool {
        let Some(job) = jobs.get_mut(&next) else {
            return true;
        };
        let Some(work) = job.queued.take() else {
            return true;
        };
        let Some(tx) = &worker.tx else {
            job.queued = Some(work);
            return false;
        };
        if let Err(mpsc::SendError(work)) = tx.send(work) {
            job.queued = Some(work);
            worker.tx = None;
            worker.busy = Some(u64::MAX);
            return false;
        }
        job.started = Some(Instant::now());
        worker.busy = Some(next);
        true
    }

    /// Job `job` (if it was handed over) computes on `worker`: counted and logged.
    fn started(&mut self, job: u64, worker: usize) {
        let Some(j) = self.jobs.get(&job).filter(|j| j.started.is_some()) else {
            return;
        };
        self.stats.computed += 1;
        let ids: Vec<u64> = j.waiters.iter().map(|w| w.request_id).collect();
        for id in ids {
            if worker == REPLAN_WORKER {
                self.log(id, "computing on the replan worker");
            } else {
                self.log(id, format_args!("computing on worker {worker}"));
            }
        }
    }

    /// Budgets and clients that went away: a computation past its budget is answered
    /// Timeout; one nobody waits for any more is cancelled (or taken out of the queue).
    pub(super) fn police(&mut self) {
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
            self.replan_queue.retain(|&j| j != id);
        }
        for (id, what) in log {
            self.log(id, what);
        }
    }
}
