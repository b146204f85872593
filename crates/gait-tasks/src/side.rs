//! Side-step poses (beyond the paper): postures a step to the side is made of, the
//! swing foot placed out beside the stance foot, read by forward kinematics of the
//! encoders and the inertial unit like the stepping poses' places.

use gait_robot::Side;

use crate::stepping::{BESIDE_CM, LIFTED_CM, STANCE_REGION, UNLOADED};
use crate::{PoseReading, PoseRegion, PoseTarget, StepGoal};

/// A foot placed out: its ankle frame 13-18 cm from the stance foot's across the
/// heading, on its own side. StandInit's feet stand 10 cm apart (the hips' 5 cm
/// offsets, data sheet section 1.1), so a side step of 3-8 cm.
const SIDE_OUT_CM: [f64; 2] = [13.0, 18.0];

/// The right foot's ZMP region with the feet apart, cm: the stride's, reaching 1.5 cm
/// further toward the other foot. Splayed legs load each sole's inner edge: with both
/// HipRolls 6° out and the soles flat the feet stand 13.4 cm apart and the right
/// foot's ZMP is 2.4 cm toward the left (`crates/gait-tasks/tests/pose_env.rs`).
const APART_REGION: PoseRegion = PoseRegion {
    x_cm: [-2.0, 3.5],
    y_cm: [-2.0, 3.0],
};

impl PoseTarget {
    /// Side-step pose `id` (29-31): the swing foot about level with the stance foot
    /// along it (within 3 cm) and out beside it by 13-18 cm across the heading:
    ///
    /// | id | name | stance | swing load | swing out | swing lift |
    /// |---|---|---|---|---|---|
    /// | 29 | left foot out | right, ZMP as the stepping poses' | < 5 % m·g | 13-18 cm | 1-4 cm |
    /// | 30 | feet apart | right (both down), ZMP -2 to 3.5 cm across, -2 to 3 cm along | 25-75 % m·g | 13-18 cm | -0.5 to 0.5 cm |
    /// | 31 | right foot out | left, as 29 | < 5 % m·g | 13-18 cm | 1-4 cm |
    ///
    /// One way to step to the left is 29 (the left foot lifted and put out), 30 (set
    /// down apart), 17 (the weight on the left foot, the right one lifted and drawn in
    /// beside it), and to the right 31, 30, 13; level 2 learns its own order.
    ///
    /// ```
    /// use gait_tasks::{PoseTarget, Side};
    /// let out = PoseTarget::side(31).unwrap();
    /// assert_eq!(out.foot, Side::Left);
    /// assert_eq!(out.step.unwrap().swing_out_cm, Some([13.0, 18.0]));
    /// assert_eq!(PoseTarget::by_id(29), PoseTarget::side(29));
    /// assert!(PoseTarget::side(28).is_none() && PoseTarget::side(32).is_none());
    /// ```
    pub fn side(id: u8) -> Option<PoseTarget> {
        let lifted = StepGoal {
            swing_load: UNLOADED,
            swing_ahead_cm: BESIDE_CM,
            swing_lift_cm: LIFTED_CM,
            swing_turn_deg: None,
            swing_out_cm: Some(SIDE_OUT_CM),
        };
        let apart = StepGoal {
            swing_load: [0.25, 0.75],
            swing_lift_cm: [-0.5, 0.5],
            ..lifted
        };
        let (foot, region, step) = match id {
            29 => (Side::Right, STANCE_REGION, lifted),
            30 => (Side::Right, APART_REGION, apart),
            31 => (Side::Left, STANCE_REGION, lifted),
            _ => return None,
        };
        Some(PoseTarget::stepped(id, foot, region, step))
    }

    /// Whether this is a side-step pose (it asks how far out the swing foot is).
    pub fn is_side(&self) -> bool {
        self.step.is_some_and(|g| g.swing_out_cm.is_some())
    }
}

impl PoseReading {
    /// How far apart the feet's ankle frames are across the heading, cm: the left's
    /// leftward of the right's (StandInit: 10). Either foot standing, it is how far
    /// the other is out on its own side.
    pub fn feet_apart_cm(&self) -> f64 {
        self.foot_cm[Side::Left.index()][1] - self.foot_cm[Side::Right.index()][1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reading(load: [f64; 2], left: [f64; 3], right: [f64; 3]) -> PoseReading {
        PoseReading {
            zmp_cm: [Some([0.0, 0.5]), Some([0.0, 0.5])],
            load,
            foot_cm: [left, right],
            ..PoseReading::default()
        }
    }

    #[test]
    fn a_side_pose_asks_the_swing_foot_out_beside_the_stance_foot() {
        let out = PoseTarget::side(29).unwrap();
        // StandInit's width, the left foot lifted 2 cm: 10 cm out is 3 cm too few.
        let mut r = reading([0.01, 0.99], [0.0, 5.0, -24.8], [0.0, -5.0, -26.8]);
        assert_eq!(r.feet_apart_cm(), 10.0);
        assert!(!out.met_by(&r, 0.0));
        assert!((out.distance_cm(&r) - 3.0).abs() < 1e-9);
        // 15 cm apart meets it; 20 cm is 2 cm too many.
        r.foot_cm[0][1] = 10.0;
        assert!(out.met_by(&r, 0.0) && out.distance_cm(&r) == 0.0);
        r.foot_cm[0][1] = 15.0;
        assert!(!out.met_by(&r, 0.0) && (out.distance_cm(&r) - 2.0).abs() < 1e-9);
        // Standing on the left, the right foot out 15 cm is pose 31's.
        let right_out = PoseTarget::side(31).unwrap();
        let r = reading([0.99, 0.01], [0.0, 5.0, -26.8], [0.0, -10.0, -24.8]);
        assert_eq!(r.feet_apart_cm(), 15.0);
        assert!(right_out.met_by(&r, 0.0) && !out.met_by(&r, 0.0));
        // Feet apart, both down with half the weight each.
        let apart = PoseTarget::side(30).unwrap();
        let r = reading([0.5, 0.5], [0.0, 7.5, -26.8], [0.0, -7.5, -26.8]);
        assert!(apart.met_by(&r, 0.0) && apart.is_side());
        assert!(!PoseTarget::by_id(23).unwrap().is_side());
    }
}
