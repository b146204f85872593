//! Errors of the levels: a setting that breaks its rule, a pose that cannot be
//! commanded, the simulator failing underneath.

use gait_sim::SimError;

/// Why a task could not be built or a pose not commanded.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    /// A task setting breaks its rule.
    #[error("{field} = {value} {rule}")]
    InvalidField {
        /// The preset field, dotted (`pose.step_deg`).
        field: String,
        /// Its value as written.
        value: String,
        /// The rule it breaks (`must be in (0, 10] degrees`).
        rule: String,
    },
    /// A pose names a joint the robot does not have.
    #[error("pose {pose}: unknown joint {joint:?}")]
    UnknownJoint {
        /// The pose id.
        pose: u8,
        /// The name as written.
        joint: String,
    },
    /// A pose gives no value for a joint.
    #[error("pose {pose}: joint {joint} is missing")]
    MissingJoint {
        /// The pose id.
        pose: u8,
        /// The joint's name.
        joint: String,
    },
    /// A pose gives a joint a value outside the joint's range.
    #[error("pose {pose}: joint_deg.{joint} = {value:.3} is outside [{low:.3}, {high:.3}] {unit}")]
    JointOutOfRange {
        /// The pose id.
        pose: u8,
        /// The joint's name.
        joint: String,
        /// The value as written (degrees, or a hand's opening).
        value: f64,
        /// The range's low end, in the value's unit.
        low: f64,
        /// The range's high end, in the value's unit.
        high: f64,
        /// The unit: `deg`, or `(an opening from 0 to 1)` for a normalised joint.
        unit: &'static str,
    },
    /// A pose gives a joint a value that is not a finite number.
    #[error("pose {pose}: joint {joint} = {value} is not a finite number")]
    NonFiniteJoint {
        /// The pose id.
        pose: u8,
        /// The joint's name.
        joint: String,
        /// The value.
        value: f64,
    },
    /// A pose task's start posture does not stand.
    #[error(
        "pose {pose}: the robot falls on its way from StandInit to its start posture, pose {from}"
    )]
    StartFalls {
        /// The pose learned.
        pose: u8,
        /// The pose it starts from.
        from: u8,
    },
    /// A walk was asked of a library without poses.
    #[error("the pose library has no poses")]
    EmptyLibrary,
    /// The simulator refused a setting.
    #[error(transparent)]
    Sim(#[from] SimError),
}

/// An [`TaskError::InvalidField`].
pub(crate) fn invalid(
    field: impl Into<String>,
    value: impl ToString,
    rule: impl Into<String>,
) -> TaskError {
    TaskError::InvalidField {
        field: field.into(),
        value: value.to_string(),
        rule: rule.into(),
    }
}
