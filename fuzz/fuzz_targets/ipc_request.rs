//! The plan service's request decoder: any bytes a peer writes into the request's shared
//! memory are checked (version, lengths, flags, UTF-8, scenario, overrides) into a scenario
//! or an error status, never a panic. Planning itself is fuzzed by `scenario_yaml`.
#![no_main]
use libfuzzer_sys::fuzz_target;
use plan_service::request::{request_scenario, scenario_text};
use plan_service::wire::PlanRequest;

fuzz_target!(|data: &[u8]| {
    let req = PlanRequest::from_wire_bytes(data);
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    if let Ok(text) = scenario_text(&req) {
        let _ = request_scenario(&req, text, &root);
    }
});
