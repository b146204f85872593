//! The hello gesture of the paper's figure 3: the right hand raised and waved out, in
//! and out ([`crate::Waves`]), the robot standing in place on both feet. The hand is
//! read by forward kinematics of the arm's encoders (ground truth in the trials).

use gait_robot::RobotModel;

use super::{Activity, ActivityKind, Goals, Measure, ProgressWeights, Reading};
use crate::error::TaskError;

/// The hello gesture: [`crate::HELLO_STROKES`] strokes of the right hand's wave, both
/// feet down and in place, held.
#[derive(Debug)]
pub struct Hello;

/// The hello gesture.
pub const HELLO: Activity = Activity::of(&Hello);

impl ActivityKind for Hello {
    fn name(&self) -> &'static str {
        "hello"
    }

    fn measure(&self) -> Measure {
        Measure::Strokes
    }

    fn goal(&self, _goals: &Goals) -> f64 {
        crate::HELLO_STROKES as f64
    }

    fn progress(&self, goals: &Goals, now: &Reading, _start_height_m: f64) -> (f64, f64) {
        (now.strokes as f64, self.goal(goals))
    }

    fn holds(&self) -> bool {
        true
    }

    fn at_goal(&self, _goals: &Goals, now: &Reading) -> bool {
        now.strokes >= crate::HELLO_STROKES
    }

    fn progress_weight(&self, weights: &ProgressWeights) -> (f32, f64) {
        (weights.per_stroke, 1.0)
    }

    fn reads_hand(&self) -> bool {
        true
    }

    fn check_robot(&self, robot: &RobotModel, field: &str) -> Result<(), TaskError> {
        crate::gesture::needs_hands(robot, field, self.name(), "needs the robot's hands")
    }
}
