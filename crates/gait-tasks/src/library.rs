//! The pose library: what level 1 learned and level 2 acts with (`poses.toml`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use gait_robot::{Joints, RobotModel};
use serde::{Deserialize, Serialize};

use crate::error::invalid;
use crate::{PoseRegion, PoseTarget, Side, StepGoal, TaskError};

/// One learned pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LibraryPose {
    /// The paper's pose number (1-12), or any id for user poses.
    pub id: u8,
    /// The foot whose ZMP defines the pose.
    pub foot: Side,
    /// The target region, cm.
    pub region: PoseRegion,
    /// What the other foot must read, for a stepping pose.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<StepGoal>,
    /// Where the torso must be, cm above the stance ankle, for the crouch.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torso_cm: Option<[f64; 2]>,
    /// Where a hand must be, for a hello pose.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hand: Option<crate::HandGoal>,
    /// Whether learning reached the region with a greedy policy.
    pub found: bool,
    /// Environment steps the learner took until its greedy policy reached the region
    /// (the paper's "iterations to converge"), or all it was given if it never did.
    pub iterations: u64,
    /// The ZMP the pose reached, cm `[x, y]`, if the foot carried load.
    pub zmp_cm: Option<[f64; 2]>,
    /// Servo targets of all joints, degrees (hands: normalised 0-1), NAOqi names.
    pub joint_deg: BTreeMap<String, f64>,
}

impl LibraryPose {
    /// The target the pose was learned for.
    pub fn target(&self) -> PoseTarget {
        PoseTarget {
            id: self.id,
            foot: self.foot,
            region: self.region,
            step: self.step,
            torso_cm: self.torso_cm,
            hand: self.hand,
        }
    }

    /// The joint targets in radians; errors name the missing or unknown joint.
    pub fn targets(&self, robot: &RobotModel) -> Result<Joints<f64>, TaskError> {
        LibraryPose::targets_from_deg(robot, self.id, &self.joint_deg)
    }

    /// The joint targets in radians, each checked against its joint's range (as a
    /// pose library is read); errors name the pose, the joint and the value.
    pub fn targets_in_range(&self, robot: &RobotModel) -> Result<Joints<f64>, TaskError> {
        let t = self.targets(robot)?;
        for (j, v) in t.iter() {
            let [lo, hi] = robot.joint_range[j];
            if v < lo - 1e-6 || v > hi + 1e-6 {
                // A normalised joint (a hand's opening) is written as it is, an
                // angle in degrees.
                let (shown, unit) = if robot.joints.is_normalised(j) {
                    ([v, lo, hi], "(an opening from 0 to 1)")
                } else {
                    ([v, lo, hi].map(f64::to_degrees), "deg")
                };
                return Err(TaskError::JointOutOfRange {
                    pose: self.id,
                    joint: robot.joint_name(j).to_owned(),
                    value: shown[0],
                    low: shown[1],
                    high: shown[2],
                    unit,
                });
            }
        }
        Ok(t)
    }

    /// The servo targets (radians; hands as written) of pose `id`'s `joint_deg` map;
    /// refused, naming the pose and joint, if a joint is unknown, missing or not a
    /// finite number.
    pub fn targets_from_deg(
        robot: &RobotModel,
        id: u8,
        joint_deg: &BTreeMap<String, f64>,
    ) -> Result<Joints<f64>, TaskError> {
        let mut t = robot.joints.splat(f64::NAN);
        for (name, &v) in joint_deg {
            let j = robot.joint(name).ok_or_else(|| TaskError::UnknownJoint {
                pose: id,
                joint: name.clone(),
            })?;
            if !v.is_finite() {
                return Err(TaskError::NonFiniteJoint {
                    pose: id,
                    joint: name.clone(),
                    value: v,
                });
            }
            t[j] = if robot.joints.is_normalised(j) {
                v
            } else {
                v.to_radians()
            };
        }
        if let Some((j, _)) = t.iter().find(|(_, v)| !v.is_finite()) {
            return Err(TaskError::MissingJoint {
                pose: id,
                joint: robot.joint_name(j).to_owned(),
            });
        }
        Ok(t)
    }

