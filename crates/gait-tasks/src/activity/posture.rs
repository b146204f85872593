//! A change of posture in place: sitting down into the NAO's crouch, standing up from
//! it. Its goal is the torso's height above the feet by forward kinematics of the
//! encoders and the inertial unit (ground truth in the trials), reached with both feet
//! down and in place, then held.

use super::{Activity, ActivityKind, Goals, Measure, ProgressWeights, Reading};

/// A posture reached by raising the torso to the standing height (`rises`) or lowering
/// it to the sitting height.
#[derive(Debug)]
pub struct Posture {
    name: &'static str,
    rises: bool,
}

/// Sit down (into the NAO's crouch): the torso lowered to the sitting height above the
/// feet, both feet down and in place, held.
pub const SIT_DOWN: Activity = Activity::of(&Posture {
    name: "sit_down",
    rises: false,
});

/// Stand up from the crouch: the torso raised to the standing height above the feet,
/// both feet down and in place, held.
pub const STAND_UP: Activity = Activity::of(&Posture {
    name: "stand_up",
    rises: true,
});

impl Posture {
    /// +1 when the torso rises to its goal, -1 when it lowers.
    fn sign(&self) -> f64 {
        if self.rises { 1.0 } else { -1.0 }
    }
}

impl ActivityKind for Posture {
    fn name(&self) -> &'static str {
        self.name
    }

    fn measure(&self) -> Measure {
        Measure::Height { rises: self.rises }
    }

    fn goal(&self, goals: &Goals) -> f64 {
        if self.rises {
            goals.stand_height_m
        } else {
            goals.sit_height_m
        }
    }

    /// Metres the torso has risen (lowered) since the start, against the distance from
    /// the start's height to the goal's.
    fn progress(&self, goals: &Goals, now: &Reading, start_height_m: f64) -> (f64, f64) {
        let sign = self.sign();
        (
            sign * (now.torso_height_m - start_height_m),
            sign * (self.goal(goals) - start_height_m),
        )
    }

    fn holds(&self) -> bool {
        true
    }

    fn at_goal(&self, goals: &Goals, now: &Reading) -> bool {
        if self.rises {
            now.torso_height_m >= goals.stand_height_m
        } else {
            now.torso_height_m <= goals.sit_height_m
        }
    }

    /// Per centimetre of the torso's height.
    fn progress_weight(&self, weights: &ProgressWeights) -> (f32, f64) {
        (weights.per_cm, 100.0)
    }

    fn starts_from(&self) -> &'static str {
        if self.rises { "the crouch" } else { "standing" }
    }
}
