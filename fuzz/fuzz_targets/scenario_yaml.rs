//! Scenario YAML: parsing and validation never panic; a scenario that validates is planned
//! (with Δs of at least 5 mm, to keep each run short), and planning never panics either.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // Anchored in examples/ so that the bundled `robot: ../robots/v1.yaml` resolves.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/fuzz.yaml");
    if let Ok(mut sc) = planner::Scenario::from_str(text, &path) {
        sc.limits.segment_m = sc.limits.segment_m.max(0.005);
        let _ = planner::plan(&sc);
    }
});
