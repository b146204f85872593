//! # gait-walk: a LIPM + ZMP preview-control walk for the NAO
//!
//! (overview written below)

#![deny(unsafe_code)]

pub mod error;
pub mod frame;
pub mod kinematics;
pub mod pendulum;
pub mod preview;
pub mod settings;

pub use error::{SettingsError, WalkError};
pub use settings::{StabilizerSettings, WalkSettings};
pub mod engine;
pub mod footstep;
pub mod stabilizer;
pub mod swing;

pub use engine::{Phase, WalkCommand, WalkEngine, WalkTick};
pub use footstep::FootstepPlan;
pub use stabilizer::{FootPressure, Measured};
