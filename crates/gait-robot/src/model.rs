//! The robot description: TOML settings checked against the MJCF model.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::mjcf::{MjcfSummary, read_mjcf};
use crate::{FsrLayout, JointId, JointTable, Joints, RobotError, Side};

/// The six joints of one leg by role, hip to ankle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LegJoints {
    /// Hip yaw (the NAO's HipYawPitch, about its tilted axis).
    pub hip_yaw: JointId,
    /// Hip roll.
    pub hip_roll: JointId,
    /// Hip pitch.
    pub hip_pitch: JointId,
    /// Knee pitch.
    pub knee_pitch: JointId,
    /// Ankle pitch.
    pub ankle_pitch: JointId,
    /// Ankle roll.
    pub ankle_roll: JointId,
}

impl LegJoints {
    /// The roles' names as files write them (`[legs.left]`), in chain order.
    pub const ROLES: [&'static str; 6] = [
        "hip_yaw",
        "hip_roll",
        "hip_pitch",
        "knee_pitch",
        "ankle_pitch",
        "ankle_roll",
    ];

    /// The joint of the role named `role` ([`LegJoints::ROLES`]).
    pub fn by_role(&self, role: &str) -> Option<JointId> {
        let i = Self::ROLES.iter().position(|r| *r == role)?;
        Some(self.chain()[i])
    }

    /// The six joints in chain order, hip to ankle.
    pub fn chain(&self) -> [JointId; 6] {
        [
            self.hip_yaw,
            self.hip_roll,
            self.hip_pitch,
            self.knee_pitch,
            self.ankle_pitch,
            self.ankle_roll,
        ]
    }
}

/// How a leg's hip yaw axis stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HipYawAxis {
    /// Tilted 45° inward in the y-z plane, `(0, √½, ∓√½)` (the NAO's HipYawPitch);
    /// written `tilted_45`.
    #[serde(rename = "tilted_45")]
    Tilted45,
    /// Along the torso's z axis (most bipeds: a hip yaw per leg).
    Vertical,
}

/// Link lengths of a leg, metres, and its hip yaw axis: what a walking engine's
/// inverse kinematics needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegGeometry {
    /// Torso origin to hip joints, along -z, metres (NAO HipOffsetZ, 0.085).
    pub hip_offset_z: f64,
    /// Torso origin to each hip joint, along ±y, metres (NAO HipOffsetY, 0.050).
    pub hip_offset_y: f64,
    /// Hip to knee, metres (NAO ThighLength, 0.100).
    pub thigh: f64,
    /// Knee to ankle, metres (NAO TibiaLength, 0.1029).
    pub tibia: f64,
    /// Ankle to sole plane, metres (NAO FootHeight, 0.04519).
    pub foot_height: f64,
    /// The hip yaw axis.
    pub hip_yaw_axis: HipYawAxis,
}

/// How the robot's body stands while a walking engine walks it: what the engine's
/// `normal` and `fast` walks take from the robot file (`[walk]`), everything else
/// being the walk's own settings.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkBody {
    /// Lateral distance between the two ankles while walking, metres.
    pub foot_separation_m: f64,
    /// Height of the torso frame origin above the floor while walking, metres.
    pub torso_height_m: f64,
    /// Whole-body centre of mass ahead of the torso origin, metres (taken as constant).
    pub com_offset_x_m: f64,
    /// Whole-body centre of mass above the torso origin (negative: below), metres.
    pub com_offset_z_m: f64,
    /// Planned ZMP under a foot, ahead of its ankle, metres (the centre of its force
    /// sensors).
    pub zmp_offset_x_m: f64,
}

/// A joint the learner may move, with the limits of the paper's Table 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlledJoint {
    /// The joint.
    pub joint: JointId,
    /// Lowest angle the base modules may command, radians.
    pub min: f64,
    /// Highest angle the base modules may command, radians.
    pub max: f64,
}

/// The two chest sonars.
#[derive(Debug, Clone, PartialEq)]
pub struct SonarSpec {
    /// MJCF sites of the left and right transducer (position and beam axis = site x).
    pub sites: [String; 2],
    /// Below this distance the sensor gives no distance; it reads this value. Metres.
    pub min_range_m: f64,
    /// Farthest echo it reports, metres; farther (or no echo) reads `no_echo_m`.
    pub max_range_m: f64,
    /// What the sensor reads when nothing is within range, metres.
    pub no_echo_m: f64,
    /// Full opening angle of the sound cone, degrees at the edge, radians here.
    pub cone: f64,
    /// Reading resolution, metres (readings are rounded to it).
    pub resolution_m: f64,
}

