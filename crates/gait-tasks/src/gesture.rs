//! The hello gesture of the paper's figure 3: poses that place a hand, and the count
//! of the waves a level-2 episode has made, each read by forward kinematics of the
//! arm's encoders and the inertial unit ([`gait_sim::World::hands_from_torso`]).

use gait_robot::{RobotModel, Side};
use serde::{Deserialize, Serialize};

use crate::error::{TaskError, invalid};
use crate::{PoseReading, PoseTarget, StepGoal};

/// Where a hello pose asks a hand to be, relative to the torso origin in the torso's
/// heading frame. Every range is `[min, max]` cm, edges included.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandGoal {
    /// The hand.
    pub side: Side,
    /// How high it is above the torso origin, cm (the NAO's shoulders are 10 cm up).
    pub up_cm: [f64; 2],
    /// How far out it is from the torso's midline on its own side, cm (the NAO's
    /// shoulders are 9.8 cm out).
    pub out_cm: [f64; 2],
}

/// A raised hand is at least this high above the torso origin, cm: above the
/// shoulder (10 cm) by more than the upper arm's half.
pub const RAISED_CM: f64 = 16.0;
/// A hand waved out is at least this far out from the midline, cm.
pub const OUT_CM: f64 = 18.0;
/// A hand waved in is at most this far out, cm: about over the shoulder (9.8 cm out),
/// the upper arm upright.
pub const IN_CM: f64 = 12.0;
/// The waves the hello gesture makes: out, in, out.
pub const HELLO_STROKES: usize = 3;

impl PoseTarget {
    /// Hello pose `id` (25-27): the right hand raised, waved out, waved in, the robot
    /// standing on both feet (as the crouch asks, at StandInit's height: the ZMP of
    /// the right foot in the middle of its sole, 25-75 % of m·g on each foot, the feet
    /// level and side by side):
    ///
    /// | id | name | right hand up | right hand out |
    /// |---|---|---|---|
    /// | 25 | hand raised | 16-40 cm | 12-18 cm |
    /// | 26 | hand waved out | 16-40 cm | 18-40 cm |
    /// | 27 | hand waved in | 16-40 cm | 0-12 cm |
    ///
    /// The gesture is 25 (from StandInit), 26, 27, 26: figure 3's four poses.
    ///
    /// ```
    /// use gait_tasks::{PoseTarget, Side};
    /// let out = PoseTarget::hello(26).unwrap();
    /// assert_eq!(out.hand.unwrap().out_cm, [18.0, 40.0]);
    /// assert_eq!(out.hand.unwrap().side, Side::Right);
    /// assert_eq!(PoseTarget::by_id(27), PoseTarget::hello(27));
    /// assert!(PoseTarget::hello(24).is_none() && PoseTarget::hello(28).is_none());
    /// ```
    pub fn hello(id: u8) -> Option<PoseTarget> {
        let up_cm = [RAISED_CM, 40.0];
        let out_cm = match id {
            25 => [IN_CM, OUT_CM],
            26 => [OUT_CM, 40.0],
            27 => [0.0, IN_CM],
            _ => return None,
        };
        let crouch = PoseTarget::crouch();
        Some(PoseTarget {
            id,
            torso_cm: None,
            hand: Some(HandGoal {
                side: Side::Right,
                up_cm,
                out_cm,
            }),
            ..crouch
        })
    }

    /// Whether this is a hello pose (it asks a hand's place).
    pub fn is_hello(&self) -> bool {
        self.hand.is_some()
    }
}

/// Refuses a robot whose file names no hands for `field = value`, which `what`
/// (`places a hand`).
pub(crate) fn needs_hands(
    robot: &RobotModel,
    field: &str,
    value: impl ToString,
    what: &str,
) -> Result<(), TaskError> {
    if robot.hand_bodies.is_some() {
        return Ok(());
    }
    Err(invalid(
        field,
        value,
        format!(
            "{what}, and {} names none (`[arms] hand_bodies`)",
            robot.toml_path.display()
        ),
    ))
}

/// Both feet down side by side: what a standing gesture asks of the other foot.
pub(crate) fn both_feet_down() -> StepGoal {
    StepGoal {
        swing_load: [0.25, 0.75],
        swing_ahead_cm: [-1.5, 1.5],
        swing_lift_cm: [-0.5, 0.5],
        swing_turn_deg: None,
        swing_out_cm: None,
    }
}

/// A hand's place as a hello pose reads it: `[up, out]` cm from a position relative
/// to the torso origin in the heading frame (x forward, y left, z up), cm.
///
/// ```
/// use gait_tasks::{Side, hand_up_out_cm};
/// assert_eq!(hand_up_out_cm([3.0, -20.0, 25.0], Side::Right), [25.0, 20.0]);
/// assert_eq!(hand_up_out_cm([3.0, 12.0, -5.0], Side::Left), [-5.0, 12.0]);
/// ```
pub fn hand_up_out_cm(hand_cm: [f64; 3], side: Side) -> [f64; 2] {
    let out = match side {
        Side::Left => hand_cm[1],
        Side::Right => -hand_cm[1],
    };
    [hand_cm[2], out]
}

impl PoseReading {
    /// `side`'s hand as `[up, out]` cm ([`hand_up_out_cm`]).
    pub fn hand_up_out_cm(&self, side: Side) -> [f64; 2] {
        hand_up_out_cm(self.hand_cm[side.index()], side)
    }
}

/// The waves of a hello gesture so far: a stroke is the raised hand reaching out (the
/// first stroke, and after an in) or in (after an out).
///
/// ```
/// use gait_tasks::Waves;
/// let mut w = Waves::default();
/// w.update([25.0, 14.0]); // raised, between: nothing yet
/// w.update([25.0, 22.0]); // out
/// w.update([25.0, 25.0]); // still out: the same stroke
/// w.update([10.0, 5.0]);  // in, but not raised: no stroke
/// w.update([25.0, 5.0]);  // in
/// w.update([25.0, 20.0]); // out
/// assert_eq!(w.strokes(), 3);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Waves {
    strokes: usize,
    out: bool,
}

impl Waves {
    /// Takes in the hand's `[up, out]` cm.
    pub fn update(&mut self, [up, out]: [f64; 2]) {
        if up < RAISED_CM {
            return;
        }
        if !self.out && out >= OUT_CM {
            self.out = true;
            self.strokes += 1;
        } else if self.out && out <= IN_CM {
            self.out = false;
            self.strokes += 1;
        }
    }

    /// The strokes made.
    pub fn strokes(&self) -> usize {
        self.strokes
    }
}
