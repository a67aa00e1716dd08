//! Fuzz target: see `replan_request` in fuzz/cases.rs.
#![no_main]
#[path = "../cases.rs"]
mod cases;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    cases::replan_request(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(".."), data);
});
