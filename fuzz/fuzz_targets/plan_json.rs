//! The plan reader `verify` uses: any text is read into a plan or refused, and a plan that
//! reads is verified; neither panics.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(plan) = planner::Plan::from_json(text) {
        let _ = planner::verify::verify(&plan);
    }
});
