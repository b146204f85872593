//! Rewards as a sum of named terms.

/// One named part of a reward, e.g. `goal` or `fall`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RewardTerm {
    /// The term's name, stable across versions of an environment.
    pub name: &'static str,
    /// Its value for this step (task units, dimensionless).
    pub value: f32,
}

/// The reward of one step: named terms, logged one by one, and their sum.
///
/// ```
/// use gait_env::Reward;
/// let r = Reward::new().with("goal", 10.0).with("fall", 0.0);
/// assert_eq!(r.total(), 10.0);
/// assert_eq!(r.term("fall"), Some(0.0));
/// ```
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Reward {
    terms: Vec<RewardTerm>,
}

impl Reward {
    /// An empty reward (total 0).
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a term (builder form).
    pub fn with(mut self, name: &'static str, value: f32) -> Self {
        self.terms.push(RewardTerm { name, value });
        self
    }

    /// The terms in the order the environment added them.
    pub fn terms(&self) -> &[RewardTerm] {
        &self.terms
    }

    /// The value of the term called `name`, if present.
    pub fn term(&self, name: &str) -> Option<f32> {
        self.terms.iter().find(|t| t.name == name).map(|t| t.value)
    }

    /// The sum of the terms: the scalar reward the agent learns from.
    pub fn total(&self) -> f32 {
        self.terms.iter().map(|t| t.value).sum()
    }
}
