//! Fuzz target: see `plan_json` in fuzz/cases.rs.
#![no_main]
#[path = "../cases.rs"]
mod cases;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    cases::plan_json(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(".."), data);
});
