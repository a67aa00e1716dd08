//! A plan client that does what iceoryx2 0.10 leaves to the application: it matches the
//! echoed request id and drops strays (a client taking a dead client's slot can receive that
//! client's response, upstream #1905), times out, and notices a dead server (which stays
//! "connected" until someone reaps dead nodes) by reaping them while it waits.

use std::time::{Duration, Instant};

use iceoryx2::prelude::*;

use crate::wire::{PlanRequest, PlanResponseHeader, PlanSample, ReplanRequest, Status};
use crate::{
    open_node, open_replan_service, open_service, PlanService, ReplanService, ServiceError,
};

/// Why a request got no reply.
#[derive(Debug, thiserror::Error)]
pub enum ClientError {
    /// The service could not be opened.
    #[error(transparent)]
    Service(#[from] ServiceError),
    /// No server offers the service.
    #[error("no plan server is running (service '{}')", crate::SERVICE_NAME)]
    NoServer,
    /// The server went away while the request was pending.
    #[error("the plan server went away while the request was pending")]
    ServerGone,
    /// No reply within the timeout.
    #[error("no reply within {0:?}")]
    Timeout(Duration),
    /// The iceoryx2 transport failed (a client port, sending, receiving).
    #[error("iceoryx2: {0}")]
    Transport(String),
}

/// A reply copied out of shared memory.
#[derive(Debug, Clone)]
pub struct PlanReply {
    /// The response header: status, ids, the plan's summary.
    pub header: PlanResponseHeader,
    /// The samples of the response slice.
    pub samples: Vec<PlanSample>,
}

impl PlanReply {
    /// The header's status, or None for a code this build does not know.
    pub fn status(&self) -> Option<Status> {
        Status::from_code(self.header.status)
    }
}

type Port<Req> =
    iceoryx2::port::client::Client<ipc::Service, Req, (), [PlanSample], PlanResponseHeader>;

/// A client of both services (plan and replan requests) of one domain. Fields drop in
/// declaration order: the ports, then the services, then the node, so that each removes its
/// shared-memory resources while what it belongs to still exists.
pub struct PlanClient {
    client: Port<PlanRequest>,
    replan_client: Port<ReplanRequest>,
    _service: PlanService,
    _replan_service: ReplanService,
    node: Node<ipc::Service>,
    next_id: u64,
}

type Pending<Req> = iceoryx2::pending_response::PendingResponse<
    ipc::Service,
    Req,
    (),
    [PlanSample],
    PlanResponseHeader,
>;

/// How long a client keeps reaping dead nodes before it believes a disconnected server is alive.
const SERVER_DEATH_GRACE: Duration = Duration::from_millis(200);

/// Times a request dropped by a live server is sent again.
const MAX_RESENDS: usize = 3;

/// How often a waiting client reaps dead nodes to notice a killed server.
const REAP_EVERY: Duration = Duration::from_millis(100);

impl PlanClient {
    /// Connects in the domain of `prefix`.
    pub fn connect(prefix: Option<&str>) -> Result<Self, ClientError> {
        let node = open_node(prefix, "zmpath-plan-client")?;
        let service = open_service(&node)?;
        let client = service
            .client_builder()
            .create()
            .map_err(|e| ClientError::Transport(format!("client: {e:?}")))?;
        let replan_service = open_replan_service(&node)?;
        let replan_client = replan_service
            .client_builder()
            .create()
            .map_err(|e| ClientError::Transport(format!("replan client: {e:?}")))?;
        // Request ids start from the process id and time, so that a stray reply to an earlier
        // client in this slot can never carry an id this client uses.
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64);
        let seed = ((std::process::id() as u64) << 32) ^ nanos;
        Ok(PlanClient {
            node,
            _service: service,
            _replan_service: replan_service,
            client,
            replan_client,
            next_id: seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1,
        })
    }

    /// A fresh request id.
    pub fn next_request_id(&mut self) -> u64 {
        self.next_id = self.next_id.wrapping_add(1);
        self.next_id
    }

    /// Sends `request` (its `request_id` is used as given) and waits for the matching reply,
    /// handing the zero-copy header and samples to `read`.
    pub(crate) fn request_with<R>(
        &mut self,
        request: &PlanRequest,
        timeout: Duration,
        read: impl FnMut(&PlanResponseHeader, &[PlanSample]) -> R,
    ) -> Result<R, ClientError> {
        let id = request.request_id;
        exchange(&self.node, &self.client, request, id, timeout, read)
    }

