#![allow(dead_code)]
use std::path::{Path, PathBuf};

/// The bundled example scenarios.
pub const EXAMPLES: [&str; 5] = [
    "wall.yaml",
    "ceiling.yaml",
    "ground.yaml",
    "wall-v2.yaml",
    "stress.yaml",
];

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A bundled example's text with its robot path made absolute, edited by `edit`.
pub fn example_text(name: &str, edit: &[(&str, &str)]) -> String {
    let mut t = std::fs::read_to_string(root().join("examples").join(name)).unwrap();
    t = t.replace("../robots/", &format!("{}/robots/", root().display()));
    for (from, to) in edit {
        assert!(t.contains(from), "example {name} has no '{from}'");
        t = t.replace(from, to);
    }
    t
}

pub fn scenario(name: &str, edit: &[(&str, &str)]) -> planner::Scenario {
    let text = example_text(name, edit);
    planner::Scenario::from_str(&text, Path::new(&format!("edited-{name}")))
        .unwrap_or_else(|e| panic!("{e}"))
}

pub fn scenario_err(name: &str, edit: &[(&str, &str)]) -> String {
    let text = example_text(name, edit);
    match planner::Scenario::from_str(&text, Path::new("bad.yaml")) {
        Ok(_) => panic!("scenario with {edit:?} must be refused"),
        Err(e) => e.to_string(),
    }
}
