//! The scene file: TOML, SI units, documented key by key in
//! `docs/scene-format.md`. [`Scene::parse`] reads and type-checks it
//! (unknown keys are refused by name); [`Scene::build`] validates every value
//! and assembles a [`crate::engine::Simulation`].

mod budget;
mod build;
mod periodic;
mod spec;
mod strict;
mod validate;

pub use budget::{BuildOptions, Limits};
pub use build::{Built, OutputPlan, PairSelection, ParticleSelection};
pub use spec::*;

use crate::error::SceneError;

/// The scene bondlab runs when none is given: a small bonded column of
/// Ding & Zhang bonds pulled apart until it fails.
pub const DEFAULT_SCENE: &str = include_str!("../../fixtures/default.toml");

impl Scene {
    /// Parses a scene from TOML text. Syntax errors, wrong types and unknown
    /// keys are reported with their line and the key's name.
    pub fn parse(text: &str) -> Result<Scene, SceneError> {
        toml::from_str(text).map_err(|e| strict::explain(e.to_string().trim_end().to_string(), text))
    }

    /// Reads and parses a scene file.
    pub fn read(path: &std::path::Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| SceneError::new("", format!("cannot read {}: {e}", path.display())))?;
        Self::parse(&text)
    }
}
