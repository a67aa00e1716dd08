//! Fuzz target: see `scenario_yaml` in fuzz/cases.rs.
#![no_main]
#[path = "../cases.rs"]
mod cases;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    cases::scenario_yaml(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(".."), data);
});
