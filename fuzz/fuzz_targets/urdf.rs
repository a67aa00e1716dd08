//! Fuzz target: see `urdf` in fuzz/cases.rs.
#![no_main]
#[path = "../cases.rs"]
mod cases;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    cases::urdf(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(".."), data);
});
