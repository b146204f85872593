//! Level-2 activities (the paper's walk forward, and its future work: "walking
//! backward, turning"), each with its goal in what the robot senses.
//!
//! An activity is one type implementing [`ActivityKind`] in a file of its own (its
//! goal, how far it has come, when it is reached, what its reward's `progress` term
//! pays for, its mirror image, what it reads), run by the walk environment
//! ([`crate::WalkEnv`]), the shared shell that owns the poses, time, falls and the
//! other reward terms. [`REGISTRY`] lists the activities by name, one line each;
//! [`Activity`] is a handle to one of them, written as its name in presets and run
//! files.
//!
//! A walk in a direction reads its progress from odometry of the feet
//! ([`gait_sim::Odometry::feet_moved_m`]: the stance foot the force sensors name,
//! forward kinematics of the encoders and the inertial unit, chained from step to
//! step); a turn in place reads the inertial unit's yaw, and how far the feet drifted
//! over the floor from the same odometry ([`gait_sim::Odometry::feet_drift_m`]). No
//! ground truth enters either.

use gait_robot::RobotModel;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::error::TaskError;

/// Declares each activity's file and lists its activities in [`REGISTRY`].
macro_rules! registry {
    ($($file:ident::{$($activity:ident),+ $(,)?}),+ $(,)?) => {
        $(mod $file; pub use $file::{$($activity),+};)+

        /// Every activity, by name, in the order of the docs.
        pub static REGISTRY: &[Activity] = &[$($($activity),+),+];
    };
}

// An activity is its file and its line here.
registry! {
    walk::{WALK_FORWARD, WALK_BACKWARD, SIDE_LEFT, SIDE_RIGHT},
    turn::{TURN_LEFT, TURN_RIGHT},
    posture::{SIT_DOWN, STAND_UP},
    hello::{HELLO},
}

/// One activity: what a level-2 episode asks of the robot, judged on what the robot
/// reads ([`Reading`]) against its goals ([`Goals`]).
///
/// The walk environment asks these questions and nothing else of an activity; the
/// trials and reports ask the same ones by ground truth.
pub trait ActivityKind: Sync + 'static {
    /// Its name in presets, run files and on the command line (`turn_left`).
    fn name(&self) -> &'static str;

    /// The name of the activity that is this one in the robot's mirror image (a left
    /// turn's is the right turn). Default: itself.
    fn mirror(&self) -> &'static str {
        self.name()
    }

    /// The way it goes over the floor, a unit vector `[forward, left]` along the
    /// start's axes; None (the default) for one that stays in place, whose feet's
    /// drift over the floor ends its episode instead of its yaw and its line.
    fn direction(&self) -> Option<[f64; 2]> {
        None
    }

    /// Whether a level-3 task such as `goto` moves the robot over the floor with it.
    /// Default: whether it has a direction.
    fn moves(&self) -> bool {
        self.direction().is_some()
    }

    /// Whether its goal is the yaw itself, so that turning is its progress and not a
    /// `heading` cost. Default false.
    fn turns(&self) -> bool {
        false
    }

    /// What its goal is measured in, for the trials' and reports' words.
    fn measure(&self) -> Measure;

    /// Its goal in its measure, from `goals`.
    fn goal(&self, goals: &Goals) -> f64;

    /// How far it has come by `now` and its goal, in its measure (`start_height_m`:
    /// the torso's height above the feet at the start, metres). The goal is met when
    /// the first is at or past the second; a goal that is a state held
    /// ([`ActivityKind::holds`]) reads [`ActivityKind::at_goal`] instead.
    fn progress(&self, goals: &Goals, now: &Reading, start_height_m: f64) -> (f64, f64);

    /// Whether its goal is a state held (a posture, a gesture: reached with both feet
    /// down, then held) rather than progress made. Default false.
    fn holds(&self) -> bool {
        false
    }

    /// Whether the state a holding activity asks is there in `now` (both feet down is
    /// the shell's to check). Default false: an activity that does not hold.
    fn at_goal(&self, goals: &Goals, now: &Reading) -> bool {
        let _ = (goals, now);
        false
    }

    /// The weight of its `progress` reward term in `weights` and the factor from its
    /// measure to the unit that weight is per (100 from metres to centimetres).
    fn progress_weight(&self, weights: &ProgressWeights) -> (f32, f64);

    /// Whether it reads the right hand (its observation holds the hand, its episode
    /// counts the waves). Default false.
    fn reads_hand(&self) -> bool {
        false
    }

    /// Whether it may measure its progress by the sonars (the paper's walk forward);
    /// the others read odometry. Default false.
    fn may_use_sonars(&self) -> bool {
        false
    }

    /// Refuses a robot it cannot run on (the gesture's robot needs hands), naming
    /// `field`. Default: any robot.
    fn check_robot(&self, robot: &RobotModel, field: &str) -> Result<(), TaskError> {
        let _ = (robot, field);
        Ok(())
    }

    /// Where its trials start, in words: "standing" (the default), "the crouch".
    fn starts_from(&self) -> &'static str {
        "standing"
    }
}

