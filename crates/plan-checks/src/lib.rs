//! No code: this package holds the planner's end-to-end tests (`tests/`), which re-check the
//! planner's plans with the independent `verify` crate. They live here, beside both crates,
//! so that `planner` does not depend on `verify` even for its tests (and `verify` never on
//! `planner`).
