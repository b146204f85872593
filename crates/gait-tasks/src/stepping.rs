//! Stepping poses (beyond the paper's 12): postures a stepping gait is made of, each
//! stated in what the robot senses.
//!
//! The paper's poses ([`PoseTarget::paper`]) put one foot's ZMP into a 0.5 cm square
//! with both feet on the floor. A gait that steps also needs the other foot off the
//! floor and placed ahead or behind, and both feet down a stride apart. A stepping pose
//! adds a [`StepGoal`] on the other foot (the swing foot) to the stance foot's ZMP
//! region; a [`PoseReading`] is what the robot reads of both: each foot's load on its
//! force sensors and, by forward kinematics of the joint encoders and the inertial unit
//! ([`World::feet_from_torso`]), where the swing foot is relative to the stance foot.
//! No ground truth enters a reading.

use gait_robot::Side;
use gait_sim::{Sensors, World};
use serde::{Deserialize, Serialize};

use crate::{PoseRegion, PoseTarget};

/// What a stepping pose asks of the swing foot (the one that is not
/// [`PoseTarget::foot`]). Every range is `[min, max]`, edges included.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepGoal {
    /// The swing foot's load on its force sensors, as a share of the robot's weight
    /// m·g.
    pub swing_load: [f64; 2],
    /// How far the swing foot's ankle frame is ahead of the stance foot's along the
    /// torso's heading, cm (negative: behind).
    pub swing_ahead_cm: [f64; 2],
    /// How far the swing foot's ankle frame is above the stance foot's, cm.
    pub swing_lift_cm: [f64; 2],
    /// How far the swing foot is turned from the stance foot about the vertical,
    /// degrees (left, counter-clockwise, positive), by forward kinematics of the
    /// encoders: the turning poses ask for it. None: any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub swing_turn_deg: Option<[f64; 2]>,
    /// How far out the swing foot is from the stance foot across the heading, on its
    /// own side, cm ([`PoseReading::feet_apart_cm`]): the side-step poses ask for it.
    /// None: any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub swing_out_cm: Option<[f64; 2]>,
}

/// The stance foot's ZMP region of the single-support poses, cm: 3 cm across and 3 cm
/// along the sole around the point a balanced stance reaches (0, 1) (measured with
/// `cargo run --example stepping`), wide enough that the torso may sway a little.
pub(crate) const STANCE_REGION: PoseRegion = PoseRegion {
    x_cm: [-1.5, 1.5],
    y_cm: [-0.5, 2.5],
};

/// The stance foot's ZMP region of the stride pose, cm: the rear foot of a stride
/// carries its share with its ZMP anywhere in the middle of the sole.
pub(crate) const STRIDE_REGION: PoseRegion = PoseRegion {
    x_cm: [-2.0, 2.0],
    y_cm: [-2.0, 3.0],
};

/// The swing foot counts as unloaded below 5 % of m·g (the gait cycle's
/// definition of single support).
pub(crate) const UNLOADED: [f64; 2] = [0.0, 0.05];
/// A lifted swing foot is 1-4 cm above the stance foot: clear of the floor (the NAO's
/// sole is 1.5 cm thick at the edge) without a high knee.
pub(crate) const LIFTED_CM: [f64; 2] = [1.0, 4.0];
/// A stride: the front foot 3-6 cm ahead of the rear one (the ZMP engine's `normal`
/// steps are 4 cm).
const STRIDE_CM: [f64; 2] = [3.0, 6.0];
/// A turned foot: 15-30° from the other, a turn of a quarter in three to six steps
/// (the NAO's own walk turns up to about 30° a step).
const TURN_DEG: [f64; 2] = [15.0, 30.0];
/// The turned swing foot stays about level with the stance foot, within 3 cm along it.
pub(crate) const BESIDE_CM: [f64; 2] = [-3.0, 3.0];
/// The crouch's torso, cm above the stance ankle: at least 5.8 cm below StandInit's
/// 26.8 ([`PoseTarget::crouch`]).
const CROUCH_TORSO_CM: [f64; 2] = [17.0, 21.0];
/// The half crouch's torso, cm above the stance ankle: about half-way from StandInit's
/// 26.8 to the crouch ([`PoseTarget::half_crouch`]), 2.3-4.3 cm below StandInit.
const HALF_CROUCH_TORSO_CM: [f64; 2] = [22.5, 24.5];