/// The inertial unit.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuSpec {
    /// MJCF site of the inertial board (its frame is the torso frame).
    pub site: String,
    /// Name of the MJCF gyro sensor.
    pub gyro: String,
    /// Name of the MJCF accelerometer sensor.
    pub accelerometer: String,
}

/// A robot: its MJCF file and everything the MJCF cannot hold.
#[derive(Debug, Clone)]
pub struct RobotModel {
    /// The joints: names in the robot's order, normalised joints, couplings.
    pub joints: JointTable,
    /// Human name, for example "NAO H25 V5".
    pub name: String,
    /// The TOML file this was read from.
    pub toml_path: PathBuf,
    /// The MJCF model file (absolute or relative to the working directory).
    pub mjcf_path: PathBuf,
    /// The free-floating body whose pose is the robot's pose.
    pub torso_body: String,
    /// Joint ranges from the MJCF, radians `[lower, upper]`.
    pub joint_range: Joints<[f64; 2]>,
    /// The `StandInit` posture, radians.
    pub stand_init: Joints<f64>,
    /// The joints of the paper's Table 1, in its order.
    pub controlled: Vec<ControlledJoint>,
    /// The legs' joints by role, left then right.
    pub legs: [LegJoints; 2],
    /// The legs' link lengths, for a walking engine's inverse kinematics.
    pub leg_geometry: LegGeometry,
    /// The joints the fall module's collection episodes move at random, in table
    /// order.
    pub fall_data_moved: Vec<JointId>,
    /// FSR layout of the left and the right foot (ankle frame).
    pub fsr: [FsrLayout; 2],
    /// MJCF geoms of the left and the right sole (one or more boxes each: their union
    /// is the sole; the force sensors share the contact force of all of them).
    pub sole_geoms: [Vec<String>; 2],
    /// MJCF bodies of the left and the right foot (the AnkleRoll link).
    pub foot_bodies: [String; 2],
    /// Saturation of one FSR, newtons (data sheet: 25 N).
    pub fsr_max_n: f64,
    /// A foot carrying less than this has no ZMP, newtons.
    pub fsr_min_contact_n: f64,
    /// Factors `[across, along]` on the pose targets' ZMP regions: the paper's regions
    /// are drawn on the NAO's sole, and a robot with another sole scales them to its
    /// own (`[fsr] pose_region_scale`; `[1, 1]`, the NAO's, when absent).
    pub pose_region_scale: [f64; 2],
    /// The sonars.
    pub sonar: SonarSpec,
    /// The inertial unit.
    pub imu: ImuSpec,
    /// Ground-truth fall rule: torso origin below this height, metres.
    pub fall_torso_height_m: f64,
    /// Ground-truth fall rule: torso tilt (from vertical) above this, radians.
    pub fall_tilt: f64,
    /// How a walking engine stands the body (`[walk]`); `None` when the file has no
    /// such section (the engine's `normal` and `fast` walks then refuse the robot).
    pub walk: Option<WalkBody>,
    /// The bodies whose origins are the hands (left, right), for gestures (`[arms]
    /// hand_bodies`); `None` when the file names none (the hello gesture then refuses
    /// the robot).
    pub hand_bodies: Option<[String; 2]>,
    /// The robot's left-right mirror image (`[mirror]`); `None` when the file has
    /// none (a learned activity then cannot be mirrored on it).
    pub mirror: Option<Mirror>,
}

/// A robot's left-right mirror image: for each joint, the joint that plays its part
/// on the other side (itself on the midline) and the sign its angle takes there.
///
/// The pairs come from the robot TOML's `[mirror] pairs`; each sign from the MJCF
/// axes: mirroring the world in its sagittal plane (y to -y) takes a turn about the
/// axis `a` by θ to a turn about `(-a_x, a_y, -a_z)` by θ, so a joint's mirror image
/// keeps its angle when its twin turns about that axis and negates it when about the
/// opposite one (a pitch joint keeps its sign, a roll or yaw joint changes it, the
/// NAO's tilted HipYawPitch keeps it). A normalised joint (a hand's opening) keeps
/// its value.
#[derive(Debug, Clone, PartialEq)]
pub struct Mirror {
    image: Vec<(JointId, f64)>,
    /// `(follower, leader)` of each coupling: a follower holds its leader's value,
    /// whatever a vector says of it (a pose stores it as it likes).
    couplings: Vec<(JointId, JointId)>,
}

