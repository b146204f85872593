//! A walker a level-3 task acts through: a learned activity (or any other gait) that
//! reads the sensors and sets servo targets, one control tick at a time. The trait
//! lets the runs crate's learned walkers into [`crate::GotoEnv`] without this crate
//! depending on the learning one, as [`crate::FallClassifier`] lets a learned fall
//! module into the levels.

use gait_robot::Joints;
use gait_sim::{Sensors, World};

/// Why a walker could not act, in its own words.
pub type WalkerError = Box<dyn std::error::Error + Send + Sync>;

/// A walker: what a level-3 task asks of each activity it acts with. By contract it
/// reads only [`Sensors`] and sets servo targets (the world is passed mutably for
/// that alone).
pub trait Walker: Send {
    /// Its control tick, seconds; a whole number of physics steps.
    fn control_dt_s(&self) -> f64;
    /// The posture it starts from (servo targets), held before it takes over from
    /// another walker; None: StandInit.
    fn start_posture(&self) -> Option<Joints<f64>>;
    /// From now on it reads the inertial unit's yaw less `yaw_rad`, so that started
    /// at that heading it acts as it learned to from its own start.
    fn set_heading_offset(&mut self, yaw_rad: f64);
    /// Called once as it takes over.
    fn start(&mut self, world: &mut World) -> Result<(), WalkerError>;
    /// Called once per control tick with this tick's sensor readings.
    fn tick(&mut self, world: &mut World, sensors: &Sensors) -> Result<(), WalkerError>;
    /// Called with each reading taken between two ticks, every
    /// [`crate::CHECK_EVERY_S`] of a longer tick.
    fn between_ticks(&mut self, world: &mut World, sensors: &Sensors) -> Result<(), WalkerError>;
}
