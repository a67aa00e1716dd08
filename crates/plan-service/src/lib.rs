//! zmpath's plan service over iceoryx2 shared memory: the wire types ([`wire`]), the server
//! ([`server::serve`]) and a client ([`client::PlanClient`]) that copes with what iceoryx2
//! 0.10 does not do for free (stray responses, dead servers). The contract for other
//! languages is docs/ipc.md.

pub mod client;
mod replan_request;
pub mod request;
pub mod server;
mod store;
pub mod wire;

use iceoryx2::prelude::*;

use wire::{PlanRequest, PlanResponseHeader, PlanSample, ReplanRequest};

/// The request-response service name of plan requests.
pub const SERVICE_NAME: &str = "zmpath/plan/v3";

/// The service of replan requests: the same server, the same replies.
pub const REPLAN_SERVICE_NAME: &str = "zmpath/replan/v3";

/// Service limits, chosen so the shared memory stays small (see docs/ipc.md).
mod limits {
    pub(crate) const MAX_CLIENTS: usize = 16;
    pub(crate) const MAX_SERVERS: usize = 1;
    pub(crate) const MAX_NODES: usize = 20;
    pub(crate) const MAX_ACTIVE_REQUESTS_PER_CLIENT: usize = 1;
    pub(crate) const MAX_RESPONSE_BUFFER_SIZE: usize = 1;
    pub(crate) const MAX_BORROWED_RESPONSES_PER_PENDING_RESPONSE: usize = 1;
    pub(crate) const MAX_LOANED_REQUESTS: usize = 1;
}

/// Why the service could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum ServiceError {
    /// The iceoryx2 configuration of the domain is unusable.
    #[error("iceoryx2 configuration: {0}")]
    Config(String),
    /// The node could not be created.
    #[error("iceoryx2 node: {0}")]
    Node(String),
    /// The service could not be opened or created.
    #[error("iceoryx2 service: {0}")]
    Service(String),
    /// A port (client or server side) could not be created.
    #[error("iceoryx2 port: {0}")]
    Port(String),
    /// The server's plan log failed.
    #[error("plan log: {0}")]
    Log(String),
}

/// A service of requests `Req` answered with the plan reply (header and samples).
pub(crate) type Service<Req> = iceoryx2::service::port_factory::request_response::PortFactory<
    ipc::Service,
    Req,
    (),
    [PlanSample],
    PlanResponseHeader,
>;

/// The plan service both sides open.
pub(crate) type PlanService = Service<PlanRequest>;

/// The replan service both sides open.
pub(crate) type ReplanService = Service<ReplanRequest>;

/// The iceoryx2 configuration of the domain of `prefix` (None: iceoryx2's default `iox2_`).
fn domain_config(prefix: Option<&str>) -> Result<iceoryx2::config::Config, ServiceError> {
    let mut config = iceoryx2::config::Config::default();
    if let Some(p) = prefix {
        config.global.prefix = iceoryx2_bb_system_types::file_name::FileName::new(p.as_bytes())
            .map_err(|e| {
                ServiceError::Config(format!(
                    "prefix '{p}' is not a valid file-name prefix: {e:?}"
                ))
            })?;
    }
    Ok(config)
}

/// A node in the domain of `prefix` (None: iceoryx2's default `iox2_`).
pub(crate) fn open_node(
    prefix: Option<&str>,
    name: &str,
) -> Result<Node<ipc::Service>, ServiceError> {
    let config = domain_config(prefix)?;
    let node_name: NodeName = name
        .try_into()
        .map_err(|e| ServiceError::Node(format!("{e:?}")))?;
    NodeBuilder::new()
        .name(&node_name)
        .config(&config)
        .create::<ipc::Service>()
        .map_err(|e| ServiceError::Node(format!("{e:?}")))
}

/// Removes the resources of the dead nodes of the domain of `prefix` — processes killed
/// without cleaning up (their node, port and connection files under /dev/shm and
/// /tmp/iceoryx2) — with iceoryx2's `Node::list` and `DeadNodeView::try_remove_stale_resources`,
/// needing no node of its own; returns how many were removed. The server does this at
/// start-up; a test does it after SIGKILLing a server that nobody restarts.
pub fn reap_dead_nodes(prefix: Option<&str>) -> Result<u64, ServiceError> {
    let config = domain_config(prefix)?;
    let mut removed = 0;
    Node::<ipc::Service>::list(&config, |state| {
        if let NodeState::Dead(dead) = state {
            if dead.try_remove_stale_resources().is_ok() {
                removed += 1;
            }
        }
        CallbackProgression::Continue
    })
    .map_err(|e| ServiceError::Node(format!("listing the nodes: {e:?}")))?;
    Ok(removed)
}

/// The same while serving, through the server's node (iceoryx2 also does it whenever a node
/// is created or a service opened, not otherwise); returns how many.
pub(crate) fn reap_dead_nodes_of(node: &Node<ipc::Service>) -> u64 {
    node.try_cleanup_dead_nodes().cleanups
}

/// Opens (or creates) the plan service with its limits.
pub(crate) fn open_service(node: &Node<ipc::Service>) -> Result<PlanService, ServiceError> {
    open(node, SERVICE_NAME)
}

/// Opens (or creates) the replan service, with the same limits.
pub(crate) fn open_replan_service(
    node: &Node<ipc::Service>,
) -> Result<ReplanService, ServiceError> {
    open(node, REPLAN_SERVICE_NAME)
}

fn open<Req: std::fmt::Debug + ZeroCopySend>(
    node: &Node<ipc::Service>,
    service_name: &str,
) -> Result<Service<Req>, ServiceError> {
    let name: ServiceName = service_name
        .try_into()
        .map_err(|e| ServiceError::Service(format!("'{service_name}': {e:?}")))?;
    node.service_builder(&name)
        .request_response::<Req, [PlanSample]>()
        .response_user_header::<PlanResponseHeader>()
        .max_clients(limits::MAX_CLIENTS)
        .max_servers(limits::MAX_SERVERS)
        .max_nodes(limits::MAX_NODES)
        .max_active_requests_per_client(limits::MAX_ACTIVE_REQUESTS_PER_CLIENT)
        .max_response_buffer_size(limits::MAX_RESPONSE_BUFFER_SIZE)
        .max_borrowed_responses_per_pending_response(
            limits::MAX_BORROWED_RESPONSES_PER_PENDING_RESPONSE,
        )
        .max_loaned_requests(limits::MAX_LOANED_REQUESTS)
        .enable_fire_and_forget_requests(false)
        .open_or_create()
        .map_err(|e| ServiceError::Service(format!("'{service_name}': {e:?}")))
}