impl Mirror {
    /// The joint that mirrors `joint`, and the sign its angle takes there.
    pub fn image(&self, joint: JointId) -> (JointId, f64) {
        self.image[joint.index()]
    }

    /// The mirror image of a joint vector: each joint's value moved to its twin,
    /// its sign as [`Mirror::image`] says. A joint that follows another's motor
    /// (`[[coupling]]`) is read as its leader's value, as the servos hold it, before
    /// and after: the NAO's RHipYawPitch, whatever a pose stores for it, takes the
    /// LHipYawPitch's angle, and the mirror image's LHipYawPitch the right one's.
    /// Applied twice, it gives the vector back, its followers set to their leaders.
    ///
    /// ```
    /// # let robot = gait_robot::RobotModel::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/nao/nao.toml")).unwrap();
    /// let mirror = robot.mirror.as_ref().unwrap();
    /// let (l, r) = (robot.joint("LHipRoll").unwrap(), robot.joint("RHipRoll").unwrap());
    /// let mut t = robot.stand_init;
    /// t[l] = 0.2;
    /// let m = mirror.apply(&t);
    /// assert_eq!(m[r], -0.2);
    /// assert_eq!(mirror.apply(&m), t);
    /// assert_eq!(mirror.apply(&robot.stand_init), robot.stand_init);
    /// // The right HipYawPitch follows the left one's motor, whatever is stored for it.
    /// let (yl, yr) = (robot.joint("LHipYawPitch").unwrap(), robot.joint("RHipYawPitch").unwrap());
    /// t[yl] = -0.2;
    /// t[yr] = 0.0;
    /// let m = mirror.apply(&t);
    /// assert_eq!((m[yl], m[yr]), (-0.2, -0.2));
    /// ```
    pub fn apply(&self, values: &Joints<f64>) -> Joints<f64> {
        let held = self.held(values);
        let mut out = held;
        for (j, v) in held.iter() {
            let (twin, sign) = self.image(j);
            out[twin] = sign * v;
        }
        self.held(&out)
    }

