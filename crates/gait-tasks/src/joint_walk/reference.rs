//! A periodic joint reference: the targets a teacher (the ZMP walking engine)
//! sends over one gait cycle, which the `imitation` term pays the walk for
//! following. It is data, made by whoever teaches (`gait-runs` from
//! `gait-walk`), so that this crate needs no walking engine; the policy never
//! sees it (it is no input of the network), so the learned walker runs alone.

use gait_robot::{JointId, RobotModel};
use serde::{Deserialize, Serialize};

use crate::TaskError;
use crate::error::invalid;

/// One gait cycle of joint targets, from the left foot's lift-off.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceCycle {
    /// Where it comes from, for the records (`baseline:fast`).
    pub source: String,
    /// One cycle (a left and a right step), seconds: the phase clock's period
    /// when a reference is given.
    pub period_s: f64,
    /// The joints, by the robot's names, in the order of each frame's values.
    pub joints: Vec<String>,
    /// Frames evenly spaced over the cycle, the first at phase 0: the joints'
    /// targets, radians.
    pub frames: Vec<Vec<f64>>,
}

impl ReferenceCycle {
    /// Checks the cycle against `robot`: a positive period, at least two
    /// frames of one finite value per joint, every joint the robot's. Returns
    /// the joints' handles in frame order.
    pub fn resolve(&self, robot: &RobotModel) -> Result<Vec<JointId>, TaskError> {
        if !(self.period_s.is_finite() && self.period_s > 0.0 && self.period_s <= 10.0) {
            return Err(invalid(
                "joint_walk.reference.period_s",
                self.period_s,
                "must be in (0, 10] s",
            ));
        }
        if self.frames.len() < 2 {
            return Err(invalid(
                "joint_walk.reference.frames",
                self.frames.len(),
                "needs at least 2 frames",
            ));
        }
        if let Some((k, f)) = self
            .frames
            .iter()
            .enumerate()
            .find(|(_, f)| f.len() != self.joints.len() || f.iter().any(|v| !v.is_finite()))
        {
            return Err(invalid(
                format!("joint_walk.reference.frames[{k}]"),
                format!("{f:?}"),
                format!("needs {} finite values, one per joint", self.joints.len()),
            ));
        }
        self.joints
            .iter()
            .map(|name| {
                robot.joint(name).ok_or_else(|| {
                    invalid(
                        "joint_walk.reference.joints",
                        name,
                        format!("is no joint of {}", robot.name),
                    )
                })
            })
            .collect()
    }

    /// The targets at `phase` (in [0, 1)), linearly between the two nearest
    /// frames (the last frame leads back to the first).
    pub fn at(&self, phase: f64) -> Vec<f64> {
        let n = self.frames.len();
        let x = phase.rem_euclid(1.0) * n as f64;
        let k = (x.floor() as usize).min(n - 1);
        let t = x - k as f64;
        let (a, b) = (&self.frames[k], &self.frames[(k + 1) % n]);
        a.iter().zip(b).map(|(a, b)| a + t * (b - a)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cycle() -> ReferenceCycle {
        ReferenceCycle {
            source: "test".into(),
            period_s: 0.8,
            joints: vec!["LKneePitch".into()],
            frames: vec![vec![0.0], vec![1.0], vec![0.5], vec![0.25]],
        }
    }

    #[test]
    fn the_reference_interpolates_and_wraps() {
        let c = cycle();
        assert_eq!(c.at(0.0), vec![0.0]);
        assert_eq!(c.at(0.125), vec![0.5]);
        assert_eq!(c.at(0.25), vec![1.0]);
        assert_eq!(
            c.at(0.875),
            vec![0.125],
            "the last frame leads back to the first"
        );
        assert_eq!(c.at(1.25), c.at(0.25));
    }
}