/// What an activity's goal is measured in: how the trials and reports put it in
/// words (the behaviour is the activity's own).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// Metres walked in its direction.
    Distance,
    /// Degrees turned its way.
    Angle,
    /// The torso's height above the feet, metres: at least the goal when it rises, at
    /// most when it lowers.
    Height {
        /// Whether the torso must rise to the goal (standing up) or lower to it.
        rises: bool,
    },
    /// Strokes of the right hand's wave.
    Strokes,
}

impl Measure {
    /// The unit a goal of this measure is written in: `m`, `deg`, `strokes`.
    pub fn unit(self) -> &'static str {
        match self {
            Measure::Distance | Measure::Height { .. } => "m",
            Measure::Angle => "deg",
            Measure::Strokes => "strokes",
        }
    }

    /// A goal of this measure in words (`within`: the drift limit's words, or empty).
    ///
    /// ```
    /// use gait_tasks::activity::Measure;
    /// assert_eq!(Measure::Angle.goal_words(90.0, ""), "90°");
    /// assert_eq!(
    ///     Measure::Height { rises: false }.goal_words(0.21, ""),
    ///     "the torso at most 0.21 m above the feet"
    /// );
    /// ```
    pub fn goal_words(self, goal: f64, within: &str) -> String {
        match self {
            Measure::Distance => format!("{goal} m"),
            Measure::Angle => format!("{goal:.0}°{within}"),
            Measure::Height { rises } => format!(
                "the torso {} {goal} m above the feet{within}",
                if rises { "at least" } else { "at most" }
            ),
            Measure::Strokes => {
                format!("the right hand raised and waved {goal} strokes (out, in, out){within}")
            }
        }
    }
}

impl Measure {
    /// How far an episode came in this measure, in words (`0.17 m`, `84.00 deg`, `the
    /// torso 3.2 cm its way`, `2 strokes`).
    ///
    /// ```
    /// use gait_tasks::activity::Measure;
    /// assert_eq!(Measure::Distance.progress_words(0.171), "0.17 m");
    /// assert_eq!(Measure::Height { rises: true }.progress_words(0.032), "the torso 3.2 cm its way");
    /// ```
    pub fn progress_words(self, progress: f64) -> String {
        match self {
            Measure::Height { .. } => format!("the torso {:.1} cm its way", 100.0 * progress),
            Measure::Strokes => format!("{progress:.0} strokes"),
            Measure::Distance | Measure::Angle => format!("{progress:.2} {}", self.unit()),
        }
    }
}

/// The goals an activity reads: the walk task's settings, or a trial's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Goals {
    /// A walk's distance, metres.
    pub distance_m: f64,
    /// A turn's angle, degrees.
    pub turn_deg: f64,
    /// The torso height sitting down must get under, metres.
    pub sit_height_m: f64,
    /// The torso height standing up must reach, metres.
    pub stand_height_m: f64,
}

/// What an activity is judged on at one moment, by the robot's own account (the walk
/// environment) or by ground truth (the trials).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reading {
    /// Distance covered in the activity's direction, metres.
    pub distance_m: f64,
    /// Yaw turned since the start, degrees in (-180, 180], left positive.
    pub turned_deg: f64,
    /// The torso's height above the lower foot, metres.
    pub torso_height_m: f64,
    /// Strokes of the right hand's wave so far.
    pub strokes: usize,
}

