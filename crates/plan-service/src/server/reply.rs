//! Replies and the ports they go out on: a reply is made once and sent to every client
//! waiting for it, each with its own request id.

use std::sync::Arc;

use iceoryx2::prelude::*;

use crate::wire::{PlanRequest, PlanResponseHeader, PlanSample, ReplanRequest, Status};

pub(super) type Active<Req> = iceoryx2::active_request::ActiveRequest<
    ipc::Service,
    Req,
    (),
    [PlanSample],
    PlanResponseHeader,
>;

/// A request waiting for its reply, on the port it came from.
pub(super) enum Port {
    Plan(Active<PlanRequest>),
    Replan(Active<ReplanRequest>),
}

impl Port {
    pub(super) fn is_connected(&self) -> bool {
        match self {
            Port::Plan(a) => a.is_connected(),
            Port::Replan(a) => a.is_connected(),
        }
    }

    pub(super) fn respond(&self, request_id: u64, reply: &Reply) {
        match self {
            Port::Plan(a) => respond(a, request_id, reply),
            Port::Replan(a) => respond(a, request_id, reply),
        }
    }
}

/// A reply that is not specific to one request id (the id is set per client).
#[derive(Clone)]
pub(super) struct Reply {
    pub(super) header: PlanResponseHeader,
    pub(super) samples: Arc<Vec<PlanSample>>,
}

impl Reply {
    pub(super) fn error(status: Status, message: &str) -> Reply {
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

/// Sends the header (with `request_id`) and samples; a client that went away in between is
/// not an error.
pub(super) fn respond<Req: std::fmt::Debug + ZeroCopySend>(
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
