//! A walk in a direction: forward (the paper's activity), backward, a side step to the
//! left or the right. Its goal is a distance covered in its direction, by the sonars
//! (walking forward, as the paper measures it) or by odometry of the feet; it deviates
//! by its yaw or by straying from its line.

use super::{Activity, ActivityKind, Goals, Measure, ProgressWeights, Reading};

/// A walk along `direction`, a unit vector `[forward, left]` of the start's axes.
#[derive(Debug)]
pub struct Walk {
    name: &'static str,
    mirror: &'static str,
    direction: [f64; 2],
}

/// Walk forward, the paper's activity: the goal distance along the start's heading.
pub const WALK_FORWARD: Activity = Activity::of(&Walk {
    name: "walk_forward",
    mirror: "walk_forward",
    direction: [1.0, 0.0],
});

/// Walk backward: the goal distance against the start's heading.
pub const WALK_BACKWARD: Activity = Activity::of(&Walk {
    name: "walk_backward",
    mirror: "walk_backward",
    direction: [-1.0, 0.0],
});

/// Step sideways to the left: the goal distance to the start's left.
pub const SIDE_LEFT: Activity = Activity::of(&Walk {
    name: "side_left",
    mirror: "side_right",
    direction: [0.0, 1.0],
});

/// Step sideways to the right.
pub const SIDE_RIGHT: Activity = Activity::of(&Walk {
    name: "side_right",
    mirror: "side_left",
    direction: [0.0, -1.0],
});

impl ActivityKind for Walk {
    fn name(&self) -> &'static str {
        self.name
    }

    fn mirror(&self) -> &'static str {
        self.mirror
    }

    fn direction(&self) -> Option<[f64; 2]> {
        Some(self.direction)
    }

    fn measure(&self) -> Measure {
        Measure::Distance
    }

    fn goal(&self, goals: &Goals) -> f64 {
        goals.distance_m
    }

    /// The distance is the walk environment's (or the trial's) reading along the
    /// direction already.
    fn progress(&self, goals: &Goals, now: &Reading, _start_height_m: f64) -> (f64, f64) {
        (now.distance_m, goals.distance_m)
    }

    fn progress_weight(&self, weights: &ProgressWeights) -> (f32, f64) {
        (weights.per_cm, 100.0)
    }

    /// Only walking forward: the sonars see a wall ahead, and the paper reads them.
    fn may_use_sonars(&self) -> bool {
        self.direction == [1.0, 0.0]
    }
}
