//! Level-2 activities beyond walking forward (the paper's future work: "walking
//! backward, turning"), each with its goal in what the robot senses.
//!
//! A walk in a direction reads its progress from odometry of the feet
//! ([`gait_sim::Odometry::feet_moved_m`]: the stance foot the force sensors name,
//! forward kinematics of the encoders and the inertial unit, chained from step to
//! step); a turn in place reads the inertial unit's yaw, and how far the feet drifted
//! over the floor from the same odometry ([`gait_sim::Odometry::feet_drift_m`]). No
//! ground truth enters either.

use serde::{Deserialize, Serialize};

/// What a level-2 episode asks of the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activity {
    /// Walk forward (the paper's activity): the goal distance along the start's
    /// heading.
    #[default]
    WalkForward,
    /// Walk backward: the goal distance against the start's heading.
    WalkBackward,
    /// Step sideways to the left: the goal distance to the start's left.
    SideLeft,
    /// Step sideways to the right.
    SideRight,
    /// Turn left (counter-clockwise seen from above) in place: the goal angle of the
    /// inertial unit's yaw, the feet within the drift limit of where they stood.
    TurnLeft,
    /// Turn right in place.
    TurnRight,
    /// Sit down (into the NAO's crouch): the torso lowered to the sitting height
    /// above the feet, both feet down and in place, held.
    SitDown,
    /// Stand up from the crouch: the torso raised to the standing height above the
    /// feet, both feet down and in place, held.
    StandUp,
    /// The hello gesture of the paper's figure 3: the right hand raised and waved
    /// out, in and out ([`crate::Waves`]), the robot standing in place on both feet.
    Hello,
}

impl Activity {
    /// Every activity, in the order of the docs.
    pub const ALL: [Activity; 9] = [
        Activity::WalkForward,
        Activity::WalkBackward,
        Activity::SideLeft,
        Activity::SideRight,
        Activity::TurnLeft,
        Activity::TurnRight,
        Activity::SitDown,
        Activity::StandUp,
        Activity::Hello,
    ];

    /// The activities that move the robot over the floor (the walks and the turns):
    /// what a level-3 task such as `goto` acts with.
    pub const MOVES: [Activity; 6] = [
        Activity::WalkForward,
        Activity::WalkBackward,
        Activity::SideLeft,
        Activity::SideRight,
        Activity::TurnLeft,
        Activity::TurnRight,
    ];

