//! A periodic joint reference: the targets a teacher (the ZMP walking engine)
//! sends over one gait cycle, which the `imitation` term pays the walk for
//! following. It is data, made by whoever teaches (`gait-runs` from
//! `gait-walk`), so that this crate needs no walking engine; the policy never
//! sees it (it is no input of the network), so the learned walker runs alone.

use gait_robot::{JointId, Joints, RobotModel};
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

/// The command walker's teacher: one gait cycle per point of a grid of
/// commands, so that what the `imitation` term pays depends on the command the
/// walker is given, and a policy that does not read its command cannot earn it.
///
/// The cycle for a command between the grid's points is the trilinear blend of
/// the eight around it, frame for frame; a command beyond the grid takes its edge.
/// Every cycle shares the joints, the period and the number of frames.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceGrid {
    /// The grid's forward speeds, m/s, ascending.
    pub forward_m_s: Vec<f64>,
    /// Its leftward speeds, m/s, ascending.
    pub left_m_s: Vec<f64>,
    /// Its yaw rates (left +), rad/s, ascending.
    pub turn_rad_s: Vec<f64>,
    /// One cycle per point, the yaw rate varying fastest, then the leftward speed:
    /// point `(i, j, k)` is `cycles[(i * left.len() + j) * turn.len() + k]`.
    pub cycles: Vec<ReferenceCycle>,
}

impl ReferenceGrid {
    /// Checks the grid against `robot`: each axis finite, ascending and not empty,
    /// one cycle per point, each cycle valid ([`ReferenceCycle::resolve`]) with the
    /// first one's joints, period and frame count. Returns the joints' handles.
    pub fn resolve(&self, robot: &RobotModel) -> Result<Vec<JointId>, TaskError> {
        for (name, axis) in [
            ("forward_m_s", &self.forward_m_s),
            ("left_m_s", &self.left_m_s),
            ("turn_rad_s", &self.turn_rad_s),
        ] {
            let ascending = axis.windows(2).all(|w| w[0] < w[1]);
            if axis.is_empty() || !ascending || axis.iter().any(|v| !v.is_finite()) {
                return Err(invalid(
                    format!("joint_walk.command_reference.{name}"),
                    format!("{axis:?}"),
                    "must be finite values in ascending order, at least one",
                ));
            }
        }
        let points = self.forward_m_s.len() * self.left_m_s.len() * self.turn_rad_s.len();
        if self.cycles.len() != points {
            return Err(invalid(
                "joint_walk.command_reference.cycles",
                self.cycles.len(),
                format!("needs one cycle per point of the grid, {points}"),
            ));
        }
        let first = &self.cycles[0];
        let ids = first.resolve(robot)?;
        for (k, c) in self.cycles.iter().enumerate().skip(1) {
            c.resolve(robot)?;
            if c.joints != first.joints
                || c.frames.len() != first.frames.len()
                || (c.period_s - first.period_s).abs() > 1e-9
            {
                return Err(invalid(
                    format!("joint_walk.command_reference.cycles[{k}]"),
                    &c.source,
                    "must have the first cycle's joints, period and number of frames",
                ));
            }
        }
        Ok(ids)
    }

    /// One cycle, seconds (every cycle's).
    pub fn period_s(&self) -> f64 {
        self.cycles[0].period_s
    }

    /// The targets at `phase` (in [0, 1)) under the command `[forward, left, yaw
    /// rate]`: the cycles of the grid points around it blended by its place
    /// between them (each part clamped to the grid).
    pub fn at(&self, command: [f64; 3], phase: f64) -> Vec<f64> {
        let axes = [&self.forward_m_s, &self.left_m_s, &self.turn_rad_s];
        // Per axis: the lower point's index and the weight of the upper one.
        let place = |axis: &Vec<f64>, v: f64| -> (usize, f64) {
            if axis.len() == 1 || v <= axis[0] {
                return (0, 0.0);
            }
            let last = axis.len() - 1;
            if v >= axis[last] {
                return (last - 1, 1.0);
            }
            let i = axis.partition_point(|&a| a <= v) - 1;
            (i, (v - axis[i]) / (axis[i + 1] - axis[i]))
        };
        let p = [0, 1, 2].map(|d| place(axes[d], command[d]));
        let (nl, nt) = (self.left_m_s.len(), self.turn_rad_s.len());
        let mut out = vec![0.0; self.cycles[0].joints.len()];
        for corner in 0..8usize {
            let mut index = [0usize; 3];
            let mut weight = 1.0;
            for d in 0..3 {
                let upper = corner >> d & 1 == 1;
                let (i, t) = p[d];
                if axes[d].len() == 1 {
                    if upper {
                        weight = 0.0;
                    }
                    index[d] = 0;
                } else {
                    index[d] = i + usize::from(upper);
                    weight *= if upper { t } else { 1.0 - t };
                }
            }
            if weight == 0.0 {
                continue;
            }
            let cycle = &self.cycles[(index[0] * nl + index[1]) * nt + index[2]];
            for (o, v) in out.iter_mut().zip(cycle.at(phase)) {
                *o += weight * v;
            }
        }
        out
    }

