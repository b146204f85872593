//! Joint names in NAOqi order, and a container indexed by them.

use std::fmt;
use std::ops::{Index, IndexMut};

/// Side of a paired body part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// The robot's left (+y).
    Left,
    /// The robot's right (-y).
    Right,
}

macro_rules! joints {
    ($($variant:ident),+ $(,)?) => {
        /// A joint of the NAO H25, in NAOqi's `Body` order (26 entries, 25 degrees of
        /// freedom: `RHipYawPitch` is driven by the same motor as `LHipYawPitch`).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        #[allow(missing_docs)]
        pub enum JointId { $($variant),+ }

        impl JointId {
            /// Every joint, in NAOqi order.
            pub const ALL: [JointId; JointId::COUNT] = [$(JointId::$variant),+];
            /// Number of joint entries (26).
            pub const COUNT: usize = [$(stringify!($variant)),+].len();

            /// The NAOqi name, for example `"LKneePitch"`.
            pub const fn name(self) -> &'static str {
                match self { $(JointId::$variant => stringify!($variant)),+ }
            }
        }
    };
}

joints!(
    HeadYaw,
    HeadPitch,
    LShoulderPitch,
    LShoulderRoll,
    LElbowYaw,
    LElbowRoll,
    LWristYaw,
    LHand,
    LHipYawPitch,
    LHipRoll,
    LHipPitch,
    LKneePitch,
    LAnklePitch,
    LAnkleRoll,
    RHipYawPitch,
    RHipRoll,
    RHipPitch,
    RKneePitch,
    RAnklePitch,
    RAnkleRoll,
    RShoulderPitch,
    RShoulderRoll,
    RElbowYaw,
    RElbowRoll,
    RWristYaw,
    RHand,
);

impl JointId {
    /// Position in NAOqi order.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Looks a joint up by its NAOqi name.
    ///
    /// ```
    /// use gait_robot::JointId;
    /// assert_eq!(JointId::from_name("RKneePitch"), Some(JointId::RKneePitch));
    /// assert_eq!(JointId::from_name("RKnee"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<JointId> {
        JointId::ALL.iter().copied().find(|j| j.name() == name)
    }

    /// The side of the joint, `None` for the head.
    pub fn side(self) -> Option<Side> {
        match self.name().as_bytes()[0] {
            b'L' => Some(Side::Left),
            b'R' => Some(Side::Right),
            _ => None,
        }
    }

    /// The same joint on the other side (the head joints are their own mirror).
    ///
    /// ```
    /// use gait_robot::JointId;
    /// assert_eq!(JointId::LAnklePitch.mirror(), JointId::RAnklePitch);
    /// assert_eq!(JointId::HeadYaw.mirror(), JointId::HeadYaw);
    /// ```
    pub fn mirror(self) -> JointId {
        let name = self.name();
        let other = match self.side() {
            Some(Side::Left) => format!("R{}", &name[1..]),
            Some(Side::Right) => format!("L{}", &name[1..]),
            None => return self,
        };
        JointId::from_name(&other).expect("every paired joint has a mirror")
    }

    /// Whether mirroring the robot left to right flips the sign of this joint's angle.
    ///
    /// Pitch joints keep their sign; roll and yaw joints change it (NAOqi convention:
    /// `LShoulderRoll` = 15 deg mirrors to `RShoulderRoll` = -15 deg). `HipYawPitch`
    /// keeps its sign because its two axes are already mirrored.
    pub fn mirror_flips_sign(self) -> bool {
        let name = self.name();
        !(name.ends_with("Pitch") || name.ends_with("Hand"))
    }
}

impl fmt::Display for JointId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One value per joint, indexed by [`JointId`]: the only way joint vectors cross an API.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joints<T>(pub [T; JointId::COUNT]);

impl<T: Copy> Joints<T> {
    /// Every joint set to `value`.
    pub fn splat(value: T) -> Self {
        Joints([value; JointId::COUNT])
    }

    /// Builds from a function of the joint.
    pub fn from_fn(mut f: impl FnMut(JointId) -> T) -> Self {
        Joints(JointId::ALL.map(&mut f))
    }

    /// Applies `f` to every value.
    pub fn map<U: Copy>(&self, mut f: impl FnMut(JointId, T) -> U) -> Joints<U> {
        Joints::from_fn(|j| f(j, self[j]))
    }

    /// Iterates over `(joint, value)` in NAOqi order.
    pub fn iter(&self) -> impl Iterator<Item = (JointId, T)> + '_ {
        JointId::ALL.iter().map(move |&j| (j, self[j]))
    }
}

impl<T> Index<JointId> for Joints<T> {
    type Output = T;
    fn index(&self, joint: JointId) -> &T {
        &self.0[joint.index()]
    }
}

impl<T> IndexMut<JointId> for Joints<T> {
    fn index_mut(&mut self, joint: JointId) -> &mut T {
        &mut self.0[joint.index()]
    }
}

/// Serialised as a map from NAOqi name to value, in NAOqi order.
impl<T: serde::Serialize> serde::Serialize for Joints<T> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = s.serialize_map(Some(JointId::COUNT))?;
        for j in JointId::ALL {
            map.serialize_entry(j.name(), &self[j])?;
        }
        map.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_in_naoqi_order() {
        assert_eq!(JointId::COUNT, 26);
        for (i, j) in JointId::ALL.iter().enumerate() {
            assert_eq!(j.index(), i);
            assert_eq!(JointId::from_name(j.name()), Some(*j));
        }
        assert_eq!(JointId::ALL[7], JointId::LHand);
        assert_eq!(JointId::ALL[25], JointId::RHand);
    }

    #[test]
    fn mirror_is_an_involution_and_sign_rule_matches_naoqi() {
        for j in JointId::ALL {
            assert_eq!(j.mirror().mirror(), j);
        }
        assert!(JointId::LShoulderRoll.mirror_flips_sign());
        assert!(JointId::LElbowYaw.mirror_flips_sign());
        assert!(JointId::LAnkleRoll.mirror_flips_sign());
        assert!(!JointId::LHipPitch.mirror_flips_sign());
        assert!(!JointId::LHipYawPitch.mirror_flips_sign());
        assert!(!JointId::LHand.mirror_flips_sign());
    }
}
