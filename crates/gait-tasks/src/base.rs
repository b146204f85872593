//! The base level: joint-angle modules (paper section 3.2, Table 1).

use gait_robot::{ControlledJoint, JointId, JointTable, Joints, LegJoints};

/// One joint-angle module: move one joint by `step` radians (positive or negative),
/// and, for a synergy, other joints with it.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseModule {
    /// The joint it moves (the lead joint of a synergy; its limits apply).
    pub joint: JointId,
    /// Joints that move with the lead one, each by `factor` times its change.
    pub followers: Vec<(JointId, f64)>,
    /// Its name: the lead joint's, or the synergy's (`Lean`).
    pub label: String,
    /// Signed change of the joint's target per call, radians.
    pub step: f64,
    /// Lowest target it may reach, radians.
    pub min: f64,
    /// Highest target it may reach, radians.
    pub max: f64,
}

impl BaseModule {
    /// A readable name, e.g. `LKneePitch+1°`.
    pub fn name(&self) -> String {
        let sign = if self.step >= 0.0 { '+' } else { '-' };
        format!(
            "{}{sign}{}°",
            self.label,
            format_deg(self.step.abs().to_degrees())
        )
    }
}

fn format_deg(d: f64) -> String {
    if (d - d.round()).abs() < 1e-9 {
        format!("{}", d.round())
    } else {
        format!("{d:.2}")
    }
}

/// The action set of level 1: for each controlled joint, an increase and a decrease.
///
/// Action `2 i` increases joint `i` of the list, action `2 i + 1` decreases it, so
/// the paper's 10 joints give its 20 modules.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseModules {
    modules: Vec<BaseModule>,
}

impl BaseModules {
    /// Modules for `joints` of the robot's `table`, each moving by `step_rad` per call
    /// within its limits.
    pub fn new(table: &JointTable, joints: &[ControlledJoint], step_rad: f64) -> BaseModules {
        let modules = joints
            .iter()
            .flat_map(|c| {
                [1.0, -1.0].map(|s| BaseModule {
                    joint: c.joint,
                    followers: Vec::new(),
                    label: table.name(c.joint).to_owned(),
                    step: s * step_rad,
                    min: c.min,
                    max: c.max,
                })
            })
            .collect();
        BaseModules { modules }
    }

    /// Gives the two modules of `joint` (not a synergy's) a step of `step_rad` per
    /// call instead.
    pub fn with_step(mut self, joint: JointId, step_rad: f64) -> BaseModules {
        for m in &mut self.modules {
            if m.joint == joint && m.followers.is_empty() {
                m.step = m.step.signum() * step_rad;
            }
        }
        self
    }

    /// Adds the lateral-lean synergy (beyond the paper): two modules that move both
    /// AnkleRolls by `step_rad` and both HipRolls by minus as much, so that the pelvis
    /// shifts sideways over flat feet with an upright torso (positive: toward the
    /// left), within `max_rad` of StandInit's zero roll.
    pub fn with_lean(self, legs: &[LegJoints; 2], max_rad: f64, step_rad: f64) -> BaseModules {
        let [left, right] = legs;
        self.with_synergy(
            "Lean",
            left.ankle_roll,
            vec![
                (right.ankle_roll, 1.0),
                (left.hip_roll, -1.0),
                (right.hip_roll, -1.0),
            ],
            step_rad,
            [-max_rad, max_rad],
        )
    }

    /// Adds a synergy's two modules: `lead` up and down by `step_rad` within `[min,
    /// max]` (radians), each follower by its factor times the lead's change.
    fn with_synergy(
        mut self,
        label: &str,
        lead: JointId,
        followers: Vec<(JointId, f64)>,
        step_rad: f64,
        [min, max]: [f64; 2],
    ) -> BaseModules {
        for s in [1.0, -1.0] {
            self.modules.push(BaseModule {
                joint: lead,
                followers: followers.clone(),
                label: label.to_owned(),
                step: s * step_rad,
                min,
                max,
            });
        }
        self
    }