/// The weights a `progress` reward term may pay by ([`crate::WalkTaskConfig`]'s
/// `progress_per_*`), reward units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProgressWeights {
    /// Per centimetre (of a walk, of the torso's height).
    pub per_cm: f32,
    /// Per degree turned.
    pub per_deg: f32,
    /// Per stroke of a wave.
    pub per_stroke: f32,
}

/// A handle to one activity of the [`REGISTRY`] (or any [`ActivityKind`]): what a
/// level-2 episode asks of the robot. Written as its name (`"turn_left"`); two are
/// equal when their names are.
#[derive(Clone, Copy)]
pub struct Activity(&'static dyn ActivityKind);

impl Activity {
    /// The handle of `kind`.
    pub const fn of(kind: &'static dyn ActivityKind) -> Activity {
        Activity(kind)
    }

    /// What it is: the questions the walk environment asks of it.
    pub fn kind(self) -> &'static dyn ActivityKind {
        self.0
    }

    /// Its name in presets and on the command line (`turn_left`).
    ///
    /// ```
    /// use gait_tasks::{Activity, activity::{TURN_LEFT, WALK_BACKWARD}};
    /// assert_eq!(TURN_LEFT.name(), "turn_left");
    /// assert_eq!(Activity::parse("walk_backward"), Some(WALK_BACKWARD));
    /// assert_eq!(Activity::parse("moonwalk"), None);
    /// ```
    pub fn name(self) -> &'static str {
        self.0.name()
    }

    /// The registered activity named `name`, if there is one.
    pub fn parse(name: &str) -> Option<Activity> {
        REGISTRY.iter().copied().find(|a| a.name() == name)
    }

    /// Every registered activity, in the order of the docs.
    pub fn all() -> &'static [Activity] {
        REGISTRY
    }

    /// The activities that move the robot over the floor (the walks and the turns):
    /// what a level-3 task such as `goto` acts with.
    pub fn moves() -> Vec<Activity> {
        REGISTRY.iter().copied().filter(|a| a.0.moves()).collect()
    }

    /// Every name, for an error that lists them.
    pub fn names() -> String {
        let names: Vec<&str> = REGISTRY.iter().map(|a| a.name()).collect();
        names.join(", ")
    }

    /// The way a walk goes, a unit vector `[forward, left]` along the start's axes;
    /// None in place.
    ///
    /// ```
    /// use gait_tasks::activity::{SIDE_RIGHT, TURN_RIGHT};
    /// assert_eq!(SIDE_RIGHT.direction(), Some([0.0, -1.0]));
    /// assert_eq!(TURN_RIGHT.direction(), None);
    /// ```
    pub fn direction(self) -> Option<[f64; 2]> {
        self.0.direction()
    }

    /// What this activity is in the robot's mirror image.
    ///
    /// ```
    /// use gait_tasks::activity::{SIDE_LEFT, SIDE_RIGHT, TURN_LEFT, TURN_RIGHT, WALK_BACKWARD};
    /// assert_eq!(TURN_LEFT.mirrored(), TURN_RIGHT);
    /// assert_eq!(SIDE_RIGHT.mirrored(), SIDE_LEFT);
    /// assert_eq!(WALK_BACKWARD.mirrored(), WALK_BACKWARD);
    /// ```
    pub fn mirrored(self) -> Activity {
        let twin = self.0.mirror();
        if twin == self.name() {
            return self;
        }
        Activity::parse(twin).unwrap_or(self)
    }

    /// Whether it stays in place, so that a foot's drift over the floor ends it (a
    /// turn, a posture, a gesture); a walk's deviation is its yaw and its line.
    pub fn in_place(self) -> bool {
        self.direction().is_none()
    }

    /// Whether its goal is the yaw itself ([`ActivityKind::turns`]).
    pub fn turns(self) -> bool {
        self.0.turns()
    }

    /// Whether its goal is a state held ([`ActivityKind::holds`]).
    pub fn holds(self) -> bool {
        self.0.holds()
    }

    /// Whether it reads the right hand ([`ActivityKind::reads_hand`]).
    pub fn reads_hand(self) -> bool {
        self.0.reads_hand()
    }

    /// What its goal is measured in.
    pub fn measure(self) -> Measure {
        self.0.measure()
    }

    /// Its goal in its measure.
    pub fn goal(self, goals: &Goals) -> f64 {
        self.0.goal(goals)
    }

    /// How far a displacement `[forward, left]` (metres) goes in this walk's
    /// direction, metres; for walking forward exactly the forward part (in place: the
    /// forward part too).
    ///
    /// ```
    /// use gait_tasks::activity::{SIDE_LEFT, WALK_BACKWARD, WALK_FORWARD};
    /// assert_eq!(WALK_BACKWARD.along([-0.3, 0.1]), 0.3);
    /// assert_eq!(SIDE_LEFT.along([-0.3, 0.1]), 0.1);
    /// assert_eq!(WALK_FORWARD.along([0.25, 7.0]), 0.25);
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

    /// How far a displacement `[forward, left]` (metres) strays from this walk's line,
    /// metres, to the left of its direction positive; None in place.
    ///
    /// ```
    /// use gait_tasks::activity::{SIDE_LEFT, TURN_LEFT, WALK_BACKWARD, WALK_FORWARD};
    /// assert_eq!(WALK_FORWARD.across([2.0, 0.3]), Some(0.3));
    /// assert_eq!(WALK_BACKWARD.across([-1.0, 0.3]), Some(-0.3));
    /// assert_eq!(SIDE_LEFT.across([0.05, 0.3]), Some(-0.05));
    /// assert_eq!(TURN_LEFT.across([0.05, 0.3]), None);
    /// ```
    pub fn across(self, moved: [f64; 2]) -> Option<f64> {
        self.direction().map(|[x, y]| x * moved[1] - y * moved[0])
    }
}

