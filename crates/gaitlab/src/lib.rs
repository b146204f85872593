//! # gaitlab: the runs behind the `gaitlab` command
//!
//! The binary parses its command line and calls into this library, which ties the
//! crates together: presets ([`preset`]), run directories ([`rundir`]), the fall
//! module ([`fall`]), and the level-1 pose runs ([`poses`]).

pub mod baseline;
pub mod eval;
pub mod fall;
pub mod poses;
pub mod preset;
pub mod progress;
pub mod rundir;
