//! The robot's joints as data: the joint table a robot description declares, a typed
//! handle into it ([`JointId`]), and a fixed-capacity container indexed by it
//! ([`Joints<T>`]). No joint list of any robot is compiled in.

use std::fmt;
use std::ops::{Index, IndexMut};

/// Side of a paired body part (a foot, a leg), written `left` / `right` in files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// The robot's left (+y).
    Left,
    /// The robot's right (-y).
    Right,
}

impl Side {
    /// Both sides, left first (the order of every per-foot array).
    pub const BOTH: [Side; 2] = [Side::Left, Side::Right];

    /// Its index in per-side arrays: 0 left, 1 right.
    pub fn index(self) -> usize {
        match self {
            Side::Left => 0,
            Side::Right => 1,
        }
    }

    /// Its name as files write it: `left` or `right`.
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }

    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Left => Side::Right,
            Side::Right => Side::Left,
        }
    }
}

/// The most joints a robot description may declare. A capacity, not a robot: it
/// keeps [`Joints<T>`] a plain `Copy` array on the stack (the NAO has 26, the
/// ROBOTIS OP3 20).
pub const MAX_JOINTS: usize = 40;

/// A joint of the robot: its position in the robot's joint table
/// ([`JointTable`], in the order the description lists them). Get one by name
/// with [`JointTable::find`] (or `RobotModel::joint`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JointId(u8);

impl JointId {
    /// The joint at position `index` of a table; `None` past [`MAX_JOINTS`].
    pub fn from_index(index: usize) -> Option<JointId> {
        (index < MAX_JOINTS).then_some(JointId(index as u8))
    }

    /// Position in the robot's joint table.
    pub const fn index(self) -> usize {
        self.0 as usize
    }
}

impl fmt::Display for JointId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "joint #{}", self.0)
    }
}

/// A robot's joints: their names in order, which of them are not angles, and which
/// follow another's motor.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct JointTable {
    names: Vec<String>,
    normalised: Vec<bool>,
    follows: Vec<Option<JointId>>,
}

impl JointTable {
    /// A table of `names` (at most [`MAX_JOINTS`], each once); `None` otherwise.
    ///
    /// ```
    /// use gait_robot::JointTable;
    /// let t = JointTable::new(["hip", "knee"]).unwrap();
    /// let knee = t.find("knee").unwrap();
    /// assert_eq!((knee.index(), t.name(knee)), (1, "knee"));
    /// assert!(t.find("ankle").is_none());
    /// assert!(JointTable::new(["a", "a"]).is_none());
    /// ```
    pub fn new<S: Into<String>>(names: impl IntoIterator<Item = S>) -> Option<JointTable> {
        let names: Vec<String> = names.into_iter().map(Into::into).collect();
        let unique = names
            .iter()
            .enumerate()
            .all(|(i, n)| !names[..i].contains(n));
        (unique && !names.is_empty() && names.len() <= MAX_JOINTS).then(|| JointTable {
            normalised: vec![false; names.len()],
            follows: vec![None; names.len()],
            names,
        })
    }

    /// Marks `joint` as normalised: its value is an opening from 0 to 1 (the NAO's
    /// hands), not an angle.
    pub fn set_normalised(&mut self, joint: JointId) {
        self.normalised[joint.index()] = true;
    }

    /// Makes `joint` follow `leader`'s motor (it has none of its own: the NAO's
    /// RHipYawPitch follows LHipYawPitch).
    pub fn set_follows(&mut self, joint: JointId, leader: JointId) {
        self.follows[joint.index()] = Some(leader);
    }

    /// Number of joints.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Never: a table has at least one joint.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Every joint, in table order.
    pub fn ids(&self) -> impl Iterator<Item = JointId> + use<> {
        (0..self.names.len()).map(|i| JointId(i as u8))
    }

    /// The joint's name in the robot's files.
    pub fn name(&self, joint: JointId) -> &str {
        &self.names[joint.index()]
    }

    /// The joint named `name`.
    pub fn find(&self, name: &str) -> Option<JointId> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| JointId(i as u8))
    }

    /// Whether its value is an opening from 0 to 1 rather than an angle.
    pub fn is_normalised(&self, joint: JointId) -> bool {
        self.normalised[joint.index()]
    }

    /// The joint whose motor drives this one, if it has none of its own.
    pub fn follows(&self, joint: JointId) -> Option<JointId> {
        self.follows[joint.index()]
    }

    /// The joint whose motor drives this one: its leader, or itself.
    pub fn motor_of(&self, joint: JointId) -> JointId {
        self.follows(joint).unwrap_or(joint)
    }

    /// One value for every joint of this table.
    pub fn splat<T: Copy + Default>(&self, value: T) -> Joints<T> {
        Joints::splat(self.len(), value)
    }

    /// Values from a function of the joint, called once per joint in table order.
    pub fn from_fn<T: Copy + Default>(&self, f: impl FnMut(JointId) -> T) -> Joints<T> {
        Joints::from_fn(self.len(), f)
    }
}