impl Default for Activity {
    /// Walking forward, the paper's activity.
    fn default() -> Self {
        WALK_FORWARD
    }
}

impl PartialEq for Activity {
    fn eq(&self, other: &Self) -> bool {
        self.name() == other.name()
    }
}

impl Eq for Activity {}

impl std::hash::Hash for Activity {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.name().hash(state);
    }
}

impl std::fmt::Debug for Activity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::fmt::Display for Activity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for Activity {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for Activity {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        Activity::parse(&name).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "unknown activity `{name}`, expected one of {}",
                Activity::names()
            ))
        })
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_is_registered_once_and_every_mirror_is_registered() {
        for (k, a) in REGISTRY.iter().enumerate() {
            assert_eq!(Activity::parse(a.name()), Some(*a));
            assert!(REGISTRY[..k].iter().all(|b| b.name() != a.name()), "{a}");
            let twin = a.mirrored();
            assert_eq!(twin.name(), a.kind().mirror(), "{a}'s twin is registered");
            assert_eq!(twin.mirrored(), *a, "{a}'s twin mirrors back");
        }
        assert_eq!(Activity::default(), WALK_FORWARD);
    }

    #[test]
    fn an_activity_is_written_as_its_name() {
        #[derive(Serialize, Deserialize, PartialEq, Debug)]
        struct Task {
            activities: Vec<Activity>,
        }
        let task = Task {
            activities: vec![TURN_LEFT, HELLO],
        };
        let text = toml::to_string(&task).unwrap();
        assert_eq!(text.trim(), r#"activities = ["turn_left", "hello"]"#);
        assert_eq!(toml::from_str::<Task>(&text).unwrap(), task);
        let err = toml::from_str::<Task>("activities = [\"moonwalk\"]").unwrap_err();
        assert!(err.to_string().contains("walk_backward"), "{err}");
    }

    #[test]
    fn the_moves_are_the_walks_and_the_turns() {
        assert_eq!(
            Activity::moves(),
            [
                WALK_FORWARD,
                WALK_BACKWARD,
                SIDE_LEFT,
                SIDE_RIGHT,
                TURN_LEFT,
                TURN_RIGHT
            ]
        );
    }
}
