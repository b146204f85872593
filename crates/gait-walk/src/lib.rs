//! # gait-walk: a LIPM + ZMP preview-control walk for the NAO
//!
//! (overview written below)

#![deny(unsafe_code)]

pub mod frame;
pub mod kinematics;
pub mod pendulum;
pub mod preview;
