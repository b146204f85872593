//! # gait-walk: a LIPM + ZMP preview-control walk for the NAO (and any biped with six-joint legs)
//!
//! The classic walking engine gaitlab compares its learned walk with, standing in for
//! NAOqi's built-in walk (which is itself a linear-inverted-pendulum walk solved by
//! preview control). Pure math: no physics engine, no neural network.
//!
//! One control tick of [`WalkEngine::tick`]:
//!
//! 1. the [`footstep`] plan gives the ZMP reference for now and the next
//!    `preview_horizon_s` seconds, and where both feet are (the [`swing`] foot
//!    rising to `step_height_m`);
//! 2. the [`preview`] controller drives the CoM of the [`pendulum`] (cart-table)
//!    model one tick so that its ZMP tracks the reference;
//! 3. the torso is placed at the CoM minus a constant offset, at the walking height;
//! 4. the [`kinematics`] solve both legs (the NAO: one shared HipYawPitch; a robot
//!    with a hip yaw motor per leg: each its own), the optional
//!    [`stabilizer`] corrects from measured values, targets are clamped to the ranges.
//!
//! ```
//! use gait_walk::{Phase, WalkCommand, WalkEngine, WalkSettings};
//! let robot = gait_robot::RobotModel::load(concat!(
//!     env!("CARGO_MANIFEST_DIR"), "/../../robots/nao/nao.toml")).unwrap();
//! let mut walk = WalkEngine::new(WalkSettings::normal(), &robot).unwrap();
//! walk.command(WalkCommand::Distance(0.08)).unwrap();
//! let mut ticks = 0;
//! while walk.phase() != Phase::Stopped {
//!     let out = walk.tick(None); // send out.joints to the servos, wait dt
//!     ticks += 1;
//! }
//! // 0.1 s transition, 0.1 s start, 3 steps of 0.4 s, 0.6 s end, ticks of 0.01 s
//! // (give or take the last tick: the plan's end is a sum of floats).
//! assert!((ticks as i64 - (10 + 10 + 120 + 60 + 1)).abs() <= 1, "{ticks}");
//! ```
//!
//! ## References
//!
//! - S. Kajita, F. Kanehiro, K. Kaneko, K. Fujiwara, K. Harada, K. Yokoi,
//!   H. Hirukawa, "Biped walking pattern generation by using preview control of
//!   zero-moment point", ICRA 2003: the cart-table model and the preview controller.
//! - S. Kajita, K. Tani, "Study of dynamic biped locomotion on rugged terrain:
//!   derivation and application of the linear inverted pendulum mode", ICRA 1991, and
//!   "Experimental study of biped dynamic walking in the linear inverted pendulum
//!   mode", ICRA 1995: the LIPM NAOqi's walk is built on.
//! - T. Katayama, T. Ohki, T. Inoue, T. Kato, "Design of an optimal controller for a
//!   discrete-time system subject to previewable demand", Int. J. Control 1985: the
//!   servo form of the preview controller.
//! - P.-B. Wieber, "Trajectory free linear model predictive control for stable
//!   walking in the presence of strong perturbations", Humanoids 2006: the QP form of
//!   preview control NAOqi uses; we use Kajita's LQ form instead.
//! - C. Graf, A. Härtl, T. Röfer, T. Laue, "A robust closed-loop gait for the Standard
//!   Platform League humanoid", Humanoids workshop 2009: the NAO leg IK with the
//!   45°-tilted HipYawPitch.
//! - S. Caron's `lipm_walking_controller`: the split into pendulum, plan, preview,
//!   swing foot and stabiliser.
//!
//! ## Limitations
//!
//! - The CoM is the torso origin plus a constant offset (measured at StandInit); the
//!   legs' own motion moves the real CoM, which the plan ignores.
//! - The pendulum height is constant and the torso upright; no torso sway
//!   (NAOqi's `TorsoWx`/`TorsoWy` = 0 defaults).
//! - `normal` and `fast` walk straight; a walk by velocity ([`path`],
//!   [`FootstepPlan::omni`]) turns and steps sideways. With one HipYawPitch for both
//!   legs, turned feet at different positions get a small foot-yaw error (reported;
//!   below 3° for feet within ±0.175 rad of the torso).
//! - Kajita's LQ preview, not Wieber's constrained QP: the ZMP is not kept inside the
//!   support polygon by constraint, only by tracking (error below 5 mm in the model).
//! - The step period (0.4 s) is our choice: NAOqi's absolute step frequency was not
//!   found. The stabiliser is untuned and off by default.
//! - Open loop by default. A walk by velocity can steer its path by the inertial
//!   unit's heading and balance on the gyro ([`FeedbackSettings`]) and be stopped at
//!   its next step. With [`TouchdownSettings`] its steps are timed by the FSRs and
//!   the feet stand on the ground the legs measure ([`touchdown`]); no shipped mode
//!   turns that on (docs/baseline.md says why). Nothing re-plans the feet from where
//!   they actually landed: with the servos' lag they land short of the plan.

#![deny(unsafe_code)]

pub mod engine;
pub mod error;
pub mod footstep;
pub mod frame;
pub mod kinematics;
pub mod path;
pub mod pendulum;
pub mod preview;
pub mod settings;
pub mod stabilizer;
pub mod swing;
pub mod touchdown;

pub use engine::{Phase, WalkCommand, WalkEngine, WalkTick};
pub use error::{SettingsError, WalkError};
pub use footstep::FootstepPlan;
pub use path::Velocity;
pub use settings::{FeedbackSettings, StabilizerSettings, TouchdownSettings, WalkSettings};
pub use stabilizer::{FootPressure, Measured};
pub use swing::SwingProfile;