    /// Adds the squat synergy (beyond the paper): two modules that bend both
    /// KneePitches by `2 step_rad` and both HipPitches and AnklePitches by minus half
    /// as much each, so that the torso lowers over flat feet and stays upright (an
    /// upright torso over a flat foot keeps HipPitch + KneePitch + AnklePitch at 0).
    /// The knees stay between `stand_knee_rad` (StandInit's) and `max_rad` more.
    pub fn with_squat(
        self,
        legs: &[LegJoints; 2],
        stand_knee_rad: f64,
        max_rad: f64,
        step_rad: f64,
    ) -> BaseModules {
        let [left, right] = legs;
        self.with_synergy(
            "Squat",
            left.knee_pitch,
            vec![
                (right.knee_pitch, 1.0),
                (left.hip_pitch, -0.5),
                (right.hip_pitch, -0.5),
                (left.ankle_pitch, -0.5),
                (right.ankle_pitch, -0.5),
            ],
            2.0 * step_rad,
            [stand_knee_rad, stand_knee_rad + max_rad],
        )
    }

    /// The lead joints of the modules, each once, in action order, with their limits.
    pub fn lead_joints(&self) -> Vec<(JointId, f64, f64)> {
        let mut out: Vec<(JointId, f64, f64)> = Vec::new();
        for m in &self.modules {
            if !out.iter().any(|(j, _, _)| *j == m.joint) {
                out.push((m.joint, m.min, m.max));
            }
        }
        out
    }

    /// Number of modules (actions).
    pub fn len(&self) -> usize {
        self.modules.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.modules.is_empty()
    }

    /// The module of an action.
    pub fn get(&self, action: usize) -> Option<&BaseModule> {
        self.modules.get(action)
    }

    /// All modules, in action order.
    pub fn iter(&self) -> impl Iterator<Item = &BaseModule> {
        self.modules.iter()
    }

    /// Whether `action` may be called with the current targets: a module at its
    /// joint's limit is masked (1e-9 rad of slack for rounding).
    pub fn allowed(&self, action: usize, targets: &Joints<f64>) -> bool {
        let m = &self.modules[action];
        let next = targets[m.joint] + m.step;
        next >= m.min - 1e-9 && next <= m.max + 1e-9
    }

