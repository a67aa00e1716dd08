//! Requests in, replies out: a request is answered at once, joined to an identical
//! computation, or queued; a worker's result is replied to everyone waiting and cached.

use super::REPLAN_WORKER;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use crate::replan_request::parse as parse_replan;
use crate::request::{request_key, scenario_text, RequestKey};
use crate::store::replannable;
use crate::wire::{PlanRequest, ReplanRequest, Status};
use crate::ServiceError;

use super::reply::{respond, Active, Port, Reply};
use super::state::{Cached, Job, State, Waiter};
use super::work::{Done, Ending, Task, Work};

impl State<'_, '_> {
    /// A request just received: answered at once (malformed, cached), joined to an
    /// identical computation in progress, or queued for a worker.
    pub(super) fn accept(&mut self, active: Active<PlanRequest>) {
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
    pub(super) fn accept_replan(&mut self, active: Active<ReplanRequest>) {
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
    pub(super) fn enqueue(
        &mut self,
        key: Option<RequestKey>,
        active: Port,
        request_id: u64,
        task: Task,
    ) {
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
        match self.jobs[&job].queued.as_ref().map(|w| &w.task) {
            Some(Task::Replan { .. }) => self.replan_queue.push_back(job),
            _ => self.queue.push_back(job),
        }
    }

    /// A worker's result: replied to every client waiting for it, cached if deterministic.
    pub(super) fn finish(&mut self, mut done: Done) -> Result<(), ServiceError> {
        if done.worker == REPLAN_WORKER {
            self.replan_worker.busy = None;
        } else if let Some(w) = self.workers.get_mut(done.worker) {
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
}

pub(super) fn request_json(req: &PlanRequest, text: &str) -> serde_json::Value {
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
