//! Errors a user can cause: bad scenes and failed runs. Every message names
//! the field (or the particle, or the step) and the reason.

use std::fmt;

/// A problem with a scene file, located by the path of the offending field
/// (for example `bond_law[0].beta_n`).
#[derive(Debug, Clone, PartialEq)]
pub struct SceneError {
    /// Dotted path of the field in the scene, `""` for the file as a whole.
    pub field: String,
    /// Why the value is refused.
    pub reason: String,
}

impl SceneError {
    /// An error about `field` for `reason`.
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.field.is_empty() {
            write!(f, "scene error: {}", self.reason)
        } else {
            write!(f, "scene error in `{}`: {}", self.field, self.reason)
        }
    }
}

impl std::error::Error for SceneError {}

/// Why a run stopped before its end.
#[derive(Debug)]
pub enum RunError {
    /// The scene was refused before anything ran.
    Scene(SceneError),
    /// A particle's state became NaN or infinite.
    NonFinite {
        /// Step at which it was detected.
        step: u64,
        /// Index of the first offending particle.
        particle: usize,
        /// Which quantity.
        quantity: &'static str,
    },
    /// Writing results failed.
    Io(std::io::Error),
    /// A periodic edge became shorter than twice the longest pair reach.
    CellTooShort {
        /// Step at which it was detected.
        step: u64,
        /// The axis (0, 1, 2 for x, y, z).
        axis: usize,
        /// Its length, m.
        length: f64,
        /// The shortest allowed, m.
        minimum: f64,
    },
    /// The output directory could not be prepared: nothing was written.
    Setup(String),
    /// A per-step check found the state unstable before the step was
    /// written (see `crate::stability`).
    Unstable {
        /// Step at which it was found.
        step: u64,
        /// The check that fired.
        check: &'static str,
        /// The particle or pair, as text ("particle 3", "pair (3, 7)").
        culprit: String,
        /// The value and the bound it crossed.
        detail: String,
    },
    /// The run was stopped by SIGINT or SIGTERM after a whole recorded step.
    Interrupted {
        /// Last step done.
        step: u64,
    },
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Scene(e) => e.fmt(f),
            RunError::NonFinite {
                step,
                particle,
                quantity,
            } => write!(
                f,
                "particle {particle}: {quantity} became NaN or infinite at step {step} \
                 (the time step is probably too large, or a stiffness is unrealistic)"
            ),
            RunError::Io(e) => write!(f, "could not write results: {e}"),
            RunError::CellTooShort {
                step,
                axis,
                length,
                minimum,
            } => write!(
                f,
                "periodic cell: the {} edge is {length:e} m at step {step}, shorter than {minimum:e} m \
                 (twice the longest pair reach), so a pair no longer has one nearest image",
                ["x", "y", "z"][*axis]
            ),
            RunError::Setup(e) => e.fmt(f),
            RunError::Unstable {
                step,
                check,
                culprit,
                detail,
            } => write!(
                f,
                "unstable at step {step}: {culprit}: {check} ({detail}); the step was not written \
                 (the time step is probably too large for the stiffnesses)"
            ),
            RunError::Interrupted { step } => write!(f, "interrupted by a signal after step {step}"),
        }
    }
}

impl std::error::Error for RunError {}

impl From<SceneError> for RunError {
    fn from(e: SceneError) -> Self {
        RunError::Scene(e)
    }
}

impl From<std::io::Error> for RunError {
    fn from(e: std::io::Error) -> Self {
        RunError::Io(e)
    }
}

impl From<csv::Error> for RunError {
    fn from(e: csv::Error) -> Self {
        RunError::Io(std::io::Error::other(e))
    }
}
