//! Two lanes of computation, so that a replan never waits behind plans: the plan workers
//! compute on a thread pool of their own whose threads (and the workers themselves, and the
//! preparer) run at the lowest scheduling priority, and the replan worker on a pool at the
//! normal priority. A controller's replan then has the cores while plans are computed
//! (Linux: a thread's nice value and policy are its own; elsewhere both lanes run at the same
//! priority, still apart).

use std::sync::Arc;

use rayon::{ThreadPool, ThreadPoolBuilder};

use crate::ServiceError;

/// How much lower plan computations run than replans (nice +19, the lowest: a thread at
/// nice 0 gets about seventy times the share of a core of one at nice 19 when they compete;
/// at +10, ten times, the wall's replan under load took 12.7 ms against 9.0 ms at +19).
const PLANNING_NICE: i32 = 19;

/// The pools the lanes compute on.
pub(super) struct Lanes {
    pub(super) planning: Arc<ThreadPool>,
    pub(super) replanning: Arc<ThreadPool>,
}

impl Lanes {
    /// One pool per lane, each of `threads` threads (the machine's cores: either lane may
    /// use them all when the other is idle).
    pub(super) fn new(threads: usize) -> Result<Lanes, ServiceError> {
        let pool = |name: &'static str, lower: bool| {
            ThreadPoolBuilder::new()
                .num_threads(threads)
                .thread_name(move |i| format!("zmpath-{name}-{i}"))
                .start_handler(move |_| {
                    if lower {
                        lower_this_threads_priority();
                    }
                })
                .build()
                .map(Arc::new)
                .map_err(|e| ServiceError::Port(format!("{name} threads: {e}")))
        };
        Ok(Lanes {
            planning: pool("plan", true)?,
            replanning: pool("replan", false)?,
        })
    }
}

/// Lowers the calling thread's scheduling priority by [`PLANNING_NICE`] and moves it to
/// `SCHED_IDLE`, which a waking thread of normal priority preempts at once (measured on the
/// wall's replan under load: compute p50 9.0 ms at nice +19 alone, 6.7 ms with SCHED_IDLE; the
/// price is that plans advance only on cores nothing else wants). No undoing it: only for
/// threads that plan and nothing else. Best effort: where it fails the thread keeps its
/// priority.
pub(super) fn lower_this_threads_priority() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: gettid, setpriority and sched_setscheduler have no memory preconditions (the
    // parameter is a valid sched_param); on Linux PRIO_PROCESS with a thread id, and
    // sched_setscheduler with one, change that thread only.
    unsafe {
        let tid = libc::gettid();
        let now = libc::getpriority(libc::PRIO_PROCESS, tid as libc::id_t);
        let _ = libc::setpriority(libc::PRIO_PROCESS, tid as libc::id_t, now + PLANNING_NICE);
        let param = libc::sched_param { sched_priority: 0 };
        let _ = libc::sched_setscheduler(tid, libc::SCHED_IDLE, &param);
    }
}