    /// `joint_deg` with each value past its joint's range set to the nearer end (as
    /// the servo holds it); values within their range, and names the robot does not
    /// have, are kept as written.
    ///
    /// ```
    /// # let robot = gait_robot::RobotModel::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/nao/nao.toml")).unwrap();
    /// use std::collections::BTreeMap;
    /// use gait_tasks::LibraryPose;
    /// let pose = BTreeMap::from([("RAnkleRoll".to_owned(), 26.0), ("RKneePitch".to_owned(), 40.0)]);
    /// let kept = LibraryPose::joint_deg_in_range(&robot, &pose);
    /// let hi = robot.joint_range[robot.joint("RAnkleRoll").unwrap()][1].to_degrees();
    /// assert!(hi < 26.0 && kept["RAnkleRoll"] == hi);
    /// assert_eq!(kept["RKneePitch"], 40.0);
    /// ```
    pub fn joint_deg_in_range(
        robot: &RobotModel,
        joint_deg: &BTreeMap<String, f64>,
    ) -> BTreeMap<String, f64> {
        joint_deg
            .iter()
            .map(|(name, &v)| {
                let Some(j) = robot.joint(name) else {
                    return (name.clone(), v);
                };
                let range = robot.joint_range[j];
                let [lo, hi] = if robot.joints.is_normalised(j) {
                    range
                } else {
                    range.map(f64::to_degrees)
                };
                (name.clone(), v.clamp(lo, hi))
            })
            .collect()
    }

    /// Builds the `joint_deg` map of `robot` from targets in radians.
    pub fn joint_deg_from(robot: &RobotModel, targets: &Joints<f64>) -> BTreeMap<String, f64> {
        targets
            .iter()
            .map(|(j, v)| {
                let d = if robot.joints.is_normalised(j) {
                    v
                } else {
                    v.to_degrees()
                };
                (robot.joint_name(j).to_owned(), (d * 1e4).round() / 1e4)
            })
            .collect()
    }
}

/// A set of poses for one robot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseLibrary {
    /// The robot the poses belong to (its `name`).
    pub robot: String,
    /// The preset that learned them.
    pub preset: String,
    /// The poses, in action order for level 2.
    pub pose: Vec<LibraryPose>,
    /// Whether each pose's `joint_deg` is the robot's mirror image of the pose learned
    /// for its target ([`PoseLibrary::mirrored`]): the target's foot, region and step
    /// then stand on the other side. False (left out) for a library as learned.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub mirrored: bool,
}

