//! # gait-sim: the physics world
//!
//! The one crate that sees the physics engine (MuJoCo 3.17 through `mujoco-rs`). It
//! builds a [`World`] from a [`gait_robot::RobotModel`], drives the position servos,
//! and reads the robot's own sensors at any control tick:
//!
//! - an encoder per joint of the robot's description (the NAO: 26, 25 degrees of
//!   freedom, `RHipYawPitch` following `LHipYawPitch`),
//! - 8 FSR forces (newtons) and the per-foot ZMP of the paper's eq. 1-2,
//! - the inertial unit (TorsoAngleX/Y, gyro, accelerometer, and the torso yaw),
//! - two sonars measuring the distance to a wall placed ahead of the robot,
//! - and, from those readings alone, [`Odometry`]: how far the robot has walked.
//!
//! The ground is a [`Terrain`] (the file's flat floor, ramps, steps, seeded bumps, a
//! friction of its own), and the torso can be pushed ([`Push`]).
//!
//! Ground truth (torso pose and velocity, centre of mass, the engine's own centres of
//! pressure, the fall rule) is a separate type, [`GroundTruth`], so that a learner
//! cannot read it by accident.
//!
//! The simulator knows nothing of rewards or tasks. Time: a fixed physics step
//! (default 2 ms); a control tick is an integer number of steps, checked by
//! [`SimConfig::steps_per`].
//!
//! ## How the FSRs are simulated
//! Each sole is a box of the real size. After a step, the engine's contact forces on a
//! sole give its total normal force and centre of pressure; that load is split over
//! the four sensor pads bilinearly ([`gait_robot::distribute_to_fsr`]), so the paper's
//! formula returns the engine's centre of pressure while it is inside the sensor
//! rectangle, and saturates at its edge beyond. Each pad then clips at its range
//! (25 N on the NAO).
//!
//! ## Limitations
//! - No self-collision between limbs (the soles do collide with each other).
//! - The sonar is a fan of rays inside its cone that sees only obstacles (geom group
//!   0), not the floor or the robot; the nearest hit is its echo.
//! - Servos are a first-order command filter followed by a PD loop with the data
//!   sheet's torque limits; no motor heating, backlash or current limits.

mod config;
mod error;
mod odometry;
mod randomise;
mod scene;
mod sensors;
mod terrain;
mod world;

pub use config::{FrictionCone, SensorNoise, SimConfig};
pub use error::SimError;
pub use odometry::{Odometry, StancePoint};
pub use scene::{Pose, Shape};
pub use sensors::{GroundTruth, Imu, Sensors};
pub use terrain::{Ground, MIN_START_M, Surface, Terrain};
/// The version of the MuJoCo library loaded at run time (`3.17.0`), where
/// [`World::engine_version`] is the one the bindings were built against.
pub fn mujoco_version() -> &'static str {
    mujoco_rs::mujoco_version()
}

pub use world::{
    Frozen, Push, STANDARD_GRAVITY_M_S2, Snapshot, World, physics_steps, thread_physics_steps,
};