    /// A replan request (service [`crate::REPLAN_SERVICE_NAME`]), as [`PlanClient::request_with`].
    pub(crate) fn replan_with<R>(
        &mut self,
        request: &ReplanRequest,
        timeout: Duration,
        read: impl FnMut(&PlanResponseHeader, &[PlanSample]) -> R,
    ) -> Result<R, ClientError> {
        let id = request.request_id;
        exchange(&self.node, &self.replan_client, request, id, timeout, read)
    }

    /// Sends a replan `request` (its `request_id` is used as given) and waits for the
    /// matching reply, copied out of shared memory.
    pub fn replan(
        &mut self,
        request: &ReplanRequest,
        timeout: Duration,
    ) -> Result<PlanReply, ClientError> {
        self.replan_with(request, timeout, |h, s| PlanReply {
            header: *h,
            samples: s.to_vec(),
        })
    }

    /// Sends `request` (its `request_id` is used as given) and waits for the matching
    /// reply, copied out of shared memory.
    pub fn request(
        &mut self,
        request: &PlanRequest,
        timeout: Duration,
    ) -> Result<PlanReply, ClientError> {
        self.request_with(request, timeout, |h, s| PlanReply {
            header: *h,
            samples: s.to_vec(),
        })
    }
}

/// Sends `request` on `port` and waits for the reply with `request_id` (see the module doc).
fn exchange<Req: std::fmt::Debug + ZeroCopySend + Copy, R>(
    node: &Node<ipc::Service>,
    port: &Port<Req>,
    request: &Req,
    request_id: u64,
    timeout: Duration,
    mut read: impl FnMut(&PlanResponseHeader, &[PlanSample]) -> R,
) -> Result<R, ClientError> {
    let started = Instant::now();
    let mut last_reap = started;
    let mut resends = 0;
    let mut pending = send(port, request)?;
    loop {
        // Whether the connection was gone before this receive: a server that answers and
        // drops the request at once is disconnected by the time its reply can be read, so
        // the reply is looked for once more before the request counts as dropped.
        let was_connected = pending.is_connected();
        match pending.receive() {
            Ok(Some(response)) => {
                if response.user_header().request_id == request_id {
                    return Ok(read(response.user_header(), response.payload()));
                }
                // A stray reply meant for an earlier client of this slot: drop it.
                continue;
            }
            Ok(None) => {}
            Err(e) => return Err(ClientError::Transport(format!("receive: {e:?}"))),
        }
        if !was_connected {
            // Either the server died, or the request was dropped with a dead client's
            // state in this slot: reap for a while, then tell the two apart.
            let reap_until = Instant::now() + SERVER_DEATH_GRACE;
            while Instant::now() < reap_until && pending.number_of_server_connections() > 0 {
                let _ = node.try_cleanup_dead_nodes();
                std::thread::sleep(Duration::from_millis(5));
            }
            if pending.number_of_server_connections() == 0 {
                return Err(ClientError::ServerGone);
            }
            if resends == MAX_RESENDS {
                return Err(ClientError::Transport(format!(
                    "the server dropped the request {MAX_RESENDS} times"
                )));
            }
            resends += 1;
            drop(pending);
            pending = send(port, request)?;
        }
        if last_reap.elapsed() > REAP_EVERY {
            let _ = node.try_cleanup_dead_nodes();
            last_reap = Instant::now();
        }
        let waited = started.elapsed();
        if waited > timeout {
            return Err(ClientError::Timeout(timeout));
        }
        // A fast reply is read within microseconds; past SPIN the wait sleeps, so that a
        // client waiting for a plan does not take a core from the server computing it.
        if waited < SPIN {
            std::thread::yield_now();
        } else {
            std::thread::sleep(NAP);
        }
    }
}

/// How long a waiting client spins for its reply before it sleeps between looks.
const SPIN: Duration = Duration::from_micros(200);
/// How long it sleeps between looks after that (at most this late to read a reply).
const NAP: Duration = Duration::from_micros(50);

fn send<Req: std::fmt::Debug + ZeroCopySend + Copy>(
    port: &Port<Req>,
    request: &Req,
) -> Result<Pending<Req>, ClientError> {
    let request_mut = port
        .loan_uninit()
        .map_err(|e| ClientError::Transport(format!("loan: {e:?}")))?;
    let pending = request_mut
        .write_payload(*request)
        .send()
        .map_err(|e| ClientError::Transport(format!("send: {e:?}")))?;
    if pending.number_of_server_connections() == 0 {
        return Err(ClientError::NoServer);
    }
    Ok(pending)
}
