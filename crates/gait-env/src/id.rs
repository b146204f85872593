//! Versioned environment ids.

use std::fmt;

/// A versioned environment id such as `CartPole-v1`.
///
/// The version changes whenever the reward, the observation or the termination
/// of the environment changes, so that results stay comparable by id.
///
/// ```
/// let id = gait_env::EnvId::new("CartPole", 1);
/// assert_eq!(id.to_string(), "CartPole-v1");
/// assert_eq!(gait_env::EnvId::parse("CartPole-v1"), Some(id));
/// assert_eq!(gait_env::EnvId::parse("CartPole"), None);
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct EnvId {
    /// The name without version, e.g. `CartPole`.
    pub name: String,
    /// The version number, e.g. `1`.
    pub version: u32,
}

impl EnvId {
    /// An id from a name and a version.
    pub fn new(name: impl Into<String>, version: u32) -> Self {
        Self {
            name: name.into(),
            version,
        }
    }

    /// Parses `Name-vN`; `None` when the version suffix is missing or invalid.
    pub fn parse(text: &str) -> Option<Self> {
        let (name, version) = text.rsplit_once("-v")?;
        if name.is_empty() {
            return None;
        }
        Some(Self::new(name, version.parse().ok()?))
    }
}

impl fmt::Display for EnvId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}-v{}", self.name, self.version)
    }
}