    /// Its name in presets and on the command line (`turn_left`).
    ///
    /// ```
    /// use gait_tasks::Activity;
    /// assert_eq!(Activity::TurnLeft.name(), "turn_left");
    /// assert_eq!(Activity::parse("walk_backward"), Some(Activity::WalkBackward));
    /// assert_eq!(Activity::parse("moonwalk"), None);
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Activity::WalkForward => "walk_forward",
            Activity::WalkBackward => "walk_backward",
            Activity::SideLeft => "side_left",
            Activity::SideRight => "side_right",
            Activity::TurnLeft => "turn_left",
            Activity::TurnRight => "turn_right",
            Activity::SitDown => "sit_down",
            Activity::StandUp => "stand_up",
            Activity::Hello => "hello",
        }
    }

    /// The activity named `name`, if there is one.
    pub fn parse(name: &str) -> Option<Activity> {
        Activity::ALL.into_iter().find(|a| a.name() == name)
    }

    /// Every name, for an error that lists them.
    pub fn names() -> String {
        Activity::ALL.map(Activity::name).join(", ")
    }

    /// The way a walk goes, a unit vector `[forward, left]` along the start's axes;
    /// None for a turn.
    ///
    /// ```
    /// use gait_tasks::Activity;
    /// assert_eq!(Activity::SideRight.direction(), Some([0.0, -1.0]));
    /// assert_eq!(Activity::TurnRight.direction(), None);
    /// ```
    pub fn direction(self) -> Option<[f64; 2]> {
        match self {
            Activity::WalkForward => Some([1.0, 0.0]),
            Activity::WalkBackward => Some([-1.0, 0.0]),
            Activity::SideLeft => Some([0.0, 1.0]),
            Activity::SideRight => Some([0.0, -1.0]),
            _ => None,
        }
    }

    /// What this activity is in the robot's mirror image: a left turn or side step
    /// is a right one, the rest are themselves.
    ///
    /// ```
    /// use gait_tasks::Activity;
    /// assert_eq!(Activity::TurnLeft.mirrored(), Activity::TurnRight);
    /// assert_eq!(Activity::SideRight.mirrored(), Activity::SideLeft);
    /// assert_eq!(Activity::WalkBackward.mirrored(), Activity::WalkBackward);
    /// ```
    pub fn mirrored(self) -> Activity {
        match self {
            Activity::TurnLeft => Activity::TurnRight,
            Activity::TurnRight => Activity::TurnLeft,
            Activity::SideLeft => Activity::SideRight,
            Activity::SideRight => Activity::SideLeft,
            a => a,
        }
    }

    /// +1 for a left turn (the yaw grows), -1 for a right one; None for a walk.
    pub fn turn_sign(self) -> Option<f64> {
        match self {
            Activity::TurnLeft => Some(1.0),
            Activity::TurnRight => Some(-1.0),
            _ => None,
        }
    }

    /// Whether it is a turn in place.
    pub fn is_turn(self) -> bool {
        self.turn_sign().is_some()
    }

    /// -1 for sitting down (the torso lowers), +1 for standing up; None for a walk
    /// or a turn.
    ///
    /// ```
    /// use gait_tasks::Activity;
    /// assert_eq!(Activity::SitDown.rise_sign(), Some(-1.0));
    /// assert!(Activity::StandUp.is_posture() && !Activity::TurnLeft.is_posture());
    /// assert_eq!(Activity::StandUp.direction(), None);
    /// ```
    pub fn rise_sign(self) -> Option<f64> {
        match self {
            Activity::SitDown => Some(-1.0),
            Activity::StandUp => Some(1.0),
            _ => None,
        }
    }

    /// Whether it changes the posture in place (sitting down, standing up).
    pub fn is_posture(self) -> bool {
        self.rise_sign().is_some()
    }

    /// Whether it is a gesture (the hello gesture).
    pub fn is_gesture(self) -> bool {
        self == Activity::Hello
    }

    /// Whether it stays in place, so that a foot's drift over the floor ends it (a
    /// turn, a posture, a gesture); a walk's deviation is its yaw and its line.
    pub fn in_place(self) -> bool {
        self.direction().is_none()
    }

    /// How far a displacement `[forward, left]` (metres) goes in this walk's
    /// direction, metres; for walking forward exactly the forward part (in place: the
    /// forward part too).
    ///
    /// ```
    /// use gait_tasks::Activity;
    /// assert_eq!(Activity::WalkBackward.along([-0.3, 0.1]), 0.3);
    /// assert_eq!(Activity::SideLeft.along([-0.3, 0.1]), 0.1);
    /// assert_eq!(Activity::WalkForward.along([0.25, 7.0]), 0.25);
    /// ```
    pub fn along(self, moved: [f64; 2]) -> f64 {
        match self.direction() {
            // A walk along x reads x alone, bit for bit what the paper's forward
            // distance was before activities.
            Some([x, 0.0]) => x * moved[0],
            Some([x, y]) => x * moved[0] + y * moved[1],
            None => moved[0],
        }
    }
}

impl Activity {
    /// How far a displacement `[forward, left]` (metres) strays from this walk's line,
    /// metres, to the left of its direction positive; None in place.
    ///
    /// ```
    /// use gait_tasks::Activity;
    /// assert_eq!(Activity::WalkForward.across([2.0, 0.3]), Some(0.3));
    /// assert_eq!(Activity::WalkBackward.across([-1.0, 0.3]), Some(-0.3));
    /// assert_eq!(Activity::SideLeft.across([0.05, 0.3]), Some(-0.05));
    /// assert_eq!(Activity::TurnLeft.across([0.05, 0.3]), None);
    /// ```
    pub fn across(self, moved: [f64; 2]) -> Option<f64> {
        self.direction().map(|[x, y]| x * moved[1] - y * moved[0])
    }
}

impl std::fmt::Display for Activity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// An angle wrapped into (-π, π], radians.
///
/// ```
/// use gait_tasks::wrap_rad;
/// use std::f64::consts::PI;
/// assert!((wrap_rad(1.5 * PI) + 0.5 * PI).abs() < 1e-12);
/// assert_eq!(wrap_rad(-PI), PI);
/// ```
pub fn wrap_rad(a: f64) -> f64 {
    let w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w - std::f64::consts::TAU
    } else {
        w
    }
}

/// An angle wrapped into (-180, 180], degrees.
///
/// ```
/// use gait_tasks::wrap_deg;
/// assert_eq!(wrap_deg(190.0), -170.0);
/// assert_eq!(wrap_deg(-180.0), 180.0);
/// assert_eq!(wrap_deg(45.0), 45.0);
/// ```
pub fn wrap_deg(a: f64) -> f64 {
    let w = a.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}