/// Why a pose library could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum LibraryError {
    /// Reading or writing failed.
    #[error("pose library {path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is malformed or names something impossible.
    #[error("invalid pose library {path}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl PoseLibrary {
    /// Reads a library and checks it against the robot: every pose has all joints,
    /// inside their ranges, ids are unique.
    pub fn load(path: &Path, robot: &RobotModel) -> Result<PoseLibrary, LibraryError> {
        let invalid = |message: String| LibraryError::Invalid {
            path: path.to_owned(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|source| LibraryError::Io {
            path: path.to_owned(),
            source,
        })?;
        let lib: PoseLibrary = toml::from_str(&text).map_err(|e| invalid(e.to_string()))?;
        if lib.robot != robot.name {
            return Err(invalid(format!(
                "robot = {:?}, but the robot is {:?}",
                lib.robot, robot.name
            )));
        }
        if lib.pose.is_empty() {
            return Err(invalid("no [[pose]] entries".to_owned()));
        }
        for (i, p) in lib.pose.iter().enumerate() {
            if lib.pose[..i].iter().any(|q| q.id == p.id) {
                return Err(invalid(format!("pose[{i}].id = {} appears twice", p.id)));
            }
            p.targets_in_range(robot)
                .map_err(|m| invalid(format!("pose[{i}]: {m}")))?;
        }
        Ok(lib)
    }

    /// Writes the library atomically (temporary file, then rename).
    pub fn save(&self, path: &Path) -> Result<(), LibraryError> {
        let io = |source| LibraryError::Io {
            path: path.to_owned(),
            source,
        };
        let text = self.to_toml(path)?;
        // A name of this process's own, removed if the write fails.
        let tmp = path.with_extension(format!("toml.{}.tmp", std::process::id()));
        let written = std::fs::write(&tmp, text).and_then(|()| std::fs::rename(&tmp, path));
        if written.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        written.map_err(io)
    }

    /// The library as the TOML [`save`](Self::save) writes (`path` names the
    /// file in the error).
    pub fn to_toml(&self, path: &Path) -> Result<String, LibraryError> {
        toml::to_string(self).map_err(|e| LibraryError::Invalid {
            path: path.to_owned(),
            message: e.to_string(),
        })
    }

    /// What differs from `self` (an older library) to `new`, in words, the first few
    /// differences: poses left out or added, and per pose the joints whose targets
    /// moved (the old and new degrees) or the other fields that changed; None when
    /// both are equal.
    ///
    /// ```
    /// # use gait_tasks::PoseLibrary;
    /// # let lib: PoseLibrary = toml::from_str(r#"
    /// # robot = "r"
    /// # preset = "p"
    /// # [[pose]]
    /// # id = 3
    /// # foot = "right"
    /// # region = { x_cm = [0.0, 1.0], y_cm = [0.0, 1.0] }
    /// # found = true
    /// # iterations = 10
    /// # joint_deg = { LKneePitch = 20.0 }
    /// # "#).unwrap();
    /// let mut edited = lib.clone();
    /// edited.pose[0].joint_deg.insert("LKneePitch".into(), 25.0);
    /// assert_eq!(
    ///     lib.difference(&edited).unwrap(),
    ///     "pose 3: LKneePitch 20° → 25°"
    /// );
    /// assert_eq!(lib.difference(&lib), None);
    /// ```
    pub fn difference(&self, new: &PoseLibrary) -> Option<String> {
        let mut what = Vec::new();
        for key in ["robot", "preset"] {
            let (a, b) = match key {
                "robot" => (&self.robot, &new.robot),
                _ => (&self.preset, &new.preset),
            };
            if a != b {
                what.push(format!("{key} {a:?} → {b:?}"));
            }
        }
        if self.mirrored != new.mirrored {
            what.push(format!("mirrored {} → {}", self.mirrored, new.mirrored));
        }
        let ids = |l: &PoseLibrary| l.pose.iter().map(|p| p.id).collect::<Vec<_>>();
        let (old_ids, new_ids) = (ids(self), ids(new));
        let gone: Vec<u8> = old_ids
            .iter()
            .filter(|i| !new_ids.contains(i))
            .copied()
            .collect();
        let added: Vec<u8> = new_ids
            .iter()
            .filter(|i| !old_ids.contains(i))
            .copied()
            .collect();
        if !gone.is_empty() {
            what.push(format!("poses {gone:?} left out"));
        }
        if !added.is_empty() {
            what.push(format!("poses {added:?} added"));
        }
        if gone.is_empty() && added.is_empty() && old_ids != new_ids {
            what.push(format!("the poses' order {old_ids:?} → {new_ids:?}"));
        }
        for old in &self.pose {
            let Some(p) = new.get(old.id) else { continue };
            if p == old {
                continue;
            }
            let mut moved: Vec<String> = old
                .joint_deg
                .iter()
                .filter(|(j, v)| p.joint_deg.get(*j) != Some(*v))
                .map(|(j, v)| match p.joint_deg.get(j) {
                    Some(w) => format!("{j} {v}° → {w}°"),
                    None => format!("{j} left out"),
                })
                .collect();
            moved.extend(
                p.joint_deg
                    .keys()
                    .filter(|j| !old.joint_deg.contains_key(*j))
                    .map(|j| format!("{j} added")),
            );
            let rest = LibraryPose {
                joint_deg: p.joint_deg.clone(),
                ..old.clone()
            };
            if rest != *p {
                moved.push("its target, found, iterations or ZMP".into());
            }
            what.push(format!("pose {}: {}", old.id, moved.join(", ")));
        }
        if what.is_empty() {
            return None;
        }
        let more = what.len().saturating_sub(4);
        what.truncate(4);
        if more > 0 {
            what.push(format!("and {more} more"));
        }
        Some(what.join("; "))
    }

    /// The pose of an id.
    pub fn get(&self, id: u8) -> Option<&LibraryPose> {
        self.pose.iter().find(|p| p.id == id)
    }

    /// The library's mirror image on `robot` ([`gait_robot::Mirror`]): every pose's
    /// servo targets mirrored (each set inside its joint's range, where the robot's
    /// two sides differ by a fraction of a degree), its id and target kept, so that
    /// action `a` of a walker of the mirror image is the mirror image of action `a`.
    /// Mirroring twice gives the library back, up to those ends of range. Refused for
    /// a robot without a mirror.
    pub fn mirrored(&self, robot: &RobotModel) -> Result<PoseLibrary, TaskError> {
        let mirror = robot.mirror.as_ref().ok_or_else(|| {
            invalid(
                "robot",
                &robot.name,
                format!("has no [mirror] in {}", robot.toml_path.display()),
            )
        })?;
        let pose = self
            .pose
            .iter()
            .map(|p| {
                // Two clamps, and neither is spare: the first sets a mirrored target
                // inside its range in radians, then the library's rounding to 1e-4°
                // can step an end of range past it (a rounded-up upper end), which
                // the second sets back. Clamping in degrees alone would write the
                // end unrounded (LAnkleRoll -22.796845° for -22.7968°), which changes
                // the mirror of the left turn's harder trials.
                let t = robot.clamped(&mirror.apply(&p.targets(robot)?));
                Ok(LibraryPose {
                    joint_deg: LibraryPose::joint_deg_in_range(
                        robot,
                        &LibraryPose::joint_deg_from(robot, &t),
                    ),
                    ..p.clone()
                })
            })
            .collect::<Result<_, TaskError>>()?;
        Ok(PoseLibrary {
            pose,
            mirrored: !self.mirrored,
            ..self.clone()
        })
    }
}
