//! The base level: joint-angle modules (paper section 3.2, Table 1).

use gait_robot::{ControlledJoint, JointId, Joints};

/// One joint-angle module: move one joint by `step` radians (positive or negative).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseModule {
    /// The joint it moves.
    pub joint: JointId,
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
            "{}{}{}°",
            self.joint,
            sign,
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
    /// Modules for `joints`, each moving by `step_rad` per call within its limits.
    pub fn new(joints: &[ControlledJoint], step_rad: f64) -> BaseModules {
        let modules = joints
            .iter()
            .flat_map(|c| {
                [1.0, -1.0].map(|s| BaseModule {
                    joint: c.joint,
                    step: s * step_rad,
                    min: c.min,
                    max: c.max,
                })
            })
            .collect();
        BaseModules { modules }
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
        targets[m.joint] = (targets[m.joint] + m.step).clamp(m.min, m.max);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twenty_modules_for_ten_joints_with_masks_at_the_limits() {
        let joints: Vec<ControlledJoint> = [JointId::LKneePitch, JointId::RAnklePitch]
            .iter()
            .map(|&joint| ControlledJoint {
                joint,
                min: 0.0,
                max: 2f64.to_radians(),
            })
            .collect();
        let m = BaseModules::new(&joints, 1f64.to_radians());
        assert_eq!(m.len(), 4);
        assert_eq!(m.get(0).unwrap().name(), "LKneePitch+1°");
        assert_eq!(m.get(3).unwrap().name(), "RAnklePitch-1°");
        let mut t = Joints::splat(0.0);
        assert!(m.allowed(0, &t) && !m.allowed(1, &t));
        m.apply(0, &mut t);
        m.apply(0, &mut t);
        assert!((t[JointId::LKneePitch].to_degrees() - 2.0).abs() < 1e-9);
        assert!(!m.allowed(0, &t) && m.allowed(1, &t));
    }
}
