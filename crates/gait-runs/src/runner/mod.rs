//! The runner, the lowest layer: the levels' loop ([`level`]) and the gait contract
//! a finished level hands over ([`gait`]), run directories ([`rundir`]) and a level
//! run's one prologue ([`prologue`]), the presets' core ([`preset`]), the data folder
//! and the one robot loader ([`data`]), the fall module and the runs' fall detection
//! ([`fall`]), what every run writes beside its results (learning curves,
//! [`curves`]; pictures, [`picture`]), progress and the one error type. It imports no
//! other layer.

pub mod curves;
pub mod data;
pub mod error;
pub mod fall;
pub mod gait;
pub mod level;
pub mod picture;
pub mod preset;
pub mod progress;
pub mod prologue;
pub mod rundir;
