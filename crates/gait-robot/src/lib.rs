//! # gait-robot: the robot as data
//!
//! A robot is two files: an MJCF model (the standard MuJoCo format, holding bodies,
//! joints, actuators and sensor sites) and a small TOML (the controlled joints of the
//! paper's Table 1, the `StandInit` posture, and the sensor settings MJCF cannot hold).
//! [`RobotModel::load`] reads both and checks them against each other.
//!
//! This crate knows nothing of physics or learning. It gives the domain's words:
//! the robot's joint table ([`JointTable`], read from its description) with [`JointId`]
//! handles and [`Joints<T>`] indexed by them, the legs by role ([`LegJoints`],
//! [`LegGeometry`]), the foot sensor layout
//! ([`FsrLayout`]) and the paper's ZMP formula ([`zmp_from_fsr`], eq. 1 and 2 of
//! Calvo et al., "Learning an Efficient Gait Cycle of a Biped Robot Based on
//! Reinforcement Learning and Artificial Neural Networks", Appl. Sci. 2019).
//!
//! Units: SI and radians inside; degrees only in the TOML fields named `_deg`.
//! Frames: x forward, y left, z up (NAOqi's Torso frame).

mod error;
mod joint;
mod mjcf;
mod model;
mod zmp;

pub use error::RobotError;
pub use joint::{JointId, JointTable, Joints, MAX_JOINTS, Side};
pub use mjcf::{MjcfJoint, MjcfSummary};
pub use model::{
    ControlledJoint, HipYawAxis, ImuSpec, LegGeometry, LegJoints, Mirror, RobotModel, SonarSpec,
    WalkBody,
};
pub use zmp::{FsrLayout, FsrReading, distribute_to_fsr, zmp_from_fsr};
