//! Errors of the walking engine, with the offending values.

use thiserror::Error;

/// A setting outside what the engine accepts.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SettingsError {
    /// A value outside its allowed range (NaN included).
    #[error("walk setting `{field}` = {value} is outside [{min}, {max}]")]
    OutOfRange {
        /// Field name, as in the TOML.
        field: &'static str,
        /// The value given.
        value: f64,
        /// Lowest allowed value.
        min: f64,
        /// Highest allowed value.
        max: f64,
    },
    /// A time that must be a whole number of another.
    #[error("walk setting `{field}` = {value} s is not a positive multiple of {of} s")]
    NotAMultiple {
        /// Field name, as in the TOML.
        field: &'static str,
        /// The value given, seconds.
        value: f64,
        /// What it must be a multiple of, seconds.
        of: f64,
    },
}

/// What can go wrong building or commanding the engine.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WalkError {
    /// Bad settings.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// The Riccati iteration for the preview gains did not converge.
    #[error("preview gains did not converge (z_c = {z_c} m, dt = {dt} s)")]
    GainsDiverged {
        /// CoM height, metres.
        z_c: f64,
        /// Control tick, seconds.
        dt: f64,
    },
    /// A command the engine cannot carry out now or at all.
    #[error("walk command refused: {reason} (value {value})")]
    BadCommand {
        /// Why.
        reason: &'static str,
        /// The offending value (metres or seconds).
        value: f64,
    },
}
