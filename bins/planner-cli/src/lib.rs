//! The part of `planner-cli` its tests use as a library: the data series behind `plot`
//! (the drawing, and every command, stay in the binary).

pub mod figures;