/// One value per joint of a robot, indexed by [`JointId`]: the only way joint vectors
/// cross an API. A fixed-capacity array (see [`MAX_JOINTS`]) that holds as many
/// values as its robot has joints.
#[derive(Clone, Copy)]
pub struct Joints<T> {
    len: u8,
    values: [T; MAX_JOINTS],
}

impl<T: Copy + Default> Joints<T> {
    /// `len` joints, each set to `value`.
    ///
    /// # Panics
    /// If `len` exceeds [`MAX_JOINTS`].
    pub fn splat(len: usize, value: T) -> Self {
        assert!(len <= MAX_JOINTS, "{len} joints: at most {MAX_JOINTS}");
        let mut values = [T::default(); MAX_JOINTS];
        values[..len].fill(value);
        Joints {
            len: len as u8,
            values,
        }
    }

    /// `len` joints from a function of the joint, called once per joint in order.
    ///
    /// # Panics
    /// If `len` exceeds [`MAX_JOINTS`].
    pub fn from_fn(len: usize, mut f: impl FnMut(JointId) -> T) -> Self {
        assert!(len <= MAX_JOINTS, "{len} joints: at most {MAX_JOINTS}");
        let mut values = [T::default(); MAX_JOINTS];
        for (i, v) in values[..len].iter_mut().enumerate() {
            *v = f(JointId(i as u8));
        }
        Joints {
            len: len as u8,
            values,
        }
    }

    /// Applies `f` to every value.
    pub fn map<U: Copy + Default>(&self, mut f: impl FnMut(JointId, T) -> U) -> Joints<U> {
        Joints::from_fn(self.len(), |j| f(j, self[j]))
    }
}

impl<T> Joints<T> {
    /// Number of joints.
    pub fn len(&self) -> usize {
        self.len as usize
    }

    /// Never for a robot's joints.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Every joint, in table order.
    pub fn ids(&self) -> impl Iterator<Item = JointId> + use<T> {
        (0..self.len).map(JointId)
    }

    /// The values in table order.
    pub fn as_slice(&self) -> &[T] {
        &self.values[..self.len()]
    }
}

impl<T: Copy> Joints<T> {
    /// Iterates over `(joint, value)` in table order.
    pub fn iter(&self) -> impl Iterator<Item = (JointId, T)> + '_ {
        self.as_slice()
            .iter()
            .enumerate()
            .map(|(i, &v)| (JointId(i as u8), v))
    }
}

impl<T> Index<JointId> for Joints<T> {
    type Output = T;
    fn index(&self, joint: JointId) -> &T {
        &self.values[..self.len as usize][joint.index()]
    }
}

impl<T> IndexMut<JointId> for Joints<T> {
    fn index_mut(&mut self, joint: JointId) -> &mut T {
        &mut self.values[..self.len as usize][joint.index()]
    }
}

impl<T: PartialEq> PartialEq for Joints<T> {
    fn eq(&self, other: &Self) -> bool {
        self.as_slice() == other.as_slice()
    }
}

impl<T: fmt::Debug> fmt::Debug for Joints<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.as_slice()).finish()
    }
}

/// Serialised as the list of values in table order (the names are the robot's:
/// `RobotModel::joint_map` gives a map by name).
impl<T: serde::Serialize> serde::Serialize for Joints<T> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_finds_its_joints_in_order() {
        let mut t = JointTable::new(["a", "b", "c"]).unwrap();
        let (a, c) = (t.find("a").unwrap(), t.find("c").unwrap());
        t.set_follows(c, a);
        t.set_normalised(a);
        assert_eq!(
            t.ids().map(|j| t.name(j)).collect::<Vec<_>>(),
            ["a", "b", "c"]
        );
        assert_eq!((t.motor_of(c), t.motor_of(a)), (a, a));
        assert!(t.is_normalised(a) && !t.is_normalised(c));
        assert!(JointTable::new(Vec::<String>::new()).is_none());
        assert!(JointTable::new((0..=MAX_JOINTS).map(|i| i.to_string())).is_none());
    }

    #[test]
    fn joints_hold_as_many_values_as_their_table() {
        let t = JointTable::new(["a", "b"]).unwrap();
        let mut v = t.from_fn(|j| j.index() as f64);
        assert_eq!(v.as_slice(), [0.0, 1.0]);
        v[t.find("b").unwrap()] = 5.0;
        assert_eq!(v.map(|_, x| x * 2.0).as_slice(), [0.0, 10.0]);
        assert_eq!(v, Joints::from_fn(2, |j| [0.0, 5.0][j.index()]));
        assert_eq!(serde_json::to_string(&v).unwrap(), "[0.0,5.0]");
    }

    #[test]
    #[should_panic]
    fn a_joint_past_the_table_is_refused() {
        let v = Joints::splat(2, 0.0);
        let _ = v[JointId::from_index(2).unwrap()];
    }
}