impl PoseTarget {
    /// The first stepping pose's id; they are 13-20 (13-16 standing on the right foot,
    /// 17-20 the same on the left, as the paper numbers its right sole first).
    pub const FIRST_STEPPING: u8 = 13;

    /// Stepping pose `id` (13-20), each with the stance foot's ZMP region and what the
    /// swing foot must read:
    ///
    /// | id (right / left stance) | name | swing load | swing ahead | swing lift |
    /// |---|---|---|---|---|
    /// | 13 / 17 | one foot | < 5 % m·g | -1.5 to 1.5 cm | 1-4 cm |
    /// | 14 / 18 | swing ahead | < 5 % m·g | 3-6 cm | 1-4 cm |
    /// | 15 / 19 | swing behind | < 5 % m·g | -6 to -3 cm | 1-4 cm |
    /// | 16 / 20 | stride | 25-75 % m·g | 3-6 cm | -0.5 to 0.5 cm |
    ///
    /// ```
    /// use gait_tasks::{PoseTarget, Side};
    /// let t = PoseTarget::stepping(14).unwrap();
    /// assert_eq!(t.foot, Side::Right);
    /// assert_eq!(t.step.unwrap().swing_ahead_cm, [3.0, 6.0]);
    /// assert_eq!(PoseTarget::stepping(18).unwrap().step, t.step);
    /// assert!(PoseTarget::stepping(12).is_none() && PoseTarget::stepping(21).is_none());
    /// ```
    pub fn stepping(id: u8) -> Option<PoseTarget> {
        if !(Self::FIRST_STEPPING..Self::FIRST_STEPPING + 8).contains(&id) {
            return None;
        }
        let k = (id - Self::FIRST_STEPPING) % 4;
        let lifted = |ahead| StepGoal {
            swing_load: UNLOADED,
            swing_ahead_cm: ahead,
            swing_lift_cm: LIFTED_CM,
            swing_turn_deg: None,
            swing_out_cm: None,
        };
        let (region, step) = match k {
            0 => (STANCE_REGION, lifted([-1.5, 1.5])),
            1 => (STANCE_REGION, lifted(STRIDE_CM)),
            2 => (STANCE_REGION, lifted([-STRIDE_CM[1], -STRIDE_CM[0]])),
            _ => (
                STRIDE_REGION,
                StepGoal {
                    swing_load: [0.25, 0.75],
                    swing_ahead_cm: STRIDE_CM,
                    swing_lift_cm: [-0.5, 0.5],
                    swing_turn_deg: None,
                    swing_out_cm: None,
                },
            ),
        };
        let foot = if id < Self::FIRST_STEPPING + 4 {
            Side::Right
        } else {
            Side::Left
        };
        Some(PoseTarget::stepped(id, foot, region, step))
    }

