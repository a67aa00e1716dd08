//! A validated scenario and the ways to make one: from a spec built in code, from text, or
//! from a file, with or without overrides.

use std::path::Path;
use std::sync::Arc;

use super::check::{err, parse_yaml, ScenarioError};
use super::overrides::Overrides;
use super::spec::ScenarioSpec;
use super::validate::{model_of, problem_of};
use crate::model::Model;
use crate::problem::Problem;

/// A validated scenario file: the robot it names and the task, each planned as its own value
/// (`planner::solve(&sc.model, &sc.problem)`).
pub struct Scenario {
    /// Shared with the trajectories planned from it.
    pub model: Arc<Model>,
    /// The task, validated against `model`.
    pub problem: Problem,
}

impl Scenario {
    /// The scenario `spec` (built in code, or parsed) planned with `robot` (whose files
    /// `spec.robot` names; loaded once by the caller): the slider locked and the disc mounted
    /// as `spec` says, every field checked. `path` names it in errors.
    pub fn from_spec(
        spec: &ScenarioSpec,
        robot: &Model,
        path: &Path,
    ) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let model = model_of(spec, robot, &file)?;
        let problem = problem_of(spec, &model, &file)?;
        Ok(Scenario {
            model: Arc::new(model),
            problem,
        })
    }

    /// [`crate::solve`] of this file's model and problem.
    pub fn solve(&self) -> Result<crate::trajectory::Trajectory, crate::error::PlanError> {
        crate::planner::solve(&self.model, &self.problem)
    }

    /// Reads and validates a scenario file.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        Self::load_with(path, &Overrides::default())
    }

    /// Parses and validates scenario text; `path` names it and anchors relative paths.
    pub fn from_str(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        Self::from_source(text, path, path.parent().unwrap_or(Path::new(".")))
    }

    /// [`Scenario::from_str`] for text that is not a file (an inline request): `path` only
    /// names it (in errors and as the plan's scenario), relative paths resolve against `dir`.
    pub fn from_source(text: &str, path: &Path, dir: &Path) -> Result<Scenario, ScenarioError> {
        Self::from_source_with(text, path, dir, &Overrides::default())
    }

    /// [`Scenario::from_source`] with `overrides` replacing the text's own values before the
    /// one validation, so an override is range-checked exactly as the file's value would be; an
    /// error about an overridden value says so in its field
    /// ([`ScenarioError::is_about_an_override`]).
    pub fn from_source_with(
        text: &str,
        path: &Path,
        dir: &Path,
        overrides: &Overrides,
    ) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let mut spec: ScenarioSpec = parse_yaml(text, &file)?;
        overrides.apply(&mut spec);
        load_spec(&spec, path, dir, &file).map_err(|e| overrides.mark(e))
    }

    /// [`Scenario::load`] with `overrides` (see [`Scenario::from_source_with`]).
    pub fn load_with(path: &Path, overrides: &Overrides) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let text = kinematics::read_text_file(path, kinematics::MAX_MODEL_FILE_BYTES)
            .map_err(|reason| err(&file, "(file)", reason))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_source_with(&text, path, dir, overrides)
    }
}

/// `spec` with the robot it names loaded (relative to `base_dir`).
fn load_spec(
    spec: &ScenarioSpec,
    path: &Path,
    base_dir: &Path,
    file: &str,
) -> Result<Scenario, ScenarioError> {
    let robot =
        Model::load(&base_dir.join(&spec.robot)).map_err(|e| err(file, "robot", e.to_string()))?;
    Scenario::from_spec(spec, &robot, path)
}
