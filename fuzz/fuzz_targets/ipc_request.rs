//! Fuzz target: see `ipc_request` in fuzz/cases.rs.
#![no_main]
#[path = "../cases.rs"]
mod cases;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    cases::ipc_request(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(".."), data);
});
