//! The gait contract: what a finished level is for trials, replays and `view`. The
//! trials that measure a gait are evaluation's ([`crate::eval::trials`]); a level
//! says what its finished run is as a gait ([`crate::runner::level::Level::gait`]).

use gait_sim::{Sensors, StancePoint, World};
use gait_tasks::Activity;

use crate::runner::error::Result;

/// A gait under evaluation. It reads only [`Sensors`] and sets servo targets on the
/// world; by contract it never calls `world.ground_truth()` (the world is passed
/// mutably only so that it can set targets).
pub trait Gait {
    /// A short name for reports (`baseline:normal`).
    fn name(&self) -> String;
    /// Control tick, seconds; a whole number of physics steps.
    fn control_dt_s(&self) -> f64;
    /// Called once at the start of each trial, the robot standing (or perturbed).
    fn start(&mut self, world: &mut World) -> Result<()>;
    /// Called once per control tick with this tick's sensor readings.
    fn tick(&mut self, world: &mut World, sensors: &Sensors) -> Result<()>;
    /// Called with each reading taken between two ticks, every
    /// [`gait_tasks::CHECK_EVERY_S`] of a longer tick, as a training episode's odometry
    /// reads them within an action. Nothing (the default) for a gait that keeps no
    /// odometry.
    fn between_ticks(&mut self, _world: &mut World, _sensors: &Sensors) -> Result<()> {
        Ok(())
    }
    /// The wall distance this gait expects, metres, if it reads the sonars: a learned
    /// walker acts on what its sonars read, so it is tried before the wall it was
    /// trained with. None (the default) for gaits the wall does not affect.
    fn wall_distance_m(&self) -> Option<f64> {
        None
    }
    /// The pose this gait holds, if it holds one: its replay draws the target region.
    fn pose_target(&self) -> Option<gait_tasks::PoseTarget> {
        None
    }
    /// The activity this gait was learned for, if not walking forward: its trials
    /// measure that activity's goal ([`ActivityGoal::apply`]). None (the default).
    fn activity(&self) -> Option<ActivityGoal> {
        None
    }
    /// The velocity command this gait follows (forward m/s, leftward m/s, turning
    /// left rad/s), if it follows one (a command walker): its trials then measure
    /// the velocity achieved ([`crate::eval::trials::TrialVelocity`]). None (the default).
    fn command(&self) -> Option<[f64; 3]> {
        None
    }
    /// The posture this gait's trials start from (servo targets; standing up starts
    /// crouched), reached from StandInit as a training episode's start pose is
    /// ([`gait_tasks::StartCache::start`]). None (the default): StandInit.
    fn start_posture(&self) -> Option<gait_robot::Joints<f64>> {
        None
    }
    /// The ids of the library poses this gait has commanded since its trial's start,
    /// in order, if it chooses among a library's poses (a learned walker). None (the
    /// default) for the others.
    fn poses_commanded(&self) -> Option<&[u8]> {
        None
    }
}

/// What an activity's trials measure: its kind, the distance of a walk, the angle and
/// the drift limit of a turn, the heights and the hold of a posture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActivityGoal {
    /// The activity.
    pub activity: Activity,
    /// A walk's distance, metres.
    pub goal_distance_m: f64,
    /// A turn's angle, degrees.
    pub goal_turn_deg: f64,
    /// A turn's (and a posture's) drift limit, metres.
    pub drift_limit_m: f64,
    /// How far a walk's feet may stray from its line, metres (None: no limit).
    pub off_course_limit_m: Option<f64>,
    /// The odometry the activity reads.
    pub odometry: StancePoint,
    /// The torso height sitting down must get under, metres.
    pub sit_height_m: f64,
    /// The torso height standing up must reach, metres.
    pub stand_height_m: f64,
    /// How long a posture must hold, seconds.
    pub hold_s: f64,
}

impl ActivityGoal {
    /// The goals its activity reads.
    pub fn goals(&self) -> gait_tasks::activity::Goals {
        gait_tasks::activity::Goals {
            distance_m: self.goal_distance_m,
            turn_deg: self.goal_turn_deg,
            sit_height_m: self.sit_height_m,
            stand_height_m: self.stand_height_m,
        }
    }

    /// The goal of a level-2 task.
    pub fn of(task: &gait_tasks::WalkTaskConfig) -> ActivityGoal {
        ActivityGoal {
            activity: task.activity,
            goal_distance_m: task.goal_distance_m,
            goal_turn_deg: task.goal_turn_deg,
            drift_limit_m: task.drift_limit_m,
            off_course_limit_m: task.off_course_limit_m,
            odometry: task.odometry,
            sit_height_m: task.sit_height_m,
            stand_height_m: task.stand_height_m,
            hold_s: task.goal_hold_s,
        }
    }
}
