//! What a 3D view needs of the robot: the shapes of its MJCF geoms, where each one is
//! at an instant, where the feet are, and what the feet's force sensors read without
//! noise. Reading them changes nothing in the simulation (no random draw, no step).

use crate::world::World;
use gait_robot::{FsrReading, zmp_from_fsr};
use mujoco_rs::prelude::*;

/// The kind of a geom, as MuJoCo names it (`plane`, `hfield`, `sphere`, `capsule`,
/// `ellipsoid`, `cylinder`, `box`, `mesh`), with its size parameters in metres
/// (MuJoCo's `geom_size`: radius, half-length, half-sizes).
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// MuJoCo's name of the geom type.
    pub kind: &'static str,
    /// `geom_size`, metres.
    pub size: [f64; 3],
    /// Colour: the geom's material's, else its own `rgba`.
    pub rgba: [f32; 4],
}

/// A position and an orientation in the world: metres, unit quaternion `[w, x, y, z]`.
pub type Pose = ([f64; 3], [f64; 4]);

/// The unit quaternion `[w, x, y, z]` of a row-major rotation matrix (Shepperd's
/// method: the largest of the four squared components picks the formula).
pub(crate) fn quat_of(m: &[f64; 9]) -> [f64; 4] {
    let trace = m[0] + m[4] + m[8];
    let q = if trace > 0.0 {
        let s = 2.0 * (1.0 + trace).sqrt();
        [
            0.25 * s,
            (m[7] - m[5]) / s,
            (m[2] - m[6]) / s,
            (m[3] - m[1]) / s,
        ]
    } else if m[0] > m[4] && m[0] > m[8] {
        let s = 2.0 * (1.0 + m[0] - m[4] - m[8]).sqrt();
        [
            (m[7] - m[5]) / s,
            0.25 * s,
            (m[1] + m[3]) / s,
            (m[2] + m[6]) / s,
        ]
    } else if m[4] > m[8] {
        let s = 2.0 * (1.0 + m[4] - m[0] - m[8]).sqrt();
        [
            (m[2] - m[6]) / s,
            (m[1] + m[3]) / s,
            0.25 * s,
            (m[5] + m[7]) / s,
        ]
    } else {
        let s = 2.0 * (1.0 + m[8] - m[0] - m[4]).sqrt();
        [
            (m[3] - m[1]) / s,
            (m[2] + m[6]) / s,
            (m[5] + m[7]) / s,
            0.25 * s,
        ]
    };
    // One sign for one rotation: w ≥ 0.
    if q[0] < 0.0 { q.map(|c| -c) } else { q }
}

fn kind_name(t: MjtGeomBase) -> &'static str {
    match t {
        MjtGeomBase::mjGEOM_PLANE => "plane",
        MjtGeomBase::mjGEOM_HFIELD => "hfield",
        MjtGeomBase::mjGEOM_SPHERE => "sphere",
        MjtGeomBase::mjGEOM_CAPSULE => "capsule",
        MjtGeomBase::mjGEOM_ELLIPSOID => "ellipsoid",
        MjtGeomBase::mjGEOM_CYLINDER => "cylinder",
        MjtGeomBase::mjGEOM_BOX => "box",
        MjtGeomBase::mjGEOM_MESH => "mesh",
        _ => "other",
    }
}

impl World {
    /// The geoms of the robot (those of the torso's subtree), in model order.
    pub fn robot_geoms(&self) -> Vec<usize> {
        let body = self.data.model().geom_bodyid();
        (0..body.len())
            .filter(|&g| self.in_robot(body[g] as usize))
            .collect()
    }

    /// The shape of each of `geoms`.
    pub fn shapes(&self, geoms: &[usize]) -> Vec<Shape> {
        let model = self.data.model();
        geoms
            .iter()
            .map(|&g| {
                let mat = model.geom_matid()[g];
                let rgba = if mat >= 0 {
                    model.mat_rgba()[mat as usize]
                } else {
                    model.geom_rgba()[g]
                };
                Shape {
                    kind: kind_name(model.geom_type()[g]),
                    size: model.geom_size()[g],
                    rgba,
                }
            })
            .collect()
    }

    /// Where each of `geoms` is now.
    pub fn geom_poses(&self, geoms: &[usize]) -> Vec<Pose> {
        let (pos, mat) = (self.data.geom_xpos(), self.data.geom_xmat());
        geoms.iter().map(|&g| (pos[g], quat_of(&mat[g]))).collect()
    }

    /// Where each foot's body (left, right) is now: the frame of its force sensors,
    /// its ZMP and the pose targets.
    pub fn foot_poses(&self) -> [Pose; 2] {
        self.idx
            .foot_body
            .map(|b| (self.data.xpos()[b], quat_of(&self.data.xmat()[b])))
    }

    /// Every box of each sole (left, right), in the robot file's order: its MuJoCo id
    /// (as [`World::robot_geoms`] lists them) and where it sits in its foot's frame
    /// (`geom_pos`), metres. A sole has at least one box.
    pub fn sole_boxes(&self) -> [Vec<(usize, [f64; 3])>; 2] {
        let model = self.data.model();
        self.idx
            .sole_geom
            .each_ref()
            .map(|geoms| geoms.iter().map(|&g| (g, model.geom_pos()[g])).collect())
    }

    /// The force sensors as they would read without noise, and each foot's ZMP from
    /// them in its foot's frame (`None` below the robot's contact threshold), metres.
    pub fn fsr_truth(&self) -> ([FsrReading; 2], [Option<[f64; 2]>; 2]) {
        let fsr = self.fsr_noiseless();
        let min_n = self.robot.fsr_min_contact_n;
        let zmp = [0, 1].map(|k| zmp_from_fsr(&fsr[k], &self.robot.fsr[k], min_n));
        (fsr, zmp)
    }
}
