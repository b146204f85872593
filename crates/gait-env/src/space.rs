//! Observation and action spaces.

/// A box of `f32` observations: one closed interval per component.
///
/// Bounds may be infinite (CartPole's velocities are unbounded).
#[derive(Debug, Clone, PartialEq)]
pub struct BoxSpace {
    /// Lower bound of each component (observation units).
    pub low: Vec<f32>,
    /// Upper bound of each component (observation units).
    pub high: Vec<f32>,
}

impl BoxSpace {
    /// A box from its bounds; panics if the lengths differ or `low > high`,
    /// which is a programming error in an environment's constructor.
    pub fn new(low: Vec<f32>, high: Vec<f32>) -> Self {
        assert_eq!(low.len(), high.len(), "box bounds of different lengths");
        assert!(
            low.iter().zip(&high).all(|(l, h)| l <= h),
            "box with low > high"
        );
        Self { low, high }
    }

    /// The number of components.
    pub fn dim(&self) -> usize {
        self.low.len()
    }

    /// The first component outside the box or not finite, as `(index, value)`.
    ///
    /// ```
    /// let space = gait_env::BoxSpace::new(vec![-1.0, 0.0], vec![1.0, f32::INFINITY]);
    /// assert_eq!(space.violation(&[0.5, 7.0]), None);
    /// assert_eq!(space.violation(&[1.5, 7.0]), Some((0, 1.5)));
    /// assert!(space.violation(&[0.0, f32::NAN]).is_some());
    /// ```
    pub fn violation(&self, observation: &[f32]) -> Option<(usize, f32)> {
        if observation.len() != self.dim() {
            return Some((observation.len().min(self.dim()), f32::NAN));
        }
        observation
            .iter()
            .zip(self.low.iter().zip(&self.high))
            .position(|(x, (l, h))| !x.is_finite() || x < l || x > h)
            .map(|i| (i, observation[i]))
    }

    /// Whether `observation` has the right length and lies inside the box.
    pub fn contains(&self, observation: &[f32]) -> bool {
        self.violation(observation).is_none()
    }
}

/// Which discrete actions are allowed in the current state.
///
/// Level-1 joint modules are masked at their joint limits; CartPole allows all.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ActionMask {
    allowed: Vec<bool>,
}

impl ActionMask {
    /// All `n` actions allowed.
    pub fn all(n: usize) -> Self {
        Self {
            allowed: vec![true; n],
        }
    }

    /// A mask from one flag per action (`true` = allowed).
    pub fn from_allowed(allowed: Vec<bool>) -> Self {
        Self { allowed }
    }

    /// The number of actions (allowed or not).
    pub fn len(&self) -> usize {
        self.allowed.len()
    }

    /// Whether the action space is empty.
    pub fn is_empty(&self) -> bool {
        self.allowed.is_empty()
    }

    /// Whether `action` is in range and allowed.
    pub fn is_allowed(&self, action: usize) -> bool {
        self.allowed.get(action).copied().unwrap_or(false)
    }

    /// The allowed actions in increasing order.
    pub fn allowed(&self) -> impl Iterator<Item = usize> + '_ {
        self.allowed
            .iter()
            .enumerate()
            .filter_map(|(i, &a)| a.then_some(i))
    }

    /// The number of allowed actions.
    pub fn count_allowed(&self) -> usize {
        self.allowed.iter().filter(|&&a| a).count()
    }

    /// The flags, one per action.
    pub fn as_slice(&self) -> &[bool] {
        &self.allowed
    }
}