    /// The first turning pose's id; they are 21-23.
    pub const FIRST_TURNING: u8 = 21;
    /// The crouch's id ([`PoseTarget::crouch`]).
    pub const CROUCH: u8 = 24;
    /// The half crouch's id ([`PoseTarget::half_crouch`]).
    pub const HALF_CROUCH: u8 = 28;
    /// The last pose id there is (the last side-step pose).
    pub const LAST_ID: u8 = 31;
    /// What the pose ids are, for messages that refuse one.
    pub const ID_RANGES: &'static str = "1-12 (the paper's), 13-20 (stepping), 21-23 (turning), \
        24 (the crouch), 25-27 (hello), 28 (the half crouch) and 29-31 (side steps)";

    /// Turning pose `id` (21-23): what a turn in place is made of, the feet turned
    /// apart by the hip yaw and brought together again. Each asks the swing foot to be
    /// turned from the stance foot by 15-30° (left positive) and about level with it
    /// (within 3 cm along it):
    ///
    /// | id | name | stance | swing load | swing turned | swing lift |
    /// |---|---|---|---|---|---|
    /// | 21 | left foot turned out | right | < 5 % m·g | +15 to +30° | 1-4 cm |
    /// | 22 | right foot turned out | left | < 5 % m·g | -30 to -15° | 1-4 cm |
    /// | 23 | feet turned apart | right (both down) | 25-75 % m·g | +15 to +30° | -0.5 to 0.5 cm |
    ///
    /// A left turn is 21, 23, 22 (the weight on the left foot, the right one lifted
    /// still turned from it), 17 (the right foot lifted beside it, turned back), a
    /// right turn 22, 23, 21, 13: 23 is both turns' double support.
    ///
    /// ```
    /// use gait_tasks::{PoseTarget, Side};
    /// let t = PoseTarget::turning(22).unwrap();
    /// assert_eq!(t.foot, Side::Left);
    /// assert_eq!(t.step.unwrap().swing_turn_deg, Some([-30.0, -15.0]));
    /// assert_eq!(PoseTarget::by_id(23), PoseTarget::turning(23));
    /// assert!(PoseTarget::turning(20).is_none() && PoseTarget::turning(24).is_none());
    /// ```
    pub fn turning(id: u8) -> Option<PoseTarget> {
        let lifted = |turn: [f64; 2]| StepGoal {
            swing_load: UNLOADED,
            swing_ahead_cm: BESIDE_CM,
            swing_lift_cm: LIFTED_CM,
            swing_turn_deg: Some(turn),
            swing_out_cm: None,
        };
        let (foot, region, step) = match id {
            21 => (Side::Right, STANCE_REGION, lifted(TURN_DEG)),
            22 => (
                Side::Left,
                STANCE_REGION,
                lifted([-TURN_DEG[1], -TURN_DEG[0]]),
            ),
            23 => (
                Side::Right,
                STRIDE_REGION,
                StepGoal {
                    swing_load: [0.25, 0.75],
                    swing_ahead_cm: BESIDE_CM,
                    swing_lift_cm: [-0.5, 0.5],
                    swing_turn_deg: Some(TURN_DEG),
                    swing_out_cm: None,
                },
            ),
            _ => return None,
        };
        Some(PoseTarget::stepped(id, foot, region, step))
    }

    /// The crouch (pose 24), what sitting down is made of: both feet down side by side
    /// (the left within 1.5 cm of level with the right along it, 25-75 % of m·g on
    /// each), the right foot's ZMP in the middle of its sole, and the torso lowered
    /// to 17-21 cm above the ankles. StandInit holds it 26.8 cm above them; bending
    /// the knees by 50-70° more with the torso upright gives 21.3-18.4 cm, the NAO's
    /// own Crouch posture (measured with the squat synergy of
    /// [`crate::BaseModules::with_squat`]). The torso origin then stays above the
    /// robot file's fall height (20 cm above the floor, the ankle frame 4.5 cm above
    /// it), so a crouch is not a fall.
    ///
    /// ```
    /// use gait_tasks::PoseTarget;
    /// let c = PoseTarget::crouch();
    /// assert_eq!(c.torso_cm, Some([17.0, 21.0]));
    /// assert_eq!(PoseTarget::by_id(24), Some(c));
    /// assert!(c.is_crouch() && !PoseTarget::by_id(23).unwrap().is_crouch());
    /// ```
    pub fn crouch() -> PoseTarget {
        PoseTarget::lowered(Self::CROUCH, CROUCH_TORSO_CM)
    }

    /// The half crouch (pose 28): the crouch's feet and ZMP with the torso 22.5-24.5 cm
    /// above the ankles, about half-way down from StandInit's 26.8 cm (as learned, the
    /// knees 28° more bent). Through it a sit could lower the torso in two steps of
    /// 3-4 cm instead of one of 6, and a stand raise it the same way.
    ///
    /// ```
    /// use gait_tasks::PoseTarget;
    /// let h = PoseTarget::half_crouch();
    /// assert_eq!(h.torso_cm, Some([22.5, 24.5]));
    /// assert_eq!(h.step, PoseTarget::crouch().step);
    /// assert_eq!(PoseTarget::by_id(28), Some(h));
    /// assert!(h.is_crouch());
    /// ```
    pub fn half_crouch() -> PoseTarget {
        PoseTarget::lowered(Self::HALF_CROUCH, HALF_CROUCH_TORSO_CM)
    }

    /// Both feet down side by side, the right foot's ZMP in the middle of its sole, and
    /// the torso `torso_cm` above the ankles.
    fn lowered(id: u8, torso_cm: [f64; 2]) -> PoseTarget {
        let down = crate::gesture::both_feet_down();
        PoseTarget {
            torso_cm: Some(torso_cm),
            ..PoseTarget::stepped(id, Side::Right, STRIDE_REGION, down)
        }
    }

    /// A target on `foot`'s ZMP `region` and the other foot's `step`, nothing asked of
    /// the torso or the hands.
    pub(crate) fn stepped(id: u8, foot: Side, region: PoseRegion, step: StepGoal) -> PoseTarget {
        PoseTarget {
            id,
            foot,
            region,
            step: Some(step),
            torso_cm: None,
            hand: None,
        }
    }

    /// Whether this is the crouch or the half crouch (it asks the torso's height).
    pub fn is_crouch(&self) -> bool {
        self.torso_cm.is_some()
    }

    /// Whether this is a turning pose (its swing foot must be turned).
    pub fn is_turning(&self) -> bool {
        self.step.is_some_and(|g| g.swing_turn_deg.is_some())
    }

    /// The paper's pose, the stepping pose, the turning pose, the crouch, the hello
    /// pose, the half crouch or the side-step pose of `id` (1-31).
    pub fn by_id(id: u8) -> Option<PoseTarget> {
        PoseTarget::paper(id)
            .or_else(|| PoseTarget::stepping(id))
            .or_else(|| PoseTarget::turning(id))
            .or_else(|| (id == Self::CROUCH).then(PoseTarget::crouch))
            .or_else(|| PoseTarget::hello(id))
            .or_else(|| (id == Self::HALF_CROUCH).then(PoseTarget::half_crouch))
            .or_else(|| PoseTarget::side(id))
    }

    /// The target of `id` (1-20) on `robot`'s sole: its ZMP region scaled by the
    /// robot's `pose_region_scale` (the NAO's is 1, which leaves it as printed).
    pub fn for_robot(id: u8, robot: &gait_robot::RobotModel) -> Option<PoseTarget> {
        PoseTarget::by_id(id).map(|t| t.scaled(robot.pose_region_scale))
    }

    /// This target with its ZMP region's edges multiplied by `[across, along]`
    /// (the swing foot's distances of a stepping pose stay as they are).
    ///
    /// ```
    /// use gait_tasks::PoseTarget;
    /// let p4 = PoseTarget::paper(4).unwrap();
    /// assert_eq!(p4.scaled([1.0, 1.0]), p4);
    /// assert_eq!(p4.scaled([0.5, 2.0]).region.y_cm, [8.5, 9.5]);
    /// ```
    pub fn scaled(self, [across, along]: [f64; 2]) -> PoseTarget {
        let r = self.region;
        PoseTarget {
            region: PoseRegion {
                x_cm: r.x_cm.map(|v| v * across),
                y_cm: r.y_cm.map(|v| v * along),
            },
            ..self
        }
    }

    /// All 8 stepping targets.
    pub fn all_stepping() -> Vec<PoseTarget> {
        (Self::FIRST_STEPPING..Self::FIRST_STEPPING + 8)
            .filter_map(PoseTarget::stepping)
            .collect()
    }

    /// Whether `reading` meets the target: the stance foot's ZMP inside the region,
    /// for a stepping pose the swing foot inside its ranges, and for the crouch the
    /// torso at its height; the ZMP region and the distances shrunk by `margin_cm` on
    /// every side.
    pub fn met_by(&self, reading: &PoseReading, margin_cm: f64) -> bool {
        let inside = |[lo, hi]: [f64; 2], v: f64, m: f64| v >= lo + m && v <= hi - m;
        let r = &self.region;
        let zmp = reading.zmp_cm[self.foot.index()]
            .is_some_and(|[x, y]| inside(r.x_cm, x, margin_cm) && inside(r.y_cm, y, margin_cm));
        zmp && self.step.is_none_or(|g| {
            let swing = self.foot.other().index();
            inside(g.swing_load, reading.load[swing], 0.0)
                && inside(
                    g.swing_ahead_cm,
                    reading.swing_ahead_cm(self.foot),
                    margin_cm,
                )
                && inside(g.swing_lift_cm, reading.swing_lift_cm(self.foot), margin_cm)
                && g.swing_turn_deg
                    .is_none_or(|t| inside(t, reading.swing_turn_deg(self.foot), 0.0))
                && g.swing_out_cm
                    .is_none_or(|o| inside(o, reading.feet_apart_cm(), margin_cm))
        }) && self
            .torso_cm
            .is_none_or(|h| inside(h, reading.torso_height_cm(self.foot), margin_cm))
            && self.hand.is_none_or(|g| {
                let [up, out] = reading.hand_up_out_cm(g.side);
                inside(g.up_cm, up, margin_cm) && inside(g.out_cm, out, margin_cm)
            })
    }

    /// How far `reading` is from meeting the target, in centimetres: the stance
    /// foot's ZMP distance from its region (12 cm, more than any sole, when the foot
    /// carries no load), plus for a stepping pose how far the swing foot's place is
    /// outside its ranges and 20 cm per unit of load share outside its range (5 % of
    /// m·g counts as 1 cm), and for a turning pose 0.2 cm a degree the swing foot is
    /// turned outside its range, for the crouch how far the torso is outside its
    /// heights, and for a hello pose how far the hand is outside its ranges. 0 when
    /// the target is met.
    pub fn distance_cm(&self, reading: &PoseReading) -> f64 {
        let outside = |[lo, hi]: [f64; 2], v: f64| (lo - v).max(0.0).max(v - hi);
        let r = &self.region;
        let zmp = reading.zmp_cm[self.foot.index()]
            .map_or(12.0, |[x, y]| outside(r.x_cm, x).hypot(outside(r.y_cm, y)));
        zmp + self.step.map_or(0.0, |g| {
            let swing = self.foot.other().index();
            20.0 * outside(g.swing_load, reading.load[swing])
                + outside(g.swing_ahead_cm, reading.swing_ahead_cm(self.foot))
                + outside(g.swing_lift_cm, reading.swing_lift_cm(self.foot))
                + g.swing_turn_deg
                    .map_or(0.0, |t| 0.2 * outside(t, reading.swing_turn_deg(self.foot)))
                + g.swing_out_cm
                    .map_or(0.0, |o| outside(o, reading.feet_apart_cm()))
        }) + self
            .torso_cm
            .map_or(0.0, |h| outside(h, reading.torso_height_cm(self.foot)))
            + self.hand.map_or(0.0, |g| {
                let [up, out] = reading.hand_up_out_cm(g.side);
                outside(g.up_cm, up) + outside(g.out_cm, out)
            })
    }
}