    /// `values` with each follower set to its leader's value.
    fn held(&self, values: &Joints<f64>) -> Joints<f64> {
        let mut out = *values;
        for &(follower, leader) in &self.couplings {
            out[follower] = out[leader];
        }
        out
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MirrorSection {
    pairs: Vec<[String; 2]>,
}

/// The mirror of the robot file's `[mirror] pairs`, signs from the MJCF axes.
fn mirror_of(
    section: &MirrorSection,
    joints: &JointTable,
    mjcf: &MjcfSummary,
    toml_path: &Path,
    mjcf_path: &Path,
) -> Result<Mirror, RobotError> {
    let mut image: Vec<Option<JointId>> = vec![None; joints.len()];
    for (i, pair) in section.pairs.iter().enumerate() {
        let mut ids = [JointId::from_index(0).expect("a robot has joints"); 2];
        for (k, name) in pair.iter().enumerate() {
            ids[k] = joints.find(name).ok_or_else(|| RobotError::UnknownJoint {
                path: toml_path.to_owned(),
                element: format!("mirror.pairs[{i}][{k}]"),
                name: name.clone(),
            })?;
        }
        let [a, b] = ids;
        if a == b || image[a.index()].is_some() || image[b.index()].is_some() {
            return Err(RobotError::Invalid {
                path: toml_path.to_owned(),
                element: format!("mirror.pairs[{i}]"),
                value: format!("{pair:?}"),
                reason: "a pair names two joints, and a joint is in one pair at most (a joint \
                         in none mirrors itself)"
                    .to_owned(),
            });
        }
        image[a.index()] = Some(b);
        image[b.index()] = Some(a);
    }
    let image = joints
        .ids()
        .map(|j| {
            let twin = image[j.index()].unwrap_or(j);
            if joints.is_normalised(j) || joints.is_normalised(twin) {
                return Ok((twin, 1.0));
            }
            // MJCF's default axis is z.
            let axis = |name: &str| {
                mjcf.joint(name)
                    .and_then(|m| m.axis)
                    .unwrap_or([0.0, 0.0, 1.0])
            };
            let (a, t) = (axis(joints.name(j)), axis(joints.name(twin)));
            let norm = |v: [f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
            let mirrored = [-a[0], a[1], -a[2]];
            let dot = t.iter().zip(mirrored).map(|(x, y)| x * y).sum::<f64>() / (norm(a) * norm(t));
            if (dot.abs() - 1.0).abs() > 1e-6 {
                let fmt = |v: [f64; 3]| format!("{:.4} {:.4} {:.4}", v[0], v[1], v[2]);
                return Err(RobotError::Invalid {
                    path: mjcf_path.to_owned(),
                    element: format!("<joint name=\"{}\"> axis", joints.name(twin)),
                    value: fmt(t),
                    reason: format!(
                        "as the mirror image of {} (axis {}), it must turn about {} or its \
                         opposite",
                        joints.name(j),
                        fmt(a),
                        fmt(mirrored)
                    ),
                });
            }
            Ok((twin, dot.signum()))
        })
        .collect::<Result<_, _>>()?;
    let couplings = joints
        .ids()
        .filter_map(|j| joints.follows(j).map(|leader| (j, leader)))
        .collect();
    Ok(Mirror { image, couplings })
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotFile {
    robot: RobotSection,
    joints: JointsSection,
    #[serde(default)]
    coupling: Vec<CouplingEntry>,
    legs: LegsSection,
    fall_data: FallDataSection,
    stand_init_deg: BTreeMap<String, f64>,
    controlled: Vec<ControlledEntry>,
    fsr: FsrSection,
    sonar: SonarSection,
    imu: ImuSection,
    ground_truth: GroundTruthSection,
    #[serde(default)]
    walk: Option<WalkBody>,
    #[serde(default)]
    arms: Option<ArmsSection>,
    #[serde(default)]
    mirror: Option<MirrorSection>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ArmsSection {
    hand_bodies: [String; 2],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotSection {
    name: String,
    mjcf: PathBuf,
    torso_body: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JointsSection {
    order: Vec<String>,
    #[serde(default)]
    normalised: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CouplingEntry {
    joint: String,
    follows: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LegEntry {
    hip_yaw: String,
    hip_roll: String,
    hip_pitch: String,
    knee_pitch: String,
    ankle_pitch: String,
    ankle_roll: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LegsSection {
    left: LegEntry,
    right: LegEntry,
    geometry: LegGeometryEntry,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LegGeometryEntry {
    hip_offset_z_m: f64,
    hip_offset_y_m: f64,
    thigh_m: f64,
    tibia_m: f64,
    foot_height_m: f64,
    hip_yaw_axis: HipYawAxis,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FallDataSection {
    moved: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ControlledEntry {
    joint: String,
    min_deg: f64,
    max_deg: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FsrSection {
    max_n: f64,
    min_contact_n: f64,
    sole_geoms: [SoleGeoms; 2],
    foot_bodies: [String; 2],
    left_mm: [[f64; 2]; 4],
    right_mm: [[f64; 2]; 4],
    #[serde(default = "unscaled")]
    pose_region_scale: [f64; 2],
}

fn unscaled() -> [f64; 2] {
    [1.0, 1.0]
}

/// A sole in the TOML: one geom's name, or a list of the boxes whose union it is.
#[derive(Deserialize)]
#[serde(untagged)]
enum SoleGeoms {
    One(String),
    Many(Vec<String>),
}

impl SoleGeoms {
    fn into_vec(self) -> Vec<String> {
        match self {
            SoleGeoms::One(name) => vec![name],
            SoleGeoms::Many(names) => names,
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SonarSection {
    sites: [String; 2],
    min_range_m: f64,
    max_range_m: f64,
    no_echo_m: f64,
    cone_deg: f64,
    resolution_m: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ImuSection {
    site: String,
    gyro: String,
    accelerometer: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GroundTruthSection {
    fall_torso_height_m: f64,
    fall_tilt_deg: f64,
}

impl RobotModel {
    /// The joint named `name` in the robot's files.
    pub fn joint(&self, name: &str) -> Option<JointId> {
        self.joints.find(name)
    }

    /// `targets` with each joint clamped to its range: what the servos are commanded
    /// when these targets are set.
    ///
    /// ```
    /// # let robot = gait_robot::RobotModel::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/nao/nao.toml")).unwrap();
    /// let knee = robot.joint("LKneePitch").unwrap();
    /// let mut t = robot.stand_init;
    /// t[knee] = 10.0;
    /// assert_eq!(robot.clamped(&t)[knee], robot.joint_range[knee][1]);
    /// assert_eq!(robot.clamped(&robot.stand_init), robot.stand_init);
    /// ```
    pub fn clamped(&self, targets: &Joints<f64>) -> Joints<f64> {
        targets.map(|j, v| v.clamp(self.joint_range[j][0], self.joint_range[j][1]))
    }

    /// The joint named `name`, or the leg joint of a role written `SIDE.ROLE`
    /// (`left.hip_pitch`, `right.knee_pitch`; roles as in `[legs.left]`), so that a
    /// preset can name leg joints on any robot.
    ///
    /// ```
    /// # let robot = gait_robot::RobotModel::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/nao/nao.toml")).unwrap();
    /// assert_eq!(robot.joint_or_role("right.knee_pitch"), robot.joint("RKneePitch"));
    /// assert_eq!(robot.joint_or_role("LHipRoll"), robot.joint("LHipRoll"));
    /// assert_eq!(robot.joint_or_role("left.elbow"), None);
    /// ```
    pub fn joint_or_role(&self, name: &str) -> Option<JointId> {
        if let Some(j) = self.joint(name) {
            return Some(j);
        }
        let (side, role) = name.split_once('.')?;
        let side = Side::BOTH.into_iter().find(|s| s.name() == side)?;
        self.leg(side).by_role(role)
    }

    /// The joint's name in the robot's files.
    pub fn joint_name(&self, joint: JointId) -> &str {
        self.joints.name(joint)
    }

    /// One leg's joints.
    pub fn leg(&self, side: Side) -> &LegJoints {
        &self.legs[side.index()]
    }

    /// A joint vector as a map by name, for files and JSON.
    pub fn joint_map<T: Copy>(&self, values: &Joints<T>) -> BTreeMap<String, T> {
        values
            .iter()
            .map(|(j, v)| (self.joint_name(j).to_owned(), v))
            .collect()
    }

    /// Reads a robot TOML and the MJCF it names (relative to the TOML's folder), and
    /// checks them against each other: every [`JointId`] must be an MJCF joint, every
    /// Table 1 limit and `StandInit` value must lie inside the MJCF range, every named
    /// site must exist.
    pub fn load(toml_path: impl AsRef<Path>) -> Result<RobotModel, RobotError> {
        let toml_path = toml_path.as_ref();
        let text = std::fs::read_to_string(toml_path).map_err(|source| RobotError::Io {
            path: toml_path.to_owned(),
            source,
        })?;
        let file: RobotFile = toml::from_str(&text).map_err(|e| RobotError::Toml {
            path: toml_path.to_owned(),
            message: e.to_string(),
        })?;
        let dir = toml_path.parent().unwrap_or(Path::new("."));
        let mjcf_path = dir.join(&file.robot.mjcf);
        let mjcf = read_mjcf(&mjcf_path)?;
        build(file, toml_path, mjcf_path, &mjcf)
    }
}

/// The axis a leg joint of `role` turns about, in the torso frame at the zero pose,
/// for a positive angle: every code path that moves a leg by role (the walking
/// engine's kinematics, the lateral-lean synergy, the fall data's leans) assumes it.
fn role_axis(role: &str, side: Side, hip_yaw: HipYawAxis) -> [f64; 3] {
    let h = std::f64::consts::FRAC_1_SQRT_2;
    match (role, hip_yaw) {
        ("hip_yaw", HipYawAxis::Tilted45) => match side {
            Side::Left => [0.0, h, -h],
            Side::Right => [0.0, h, h],
        },
        ("hip_yaw", HipYawAxis::Vertical) => [0.0, 0.0, 1.0],
        ("hip_roll" | "ankle_roll", _) => [1.0, 0.0, 0.0],
        _ => [0.0, 1.0, 0.0],
    }
}

/// Each leg joint's MJCF axis must be its role's ([`role_axis`]); the message says
/// which joint and how to fix the file.
fn check_leg_axes(
    legs: &[LegJoints; 2],
    hip_yaw: HipYawAxis,
    joints: &JointTable,
    mjcf: &MjcfSummary,
    mjcf_path: &Path,
) -> Result<(), RobotError> {
    for side in Side::BOTH {
        for (role, j) in LegJoints::ROLES.iter().zip(legs[side.index()].chain()) {
            let name = joints.name(j);
            // MJCF's default axis is z.
            let axis = mjcf
                .joint(name)
                .and_then(|m| m.axis)
                .unwrap_or([0.0, 0.0, 1.0]);
            let want = role_axis(role, side, hip_yaw);
            if axis.iter().zip(want).any(|(a, w)| (a - w).abs() > 1e-6) {
                let fmt = |v: [f64; 3]| format!("{:.4} {:.4} {:.4}", v[0], v[1], v[2]);
                return Err(RobotError::Invalid {
                    path: mjcf_path.to_owned(),
                    element: format!("<joint name=\"{name}\"> axis"),
                    value: fmt(axis),
                    reason: format!(
                        "the {} leg's {role} must turn about {} (a positive angle moves both \
                         legs alike); turn the axis round and negate its range",
                        side.name(),
                        fmt(want)
                    ),
                });
            }
        }
    }
    Ok(())
}

fn deg(x: f64) -> f64 {
    x.to_radians()
}

fn build(
    file: RobotFile,
    toml_path: &Path,
    mjcf_path: PathBuf,
    mjcf: &MjcfSummary,
) -> Result<RobotModel, RobotError> {
    let tp = || toml_path.to_owned();
    let mut joints =
        JointTable::new(file.joints.order.iter().cloned()).ok_or_else(|| RobotError::Invalid {
            path: tp(),
            element: "joints.order".to_owned(),
            value: format!("{} names", file.joints.order.len()),
            reason: format!(
                "must name 1 to {} joints, each once",
                crate::joint::MAX_JOINTS
            ),
        })?;
    let find = |element: String, name: &str, joints: &JointTable| {
        joints.find(name).ok_or_else(|| RobotError::UnknownJoint {
            path: tp(),
            element,
            name: name.to_owned(),
        })
    };
    for (i, name) in file.joints.normalised.iter().enumerate() {
        let j = find(format!("joints.normalised[{i}]"), name, &joints)?;
        joints.set_normalised(j);
    }
    for (i, c) in file.coupling.iter().enumerate() {
        let j = find(format!("coupling[{i}].joint"), &c.joint, &joints)?;
        let leader = find(format!("coupling[{i}].follows"), &c.follows, &joints)?;
        // One level of coupling: a leader with a motor, a follower followed by none.
        let leads = joints.ids().any(|k| joints.follows(k) == Some(j));
        if j == leader || joints.follows(leader).is_some() || joints.follows(j).is_some() || leads {
            return Err(RobotError::Invalid {
                path: tp(),
                element: format!("coupling[{i}].follows"),
                value: c.follows.clone(),
                reason: "must be another joint with a motor of its own, and the joint may follow \
                         only one and be followed by none"
                    .to_owned(),
            });
        }
        joints.set_follows(j, leader);
    }
    let leg = |side: &str, e: &LegEntry| -> Result<LegJoints, RobotError> {
        let f = |role: &str, name: &str| find(format!("legs.{side}.{role}"), name, &joints);
        Ok(LegJoints {
            hip_yaw: f("hip_yaw", &e.hip_yaw)?,
            hip_roll: f("hip_roll", &e.hip_roll)?,
            hip_pitch: f("hip_pitch", &e.hip_pitch)?,
            knee_pitch: f("knee_pitch", &e.knee_pitch)?,
            ankle_pitch: f("ankle_pitch", &e.ankle_pitch)?,
            ankle_roll: f("ankle_roll", &e.ankle_roll)?,
        })
    };
    let legs = [
        leg("left", &file.legs.left)?,
        leg("right", &file.legs.right)?,
    ];
    let moved: Vec<JointId> = file
        .fall_data
        .moved
        .iter()
        .enumerate()
        .map(|(i, n)| find(format!("fall_data.moved[{i}]"), n, &joints))
        .collect::<Result<_, _>>()?;
    // In table order, whatever order the file lists them in.
    let fall_data_moved: Vec<JointId> = joints.ids().filter(|j| moved.contains(j)).collect();
    let g = &file.legs.geometry;
    let geometry = [
        ("legs.geometry.hip_offset_z_m", g.hip_offset_z_m),
        ("legs.geometry.hip_offset_y_m", g.hip_offset_y_m),
        ("legs.geometry.thigh_m", g.thigh_m),
        ("legs.geometry.tibia_m", g.tibia_m),
        ("legs.geometry.foot_height_m", g.foot_height_m),
    ];
    for (element, v) in geometry {
        if !(v.is_finite() && v > 0.0 && v < 10.0) {
            return Err(RobotError::Invalid {
                path: tp(),
                element: element.to_owned(),
                value: v.to_string(),
                reason: "must be a length in (0, 10) m".to_owned(),
            });
        }
    }
    let leg_geometry = LegGeometry {
        hip_offset_z: g.hip_offset_z_m,
        hip_offset_y: g.hip_offset_y_m,
        thigh: g.thigh_m,
        tibia: g.tibia_m,
        foot_height: g.foot_height_m,
        hip_yaw_axis: g.hip_yaw_axis,
    };
    let mut joint_range = joints.splat([0.0, 0.0]);
    for j in joints.ids() {
        let name = joints.name(j);
        let mj = mjcf.joint(name).ok_or_else(|| RobotError::MissingJoint {
            path: mjcf_path.clone(),
            joint: name.to_owned(),
        })?;
        joint_range[j] = mj.range.ok_or_else(|| RobotError::Mjcf {
            path: mjcf_path.clone(),
            message: format!("<joint name=\"{name}\"> has no range"),
        })?;
    }
    let check_in_range = |element: String, joint: JointId, value: f64| -> Result<(), RobotError> {
        let [lo, hi] = joint_range[joint];
        // 1e-6 rad of slack: the data sheet's degree and radian columns round differently.
        if value < lo - 1e-6 || value > hi + 1e-6 {
            return Err(RobotError::OutOfRange {
                path: toml_path.to_owned(),
                element,
                joint: joints.name(joint).to_owned(),
                value_deg: value.to_degrees(),
                lower_deg: lo.to_degrees(),
                upper_deg: hi.to_degrees(),
            });
        }
        Ok(())
    };

    let mut stand = joints.splat(f64::NAN);
    for (name, &value) in &file.stand_init_deg {
        let j = find("stand_init_deg".to_owned(), name, &joints)?;
        let rad = if joints.is_normalised(j) {
            value
        } else {
            deg(value)
        };
        check_in_range(format!("stand_init_deg.{name}"), j, rad)?;
        stand[j] = rad;
    }
    if let Some((j, _)) = stand.iter().find(|(_, v)| v.is_nan()) {
        return Err(RobotError::Invalid {
            path: tp(),
            element: format!("stand_init_deg.{}", joints.name(j)),
            value: "(missing)".to_owned(),
            reason: "every joint needs a StandInit value".to_owned(),
        });
    }

    let mut controlled = Vec::new();
    for (i, c) in file.controlled.iter().enumerate() {
        let j = find(format!("controlled[{i}].joint"), &c.joint, &joints)?;
        if c.min_deg >= c.max_deg {
            return Err(RobotError::Invalid {
                path: tp(),
                element: format!("controlled[{i}].min_deg"),
                value: c.min_deg.to_string(),
                reason: format!("must be below max_deg = {}", c.max_deg),
            });
        }
        check_in_range(format!("controlled[{i}].min_deg"), j, deg(c.min_deg))?;
        check_in_range(format!("controlled[{i}].max_deg"), j, deg(c.max_deg))?;
        controlled.push(ControlledJoint {
            joint: j,
            min: deg(c.min_deg),
            max: deg(c.max_deg),
        });
    }

    let has_site = |s: &str| mjcf.sites.iter().any(|x| x == s);
    let site_names = file.sonar.sites.iter().chain([&file.imu.site]);
    for (k, s) in site_names.enumerate() {
        if !has_site(s) {
            let element = if k < 2 {
                format!("sonar.sites[{k}]")
            } else {
                "imu.site".to_owned()
            };
            return Err(RobotError::Invalid {
                path: tp(),
                element,
                value: s.clone(),
                reason: format!("no such site in {}", mjcf_path.display()),
            });
        }
    }
    let positive = |element: &str, v: f64| -> Result<(), RobotError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(RobotError::Invalid {
                path: toml_path.to_owned(),
                element: element.to_owned(),
                value: v.to_string(),
                reason: "must be a positive number".to_owned(),
            })
        }
    };
    positive("fsr.max_n", file.fsr.max_n)?;
    positive("fsr.min_contact_n", file.fsr.min_contact_n)?;
    positive("fsr.pose_region_scale[0]", file.fsr.pose_region_scale[0])?;
    positive("fsr.pose_region_scale[1]", file.fsr.pose_region_scale[1])?;
    positive("sonar.min_range_m", file.sonar.min_range_m)?;
    positive("sonar.cone_deg", file.sonar.cone_deg)?;
    positive("sonar.resolution_m", file.sonar.resolution_m)?;
    positive(
        "ground_truth.fall_torso_height_m",
        file.ground_truth.fall_torso_height_m,
    )?;
    positive(
        "ground_truth.fall_tilt_deg",
        file.ground_truth.fall_tilt_deg,
    )?;
    if file.sonar.max_range_m <= file.sonar.min_range_m {
        return Err(RobotError::Invalid {
            path: tp(),
            element: "sonar.max_range_m".to_owned(),
            value: file.sonar.max_range_m.to_string(),
            reason: format!("must exceed sonar.min_range_m = {}", file.sonar.min_range_m),
        });
    }
    let sole_geoms = file.fsr.sole_geoms.map(SoleGeoms::into_vec);
    for (k, names) in sole_geoms.iter().enumerate() {
        if names.is_empty() {
            return Err(RobotError::Invalid {
                path: tp(),
                element: format!("fsr.sole_geoms[{k}]"),
                value: "[]".to_owned(),
                reason: "a sole needs at least one geom".to_owned(),
            });
        }
    }
    check_leg_axes(&legs, g.hip_yaw_axis, &joints, mjcf, &mjcf_path)?;
    let mirror = file
        .mirror
        .as_ref()
        .map(|m| mirror_of(m, &joints, mjcf, toml_path, &mjcf_path))
        .transpose()?;
    let walk = file.walk;
    if let Some(w) = &walk {
        let lengths = [
            ("walk.foot_separation_m", w.foot_separation_m),
            ("walk.torso_height_m", w.torso_height_m),
        ];
        for (element, v) in lengths {
            positive(element, v)?;
        }
        let offsets = [
            ("walk.com_offset_x_m", w.com_offset_x_m),
            ("walk.com_offset_z_m", w.com_offset_z_m),
            ("walk.zmp_offset_x_m", w.zmp_offset_x_m),
        ];
        for (element, v) in offsets {
            if !(v.is_finite() && v.abs() < w.torso_height_m) {
                return Err(RobotError::Invalid {
                    path: tp(),
                    element: element.to_owned(),
                    value: v.to_string(),
                    reason: "must be an offset smaller than walk.torso_height_m".to_owned(),
                });
            }
        }
    }
    let layout = |mm: [[f64; 2]; 4]| FsrLayout {
        positions: mm.map(|p| [p[0] / 1000.0, p[1] / 1000.0]),
    };

    Ok(RobotModel {
        joints,
        legs,
        leg_geometry,
        fall_data_moved,
        name: file.robot.name,
        toml_path: toml_path.to_owned(),
        mjcf_path,
        torso_body: file.robot.torso_body,
        joint_range,
        stand_init: stand,
        controlled,
        fsr: [layout(file.fsr.left_mm), layout(file.fsr.right_mm)],
        sole_geoms,
        foot_bodies: file.fsr.foot_bodies,
        fsr_max_n: file.fsr.max_n,
        fsr_min_contact_n: file.fsr.min_contact_n,
        pose_region_scale: file.fsr.pose_region_scale,
        sonar: SonarSpec {
            sites: file.sonar.sites,
            min_range_m: file.sonar.min_range_m,
            max_range_m: file.sonar.max_range_m,
            no_echo_m: file.sonar.no_echo_m,
            cone: deg(file.sonar.cone_deg),
            resolution_m: file.sonar.resolution_m,
        },
        imu: ImuSpec {
            site: file.imu.site,
            gyro: file.imu.gyro,
            accelerometer: file.imu.accelerometer,
        },
        fall_torso_height_m: file.ground_truth.fall_torso_height_m,
        fall_tilt: deg(file.ground_truth.fall_tilt_deg),
        walk,
        hand_bodies: file.arms.map(|a| a.hand_bodies),
        mirror,
    })
}