    /// Applies `action` to the targets (clamped to the module's limits).
    pub fn apply(&self, action: usize, targets: &mut Joints<f64>) {
        let m = &self.modules[action];
        let before = targets[m.joint];
        targets[m.joint] = (before + m.step).clamp(m.min, m.max);
        let change = targets[m.joint] - before;
        for &(j, factor) in &m.followers {
            targets[j] += factor * change;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The six pitch joints of two legs (roll roles point at the knees).
    fn squat_table() -> (JointTable, [LegJoints; 2]) {
        let t = JointTable::new([
            "LHipPitch",
            "LKneePitch",
            "LAnklePitch",
            "RHipPitch",
            "RKneePitch",
            "RAnklePitch",
        ])
        .unwrap();
        let j = |n: String| t.find(&n).unwrap();
        let leg = |side: &str| LegJoints {
            hip_yaw: j(format!("{side}KneePitch")),
            hip_roll: j(format!("{side}KneePitch")),
            hip_pitch: j(format!("{side}HipPitch")),
            knee_pitch: j(format!("{side}KneePitch")),
            ankle_pitch: j(format!("{side}AnklePitch")),
            ankle_roll: j(format!("{side}KneePitch")),
        };
        let legs = [leg("L"), leg("R")];
        (t, legs)
    }

    /// A table of six leg joints and two legs over it (the roles the tests do not
    /// use point at the knee).
    fn table() -> (JointTable, [LegJoints; 2]) {
        let t = JointTable::new([
            "LKneePitch",
            "RAnklePitch",
            "LHipRoll",
            "RHipRoll",
            "LAnkleRoll",
            "RAnkleRoll",
        ])
        .unwrap();
        let j = |n: &str| t.find(n).unwrap();
        let leg = |side: &str| LegJoints {
            hip_yaw: j("LKneePitch"),
            hip_roll: j(&format!("{side}HipRoll")),
            hip_pitch: j("LKneePitch"),
            knee_pitch: j("LKneePitch"),
            ankle_pitch: j("RAnklePitch"),
            ankle_roll: j(&format!("{side}AnkleRoll")),
        };
        let legs = [leg("L"), leg("R")];
        (t, legs)
    }

    #[test]
    fn twenty_modules_for_ten_joints_with_masks_at_the_limits() {
        let (table, legs) = table();
        let joints: Vec<ControlledJoint> = ["LKneePitch", "RAnklePitch"]
            .iter()
            .map(|n| table.find(n).unwrap())
            .map(|joint| ControlledJoint {
                joint,
                min: 0.0,
                max: 2f64.to_radians(),
            })
            .collect();
        let m = BaseModules::new(&table, &joints, 1f64.to_radians());
        assert_eq!(m.len(), 4);
        assert_eq!(m.get(0).unwrap().name(), "LKneePitch+1°");
        assert_eq!(m.get(3).unwrap().name(), "RAnklePitch-1°");
        let mut t = table.splat(0.0);
        assert!(m.allowed(0, &t) && !m.allowed(1, &t));
        m.apply(0, &mut t);
        m.apply(0, &mut t);
        let lean = m
            .clone()
            .with_lean(&legs, 1f64.to_radians(), 1f64.to_radians());
        assert_eq!(lean.len(), 6);
        assert_eq!(lean.get(4).unwrap().name(), "Lean+1°");
        let mut u = table.splat(0.0);
        lean.apply(4, &mut u);
        let j = |n: &str| table.find(n).unwrap();
        assert!((u[j("RAnkleRoll")] - 1f64.to_radians()).abs() < 1e-12);
        assert!((u[j("LHipRoll")] + 1f64.to_radians()).abs() < 1e-12);
        assert!(!lean.allowed(4, &u) && lean.allowed(5, &u));
        let coarse = lean.clone().with_step(j("RAnklePitch"), 5f64.to_radians());
        assert_eq!(coarse.get(2).unwrap().name(), "RAnklePitch+5°");
        assert_eq!(coarse.get(3).unwrap().name(), "RAnklePitch-5°");
        assert_eq!(coarse.get(4), lean.get(4), "a synergy keeps its step");
        assert!((t[j("LKneePitch")].to_degrees() - 2.0).abs() < 1e-9);
        assert!(!m.allowed(0, &t) && m.allowed(1, &t));
    }

    #[test]
    fn the_squat_bends_the_knees_and_keeps_the_torso_upright() {
        let (t, legs) = squat_table();
        let j = |n: &str| t.find(n).unwrap();
        let d = f64::to_radians;
        let m = BaseModules::new(&t, &[], d(1.0)).with_squat(&legs, d(50.0), d(4.0), d(1.0));
        assert_eq!(m.len(), 2);
        assert_eq!(m.get(0).unwrap().name(), "Squat+2°");
        let mut u = t.splat(0.0);
        for side in ["L", "R"] {
            u[j(&format!("{side}HipPitch"))] = d(-20.0);
            u[j(&format!("{side}KneePitch"))] = d(50.0);
            u[j(&format!("{side}AnklePitch"))] = d(-30.0);
        }
        // StandInit's knee is the lower limit: only bending is allowed.
        assert!(m.allowed(0, &u) && !m.allowed(1, &u));
        m.apply(0, &mut u);
        for side in ["L", "R"] {
            let [h, k, a] = ["HipPitch", "KneePitch", "AnklePitch"]
                .map(|n| u[j(&format!("{side}{n}"))].to_degrees());
            assert!((k - 52.0).abs() < 1e-9 && (h + 21.0).abs() < 1e-9 && (a + 31.0).abs() < 1e-9);
            assert!((h + k + a).abs() < 1e-9, "the torso stays upright");
        }
        m.apply(0, &mut u);
        // 4° above StandInit's knee is the upper limit.
        assert!(!m.allowed(0, &u) && m.allowed(1, &u));
    }
}