/// What the robot reads of its feet: what pose targets are judged on.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseReading {
    /// Each foot's ZMP, cm (left, right; `None` without load).
    pub zmp_cm: [Option<[f64; 2]>; 2],
    /// Each foot's load on its force sensors as a share of m·g (left, right).
    pub load: [f64; 2],
    /// Each foot's ankle frame relative to the torso, by forward kinematics of the
    /// encoders and the inertial unit, rotated into the torso's heading (x forward,
    /// y left, z up), cm.
    pub foot_cm: [[f64; 3]; 2],
    /// Each foot's yaw from the torso's heading by the same kinematics, degrees (left
    /// positive; 0 in readings written before it was read).
    #[serde(default)]
    pub foot_yaw_deg: [f64; 2],
    /// Each hand relative to the torso by the same kinematics, in the same frame, cm
    /// (0 for a robot that names no hands, and in readings written before they were
    /// read).
    #[serde(default)]
    pub hand_cm: [[f64; 3]; 2],
}

/// A position relative to the torso in a frame with the world's axes, metres, turned
/// into the torso's heading frame of `yaw` radians (x forward, y left, z up), cm.
///
/// ```
/// use gait_tasks::heading_cm;
/// let v = heading_cm([0.0, 0.1, 0.02], std::f64::consts::FRAC_PI_2);
/// assert!((v[0] - 10.0).abs() < 1e-12 && v[1].abs() < 1e-12 && (v[2] - 2.0).abs() < 1e-12);
/// ```
pub fn heading_cm([x, y, z]: [f64; 3], yaw: f64) -> [f64; 3] {
    let (sin, cos) = yaw.sin_cos();
    [
        100.0 * (cos * x + sin * y),
        100.0 * (-sin * x + cos * y),
        100.0 * z,
    ]
}

