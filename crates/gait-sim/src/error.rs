//! Errors of the physics world.

use std::path::PathBuf;

/// What can go wrong when a world is built or stepped.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The engine refused the model file.
    #[error("MuJoCo cannot load {path}: {message}")]
    Load {
        /// The MJCF file.
        path: PathBuf,
        /// The engine's message (it names the element and line).
        message: String,
    },
    /// The model lacks an element the robot description names.
    #[error("{path}: no {kind} named `{name}` in the compiled model")]
    Missing {
        /// The MJCF file.
        path: PathBuf,
        /// `joint`, `site`, `body`, `geom`, `actuator` or `sensor`.
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// A configuration value is impossible.
    #[error("invalid simulation setting {field} = {value}: {reason}")]
    Config {
        /// The field, for example `timestep_s`.
        field: &'static str,
        /// The value.
        value: String,
        /// Why.
        reason: String,
    },
    /// A joint target outside the joint's range was given to a checked setter.
    #[error(
        "target {joint} = {value_deg:.3} deg is outside its range [{lower_deg:.3}, {upper_deg:.3}] deg"
    )]
    TargetOutOfRange {
        /// The joint.
        joint: String,
        /// The target, degrees.
        value_deg: f64,
        /// Lower limit, degrees.
        lower_deg: f64,
        /// Upper limit, degrees.
        upper_deg: f64,
    },
    /// The simulation became numerically unstable.
    #[error("simulation diverged at t = {time_s:.4} s: {reason}")]
    Diverged {
        /// Simulated time, seconds.
        time_s: f64,
        /// What was seen.
        reason: String,
    },
}

impl SimError {
    /// A refused [`SimError::Config`] as an `Err`: `field = value` and why.
    pub(crate) fn config<T>(field: &'static str, value: f64, reason: &str) -> Result<T, SimError> {
        Err(SimError::Config {
            field,
            value: value.to_string(),
            reason: reason.to_owned(),
        })
    }
}