    /// The mean of [`at`](Self::at) over the cycle: the posture the teacher walks
    /// about under `command`, which the `imitation` term pays a walker to hold
    /// when it is told to stand.
    pub fn posture(&self, command: [f64; 3]) -> Vec<f64> {
        let n = self.cycles[0].frames.len();
        let mut out = vec![0.0; self.cycles[0].joints.len()];
        for f in 0..n {
            for (o, v) in out.iter_mut().zip(self.at(command, f as f64 / n as f64)) {
                *o += v / n as f64;
            }
        }
        out
    }
}

/// The teacher as a feed-forward (`JointWalkConfig::feedforward`): the targets the
/// policy's actions are added to are the teacher's at the phase and command in force
/// (the command grid's, else the single cycle's; under a still command the grid's
/// posture) in place of the default posture, so that the policy learns a residual on
/// the engine's walk. Built once per walk from its config, read by the environment and
/// by the walker run as a gait alike.
#[derive(Debug, Clone)]
pub struct Feedforward {
    joints: Vec<JointId>,
}

impl Feedforward {
    /// The feed-forward of `config` on `robot`; none when `feedforward` is off.
    pub fn new(
        robot: &RobotModel,
        config: &super::JointWalkConfig,
    ) -> Result<Option<Feedforward>, TaskError> {
        if !config.feedforward {
            return Ok(None);
        }
        let joints = config.teacher_joints(robot)?.ok_or_else(|| {
            invalid(
                "joint_walk.task.feedforward",
                true,
                "adds the actions to a teacher's targets: give a [joint_walk.teacher]",
            )
        })?;
        Ok(Some(Feedforward { joints }))
    }

    /// The servo targets of `action` about the teacher's `teacher` targets
    /// ([`super::JointWalkConfig::teacher_targets`]) in place of the default
    /// posture on its joints, as [`super::LegLayout::targets`] reads them.
    pub fn targets(
        &self,
        legs: &super::LegLayout,
        robot: &RobotModel,
        teacher: &[f64],
        action: &[f32],
        scale_rad: f64,
    ) -> Joints<f64> {
        let mut base = *legs.default_posture();
        for (&j, &t) in self.joints.iter().zip(teacher) {
            base[j] = t;
        }
        legs.targets_about(robot, &base, action, scale_rad)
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

    fn grid() -> ReferenceGrid {
        let flat = |v: f64| ReferenceCycle {
            source: format!("{v}"),
            period_s: 0.8,
            joints: vec!["LKneePitch".into()],
            frames: vec![vec![v], vec![v + 1.0]],
        };
        // Forward 0 and 0.2; leftward only 0; yaw rate -1 and 1.
        ReferenceGrid {
            forward_m_s: vec![0.0, 0.2],
            left_m_s: vec![0.0],
            turn_rad_s: vec![-1.0, 1.0],
            cycles: vec![flat(0.0), flat(2.0), flat(10.0), flat(12.0)],
        }
    }

    #[test]
    fn the_grid_blends_the_cycles_around_a_command_and_clamps_at_its_edges() {
        let g = grid();
        assert_eq!(g.at([0.0, 0.0, -1.0], 0.0), vec![0.0]);
        assert_eq!(g.at([0.2, 0.0, 1.0], 0.0), vec![12.0]);
        assert_eq!(g.at([0.2, 0.0, 1.0], 0.5), vec![13.0], "the cycle's phase");
        // Halfway on both axes: the mean of the four.
        assert!((g.at([0.1, 0.0, 0.0], 0.0)[0] - 6.0).abs() < 1e-12);
        // A quarter of the way along the forward axis, at the yaw grid's low end.
        assert!((g.at([0.05, 0.0, -1.0], 0.0)[0] - 2.5).abs() < 1e-12);
        // Beyond the grid: its edge; the one-point axis takes any value.
        assert_eq!(g.at([0.5, 0.3, 4.0], 0.0), vec![12.0]);
        assert_eq!(g.at([-0.5, -0.3, -4.0], 0.0), vec![0.0]);
        // The posture is the cycle's mean.
        assert!((g.posture([0.2, 0.0, 1.0])[0] - 12.5).abs() < 1e-12);
    }

    #[test]
    fn a_grid_of_the_wrong_shape_is_refused_naming_the_field() {
        let robot = RobotModel::load(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/nao/nao.toml"),
        )
        .unwrap();
        assert!(grid().resolve(&robot).is_ok());
        let mut g = grid();
        g.cycles.pop();
        let e = g.resolve(&robot).unwrap_err().to_string();
        assert!(
            e.contains("command_reference.cycles") && e.contains("4"),
            "{e}"
        );
        let mut g = grid();
        g.turn_rad_s = vec![1.0, -1.0];
        let e = g.resolve(&robot).unwrap_err().to_string();
        assert!(e.contains("command_reference.turn_rad_s"), "{e}");
        let mut g = grid();
        g.cycles[3].period_s = 1.0;
        let e = g.resolve(&robot).unwrap_err().to_string();
        assert!(e.contains("cycles[3]"), "{e}");
    }
}