impl PoseReading {
    /// Reads `s` of `world` (the kinematics run on the world's scratch model).
    pub fn sense(world: &mut World, s: &Sensors) -> PoseReading {
        let weight = world.robot_weight_n();
        let (feet, yaw) = world.feet_and_yaw_from_torso(s);
        let heading = |v| heading_cm(v, s.imu.yaw);
        let hand_cm = world
            .hands_from_torso(s)
            .map_or([[0.0; 3]; 2], |h| h.map(heading));
        PoseReading {
            zmp_cm: s.zmp.map(|z| z.map(|[x, y]| [100.0 * x, 100.0 * y])),
            load: s.fsr.map(|f| f.total() / weight),
            foot_cm: feet.map(heading),
            foot_yaw_deg: yaw.map(|y| crate::wrap_deg((y - s.imu.yaw).to_degrees())),
            hand_cm,
        }
    }

    /// How far the foot other than `stance` is turned from `stance`, degrees (left
    /// positive).
    pub fn swing_turn_deg(&self, stance: Side) -> f64 {
        crate::wrap_deg(
            self.foot_yaw_deg[stance.other().index()] - self.foot_yaw_deg[stance.index()],
        )
    }

    /// How high the torso is above `stance`'s ankle frame, cm (the vertical by the
    /// inertial unit).
    pub fn torso_height_cm(&self, stance: Side) -> f64 {
        -self.foot_cm[stance.index()][2]
    }

