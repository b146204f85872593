//! The legs as the walk sees them: which joints it reads, which it moves, and the
//! posture its actions are offsets from. Everything comes from the robot's file
//! (`[legs.left]`, `[legs.right]`, `[[coupling]]`); no joint name is compiled in.

use gait_robot::{JointId, Joints, RobotModel};

use super::JointWalkConfig;

/// The leg joints of one robot, and the default posture.
#[derive(Debug, Clone)]
pub struct LegLayout {
    /// Both legs' joints by role, left hip yaw to right ankle roll: what the
    /// observation reads (every encoder, a joint that follows another's included).
    sensed: Vec<JointId>,
    /// The motorised leg joints, in the same order: one action each. A joint that
    /// follows another's motor (the NAO's RHipYawPitch) has none of its own.
    actuated: Vec<JointId>,
    /// StandInit with the config's bent-knee offsets, clamped into the joint
    /// ranges: the targets of a zero action, radians.
    default_posture: Joints<f64>,
}

impl LegLayout {
    /// The layout of `robot`'s legs, with `config`'s offsets on its hip, knee and
    /// ankle pitch joints.
    pub fn new(robot: &RobotModel, config: &JointWalkConfig) -> LegLayout {
        let sensed: Vec<JointId> = robot.legs.iter().flat_map(|leg| leg.chain()).collect();
        let actuated = sensed
            .iter()
            .copied()
            .filter(|&j| robot.joints.follows(j).is_none())
            .collect();
        let mut posture = robot.stand_init;
        for leg in &robot.legs {
            posture[leg.hip_pitch] += config.hip_pitch_offset_rad;
            posture[leg.knee_pitch] += config.knee_offset_rad;
            posture[leg.ankle_pitch] += config.ankle_pitch_offset_rad;
        }
        LegLayout {
            sensed,
            actuated,
            default_posture: robot.clamped(&posture),
        }
    }

    /// The joints the observation reads, in its order.
    pub fn sensed(&self) -> &[JointId] {
        &self.sensed
    }

    /// The joints the actions move, in the action's order.
    pub fn actuated(&self) -> &[JointId] {
        &self.actuated
    }

    /// The targets of a zero action, radians.
    pub fn default_posture(&self) -> &Joints<f64> {
        &self.default_posture
    }

    /// The servo targets of `action` (one value in [-1, 1] per actuated joint):
    /// the default posture plus `scale_rad` x action, clamped into `robot`'s ranges.
    /// Every other joint keeps its default target.
    ///
    /// Panics if `action` does not have one value per actuated joint (the
    /// environment checks actions against its space first).
    pub fn targets(&self, robot: &RobotModel, action: &[f32], scale_rad: f64) -> Joints<f64> {
        self.targets_about(robot, &self.default_posture, action, scale_rad)
    }

    /// As [`targets`](Self::targets), about `base` in place of the default posture
    /// (a teacher's targets: [`super::Feedforward`]).
    pub fn targets_about(
        &self,
        robot: &RobotModel,
        base: &Joints<f64>,
        action: &[f32],
        scale_rad: f64,
    ) -> Joints<f64> {
        assert_eq!(
            action.len(),
            self.actuated.len(),
            "one action per actuated joint"
        );
        let mut targets = *base;
        for (&j, &a) in self.actuated.iter().zip(action) {
            targets[j] += scale_rad * f64::from(a);
        }
        robot.clamped(&targets)
    }
}
