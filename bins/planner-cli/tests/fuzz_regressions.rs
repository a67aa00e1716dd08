//! Every input kept in fuzz/regressions/<target>/ (inputs the fuzzers once crashed, hung on
//! or found slow) and every fuzz seed runs through its target's code in the normal suite.
#[path = "../../../fuzz/cases.rs"]
mod cases;
mod common;

type Case = fn(&std::path::Path, &[u8]);

#[test]
fn fuzz_regressions_and_seeds_run_clean() {
    let root = common::root();
    let targets: [(&str, Case); 5] = [
        ("scenario_yaml", cases::scenario_yaml),
        ("urdf", cases::urdf),
        ("ipc_request", cases::ipc_request),
        ("plan_json", cases::plan_json),
        ("replan_request", cases::replan_request),
    ];
    for (name, case) in targets {
        let mut ran = 0;
        for dir in ["regressions", "seeds"] {
            let Ok(entries) = std::fs::read_dir(root.join("fuzz").join(dir).join(name)) else {
                continue;
            };
            for entry in entries.flatten() {
                let data = std::fs::read(entry.path()).unwrap();
                // Printed first: a panic fails the test with this line in its output.
                println!("{dir}/{name}/{}", entry.file_name().to_string_lossy());
                case(&root, &data);
                ran += 1;
            }
        }
        assert!(ran > 0, "no fuzz inputs for {name} under fuzz/");
    }
}