    /// How far the foot other than `stance` is ahead of `stance`, cm.
    pub fn swing_ahead_cm(&self, stance: Side) -> f64 {
        self.foot_cm[stance.other().index()][0] - self.foot_cm[stance.index()][0]
    }

    /// How far the foot other than `stance` is above `stance`, cm.
    pub fn swing_lift_cm(&self, stance: Side) -> f64 {
        self.foot_cm[stance.other().index()][2] - self.foot_cm[stance.index()][2]
    }

    /// The mean of several readings (a ZMP only where every reading has one); the
    /// default reading when there are none.
    pub fn mean(readings: &[PoseReading]) -> PoseReading {
        let Some(first) = readings.first() else {
            return PoseReading::default();
        };
        let n = readings.len() as f64;
        let mut out = PoseReading {
            zmp_cm: first.zmp_cm,
            load: [0.0; 2],
            foot_cm: [[0.0; 3]; 2],
            foot_yaw_deg: [0.0; 2],
            hand_cm: [[0.0; 3]; 2],
        };
        for side in 0..2 {
            out.zmp_cm[side] = readings
                .iter()
                .map(|r| r.zmp_cm[side])
                .try_fold([0.0; 2], |acc, z| z.map(|[x, y]| [acc[0] + x, acc[1] + y]))
                .map(|[x, y]| [x / n, y / n]);
            out.load[side] = readings.iter().map(|r| r.load[side]).sum::<f64>() / n;
            for k in 0..3 {
                out.foot_cm[side][k] = readings.iter().map(|r| r.foot_cm[side][k]).sum::<f64>() / n;
                out.hand_cm[side][k] = readings.iter().map(|r| r.hand_cm[side][k]).sum::<f64>() / n;
            }
            out.foot_yaw_deg[side] = readings.iter().map(|r| r.foot_yaw_deg[side]).sum::<f64>() / n;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reading with the right foot as stance at the origin and the left foot at
    /// `ahead`/`lift` cm, loads `[left, right]`.
    fn reading(zmp_right: Option<[f64; 2]>, load: [f64; 2], ahead: f64, lift: f64) -> PoseReading {
        PoseReading {
            zmp_cm: [Some([0.0, 0.0]), zmp_right],
            load,
            foot_cm: [[ahead, 10.0, lift - 30.0], [0.0, 0.0, -30.0]],
            foot_yaw_deg: [0.0; 2],
            hand_cm: [[0.0; 3]; 2],
        }
    }

    #[test]
    fn a_stepping_pose_needs_every_condition() {
        let swing_ahead = PoseTarget::stepping(14).unwrap();
        let good = reading(Some([0.0, 1.0]), [0.01, 0.99], 4.0, 2.0);
        assert!(swing_ahead.met_by(&good, 0.0));
        assert_eq!(swing_ahead.distance_cm(&good), 0.0);
        // Each condition alone breaks it, and says by how much.
        let loaded = reading(Some([0.0, 1.0]), [0.10, 0.90], 4.0, 2.0);
        assert!(!swing_ahead.met_by(&loaded, 0.0));
        assert!((swing_ahead.distance_cm(&loaded) - 1.0).abs() < 1e-9);
        let short = reading(Some([0.0, 1.0]), [0.01, 0.99], 2.0, 2.0);
        assert!(!swing_ahead.met_by(&short, 0.0));
        assert!((swing_ahead.distance_cm(&short) - 1.0).abs() < 1e-9);
        let low = reading(Some([0.0, 1.0]), [0.01, 0.99], 4.0, 0.5);
        assert!(!swing_ahead.met_by(&low, 0.0));
        let off_region = reading(Some([2.5, 1.0]), [0.01, 0.99], 4.0, 2.0);
        assert!(!swing_ahead.met_by(&off_region, 0.0));
        assert!((swing_ahead.distance_cm(&off_region) - 1.0).abs() < 1e-9);
        let no_load = reading(None, [0.01, 0.99], 4.0, 2.0);
        assert_eq!(swing_ahead.distance_cm(&no_load), 12.0);
        // A margin shrinks the distances' ranges too: 3.2 cm is inside [3, 6], not by 0.3.
        let edge = reading(Some([0.0, 1.0]), [0.01, 0.99], 3.2, 2.0);
        assert!(swing_ahead.met_by(&edge, 0.0) && !swing_ahead.met_by(&edge, 0.3));
    }

    #[test]
    fn the_paper_poses_judge_the_zmp_alone() {
        let p1 = PoseTarget::paper(1).unwrap();
        let r = reading(Some([0.1, -0.1]), [0.9, 0.1], 40.0, 20.0);
        assert!(p1.met_by(&r, 0.0));
        assert_eq!(PoseTarget::by_id(1), Some(p1));
        assert_eq!(PoseTarget::by_id(20).unwrap().foot, Side::Left);
        assert!(PoseTarget::by_id(0).is_none() && PoseTarget::by_id(32).is_none());
        assert!(!PoseTarget::by_id(20).unwrap().is_turning());
        assert_eq!(PoseTarget::all_stepping().len(), 8);
    }

    #[test]
    fn left_stance_measures_the_right_foot() {
        let stride = PoseTarget::stepping(20).unwrap();
        // Left stance at the origin, the right foot 4 cm ahead, both loaded.
        let r = PoseReading {
            zmp_cm: [Some([0.0, 0.5]), Some([0.0, 0.5])],
            load: [0.5, 0.5],
            foot_cm: [[0.0, 5.0, -30.0], [4.0, -5.0, -30.0]],
            foot_yaw_deg: [0.0; 2],
            hand_cm: [[0.0; 3]; 2],
        };
        assert!(stride.met_by(&r, 0.0));
        assert!(
            !PoseTarget::stepping(16).unwrap().met_by(&r, 0.0),
            "right stance: the left foot is behind"
        );
    }

    #[test]
    fn a_turning_pose_asks_the_swing_foot_turned_its_way() {
        let out = PoseTarget::turning(21).unwrap();
        // Right stance, the left foot lifted beside it and turned 20° to the left.
        let mut r = reading(Some([0.0, 1.0]), [0.01, 0.99], 1.0, 2.0);
        r.foot_yaw_deg = [12.0, -8.0];
        assert!((r.swing_turn_deg(Side::Right) - 20.0).abs() < 1e-12);
        assert!(out.met_by(&r, 0.0) && out.distance_cm(&r) == 0.0);
        // Turned 10° short: 2 cm from the target (0.2 cm a degree).
        r.foot_yaw_deg = [2.0, -3.0];
        assert!(!out.met_by(&r, 0.0));
        assert!((out.distance_cm(&r) - 2.0).abs() < 1e-9);
        // Turned the other way: the left turn's pose is not the right turn's.
        r.foot_yaw_deg = [-12.0, 8.0];
        assert!(!out.met_by(&r, 0.0));
        // The same reading read from the left stance is the right foot turned -20°.
        r.foot_yaw_deg = [12.0, -8.0];
        assert!((r.swing_turn_deg(Side::Left) + 20.0).abs() < 1e-12);
        // Angles wrap: 170° and -170° are 20° apart.
        r.foot_yaw_deg = [-170.0, 170.0];
        assert!((r.swing_turn_deg(Side::Right) - 20.0).abs() < 1e-9);
    }

    #[test]
    fn the_crouch_asks_both_feet_down_and_the_torso_low() {
        let crouch = PoseTarget::crouch();
        // Both feet level, half the weight each; the ankles 20 cm below the torso.
        let mut r = reading(Some([0.0, 0.5]), [0.5, 0.5], 0.0, 0.0);
        r.foot_cm = [[0.0, 5.0, -20.0], [0.0, -5.0, -20.0]];
        assert_eq!(r.torso_height_cm(Side::Right), 20.0);
        assert!(crouch.met_by(&r, 0.0) && crouch.distance_cm(&r) == 0.0);
        // StandInit's height is 5.8 cm too high.
        r.foot_cm = [[0.0, 5.0, -26.8], [0.0, -5.0, -26.8]];
        assert!(!crouch.met_by(&r, 0.0));
        assert!((crouch.distance_cm(&r) - 5.8).abs() < 1e-9);
        // Low enough on one foot is not a crouch.
        let mut one = reading(Some([0.0, 0.5]), [0.02, 0.98], 0.0, 2.0);
        one.foot_cm = [[0.0, 5.0, -18.0], [0.0, -5.0, -20.0]];
        assert!(!crouch.met_by(&one, 0.0));
        // A margin shrinks the heights: 20.9 cm is inside [17, 21], not by 0.2.
        r.foot_cm = [[0.0, 5.0, -20.9], [0.0, -5.0, -20.9]];
        assert!(crouch.met_by(&r, 0.0) && !crouch.met_by(&r, 0.2));
        // The half crouch lies between StandInit and the crouch: 23.5 cm is it, 20 cm
        // is 2.5 cm too low and StandInit's 26.8 cm 2.3 cm too high.
        let half = PoseTarget::half_crouch();
        r.foot_cm = [[0.0, 5.0, -23.5], [0.0, -5.0, -23.5]];
        assert!(half.met_by(&r, 0.0) && !crouch.met_by(&r, 0.0));
        r.foot_cm = [[0.0, 5.0, -20.0], [0.0, -5.0, -20.0]];
        assert!(!half.met_by(&r, 0.0) && (half.distance_cm(&r) - 2.5).abs() < 1e-9);
        r.foot_cm = [[0.0, 5.0, -26.8], [0.0, -5.0, -26.8]];
        assert!((half.distance_cm(&r) - 2.3).abs() < 1e-9);
    }

    #[test]
    fn a_mean_keeps_a_zmp_only_if_every_reading_has_one() {
        let a = reading(Some([1.0, 1.0]), [0.2, 0.8], 4.0, 2.0);
        let b = reading(Some([3.0, 2.0]), [0.4, 0.6], 2.0, 1.0);
        let m = PoseReading::mean(&[a, b]);
        assert_eq!(m.zmp_cm[1], Some([2.0, 1.5]));
        assert!((m.load[0] - 0.3).abs() < 1e-12);
        assert!((m.swing_ahead_cm(Side::Right) - 3.0).abs() < 1e-12);
        let c = reading(None, [0.0, 1.0], 0.0, 0.0);
        assert_eq!(PoseReading::mean(&[a, c]).zmp_cm[1], None);
        assert_eq!(PoseReading::mean(&[]), PoseReading::default());
    }
}
