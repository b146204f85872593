//! A turn in place: its goal an angle of the inertial unit's yaw, its feet kept within
//! the drift limit of where they stood.

use super::{Activity, ActivityKind, Goals, Measure, ProgressWeights, Reading};

/// A turn in place, `sign` +1 to the left (counter-clockwise seen from above: the yaw
/// grows), -1 to the right.
#[derive(Debug)]
pub struct Turn {
    name: &'static str,
    mirror: &'static str,
    sign: f64,
}

/// Turn left in place: the goal angle of the inertial unit's yaw, the feet within the
/// drift limit of where they stood.
pub const TURN_LEFT: Activity = Activity::of(&Turn {
    name: "turn_left",
    mirror: "turn_right",
    sign: 1.0,
});

/// Turn right in place.
pub const TURN_RIGHT: Activity = Activity::of(&Turn {
    name: "turn_right",
    mirror: "turn_left",
    sign: -1.0,
});

impl ActivityKind for Turn {
    fn name(&self) -> &'static str {
        self.name
    }

    fn mirror(&self) -> &'static str {
        self.mirror
    }

    /// A turn moves the robot's heading, which a level-3 task steers by.
    fn moves(&self) -> bool {
        true
    }

    fn turns(&self) -> bool {
        true
    }

    fn measure(&self) -> Measure {
        Measure::Angle
    }

    fn goal(&self, goals: &Goals) -> f64 {
        goals.turn_deg
    }

    fn progress(&self, goals: &Goals, now: &Reading, _start_height_m: f64) -> (f64, f64) {
        (self.sign * now.turned_deg, goals.turn_deg)
    }

    fn progress_weight(&self, weights: &ProgressWeights) -> (f32, f64) {
        (weights.per_deg, 1.0)
    }
}
