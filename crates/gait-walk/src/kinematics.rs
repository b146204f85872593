//! Forward and analytic inverse kinematics of a biped's six-joint legs: the NAO's, with
//! its tilted HipYawPitch, or a leg with a vertical hip yaw (the ROBOTIS OP3's).
//!
//! Chain per leg, in the Torso frame (x forward, y left, z up; NAO data sheet §1.1-1.2):
//! hip at `(0, ±HipOffsetY, -HipOffsetZ)`, then the hip yaw, HipRoll (x), HipPitch (y),
//! ThighLength down to KneePitch (y), TibiaLength down to AnklePitch (y), AnkleRoll
//! (x), FootHeight down to the sole. The NAO's HipYawPitch turns about `(0, √½, ∓√½)`
//! (left / right): `Rx(±π/4) · Rz(∓q) · Rx(∓π/4)`, so turning the hip frame by
//! `Rx(∓π/4)` makes it a plain yaw; a vertical hip yaw is `Rz(q)` and needs no turn.
//! The rest is the closed-form solution of a roll-pitch hip, a knee and a pitch-roll
//! ankle (the approach of Graf, Härtl, Röfer and Laue 2009, "A robust closed-loop gait
//! for the Standard Platform League humanoid", derived again here from the chain above).
//!
//! The NAO's two HipYawPitch joints are one motor. [`solve_legs`] with `shared_hip_yaw`
//! gives both legs the same value: the mean of what each foot's full 6-D solution asks
//! for. With the torso yaw halfway between the feet (what the engine does) the two
//! agree; any remaining difference shows up as a foot-yaw error that [`LegsSolution`]
//! reports. A robot with a hip yaw motor per leg solves each leg in full. Positions
//! and the sole plane (foot roll and pitch) are always met exactly when reachable.

use std::f64::consts::FRAC_PI_4;

use gait_robot::{HipYawAxis, Joints, LegJoints, Side};

use crate::frame::{Mat3, Pose, Vec3, mat_mul, mat_vec, norm, rot_x, rot_y, rot_z, transpose};

pub use gait_robot::LegGeometry;

/// The hip joint of one side in the torso frame.
fn hip(geom: &LegGeometry, side: Side) -> Vec3 {
    [0.0, sign(side) * geom.hip_offset_y, -geom.hip_offset_z]
}

/// The six angles of one leg, radians, NAOqi signs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LegAngles {
    /// HipYawPitch, radians.
    pub hip_yaw_pitch: f64,
    /// HipRoll, radians.
    pub hip_roll: f64,
    /// HipPitch, radians.
    pub hip_pitch: f64,
    /// KneePitch, radians.
    pub knee_pitch: f64,
    /// AnklePitch, radians.
    pub ankle_pitch: f64,
    /// AnkleRoll, radians.
    pub ankle_roll: f64,
}

impl LegAngles {
    fn as_array(&self) -> [f64; 6] {
        [
            self.hip_yaw_pitch,
            self.hip_roll,
            self.hip_pitch,
            self.knee_pitch,
            self.ankle_pitch,
            self.ankle_roll,
        ]
    }

    /// Reads one leg out of a full joint vector.
    pub fn from_joints(joints: &Joints<f64>, leg: &LegJoints) -> LegAngles {
        let [a, b, c, d, e, f] = leg.chain().map(|j| joints[j]);
        LegAngles {
            hip_yaw_pitch: a,
            hip_roll: b,
            hip_pitch: c,
            knee_pitch: d,
            ankle_pitch: e,
            ankle_roll: f,
        }
    }

    /// Writes this leg into a full joint vector.
    pub fn write_to(&self, joints: &mut Joints<f64>, leg: &LegJoints) {
        for (j, v) in leg.chain().iter().zip(self.as_array()) {
            joints[*j] = v;
        }
    }
}

fn sign(side: Side) -> f64 {
    match side {
        Side::Left => 1.0,
        Side::Right => -1.0,
    }
}

/// Turns the hip frame so that the hip yaw becomes a rotation about z: `Rx(±π/4)`
/// for the NAO's tilted HipYawPitch, nothing for a vertical hip yaw.
fn hip_tilt(geom: &LegGeometry, side: Side) -> Mat3 {
    match geom.hip_yaw_axis {
        HipYawAxis::Tilted45 => rot_x(sign(side) * FRAC_PI_4),
        HipYawAxis::Vertical => rot_z(0.0),
    }
}

/// The hip yaw rotation of one side: `Rx(±π/4) Rz(∓q) Rx(∓π/4)` for the NAO's
/// HipYawPitch, `Rz(q)` for a vertical hip yaw.
fn hyp_rotation(geom: &LegGeometry, side: Side, q: f64) -> Mat3 {
    let s = sign(side);
    match geom.hip_yaw_axis {
        HipYawAxis::Tilted45 => mat_mul(
            &mat_mul(&hip_tilt(geom, side), &rot_z(-s * q)),
            &rot_x(-s * FRAC_PI_4),
        ),
        HipYawAxis::Vertical => rot_z(q),
    }
}

/// The hip yaw angle from the yaw `a` about z of the turned hip frame ([`hip_tilt`]).
fn hip_yaw_from_turn(geom: &LegGeometry, side: Side, a: f64) -> f64 {
    match geom.hip_yaw_axis {
        HipYawAxis::Tilted45 => -sign(side) * a,
        HipYawAxis::Vertical => a,
    }
}

/// The sole pose in the Torso frame for the given leg angles.
///
/// ```
/// use gait_walk::kinematics::{LegAngles, LegGeometry, forward};
/// use gait_robot::Side;
/// // The NAO leg (data sheet section 1.1), as robots/nao/nao.toml holds it.
/// let nao = LegGeometry { hip_offset_z: 0.085, hip_offset_y: 0.050, thigh: 0.100,
///     tibia: 0.1029, foot_height: 0.04519, hip_yaw_axis: gait_robot::HipYawAxis::Tilted45 };
/// let sole = forward(&nao, Side::Left, &LegAngles::default());
/// // Zero pose: straight down, 85 + 100 + 102.9 + 45.19 mm below the torso.
/// let want = [0.0, 0.05, -0.33309];
/// assert!((0..3).all(|i| (sole.position[i] - want[i]).abs() < 1e-12));
/// ```
pub fn forward(geom: &LegGeometry, side: Side, q: &LegAngles) -> Pose {
    let mut pose = Pose {
        position: hip(geom, side),
        rotation: hyp_rotation(geom, side, q.hip_yaw_pitch),
    };
    let turn = |p: &Pose, r: Mat3| Pose {
        position: p.position,
        rotation: mat_mul(&p.rotation, &r),
    };
    pose = turn(&pose, mat_mul(&rot_x(q.hip_roll), &rot_y(q.hip_pitch)));
    pose = pose.translated_local([0.0, 0.0, -geom.thigh]);
    pose = turn(&pose, rot_y(q.knee_pitch));
    pose = pose.translated_local([0.0, 0.0, -geom.tibia]);
    pose = turn(&pose, mat_mul(&rot_y(q.ankle_pitch), &rot_x(q.ankle_roll)));
    pose.translated_local([0.0, 0.0, -geom.foot_height])
}

/// One leg's inverse-kinematics answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegSolution {
    /// The angles, radians (not yet clamped to joint ranges).
    pub angles: LegAngles,
    /// False when the ankle was too far from (or too near to) the hip and the knee was
    /// straightened (or folded) as far as the links allow.
    pub reachable: bool,
}

fn wrap(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
}

/// Knee angle for a hip-ankle distance `d`; the flag is false when `d` was out of reach.
fn knee_from_distance(geom: &LegGeometry, d: f64) -> (f64, bool) {
    let (l1, l2) = (geom.thigh, geom.tibia);
    let cos = (d * d - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
    (cos.clamp(-1.0, 1.0).acos(), (-1.0..=1.0).contains(&cos))
}

/// Inverse kinematics of one leg with HipYawPitch fixed to `hip_yaw_pitch` (radians).
///
/// `sole` is the wanted sole pose in the Torso frame. The ankle position and the sole
/// plane are met exactly when reachable; the foot's yaw is whatever `hip_yaw_pitch`
/// gives (5 joints left for 6 constraints).
pub fn inverse_with_hyp(
    geom: &LegGeometry,
    side: Side,
    hip_yaw_pitch: f64,
    sole: &Pose,
) -> LegSolution {
    let ankle = sole.translated_local([0.0, 0.0, geom.foot_height]);
    let hip = Pose {
        position: hip(geom, side),
        rotation: hyp_rotation(geom, side, hip_yaw_pitch),
    };
    // The ankle in the frame after HipYawPitch: Rx(roll) Ry(pitch) ... from here on.
    let m = hip.inverse().compose(&ankle);
    let p = m.position;
    let (knee, reachable) = knee_from_distance(geom, norm(&p));
    let hip_roll = p[1].atan2(-p[2]);
    // In the plane of the leg after undoing the roll: ankle at (p_x, -sqrt(p_y²+p_z²)).
    let w = [p[0], -(p[1] * p[1] + p[2] * p[2]).sqrt()];
    let u = [
        -geom.tibia * knee.sin(),
        -geom.thigh - geom.tibia * knee.cos(),
    ];
    let hip_pitch = wrap(w[0].atan2(w[1]) - u[0].atan2(u[1]));
    // What remains for the ankle: Ry(ankle_pitch) Rx(ankle_roll); match the sole normal.
    let upper = mat_mul(&rot_x(hip_roll), &rot_y(hip_pitch + knee));
    let rest = mat_mul(&transpose(&upper), &m.rotation);
    let n = [rest[0][2], rest[1][2], rest[2][2]];
    let ankle_roll = (-n[1]).atan2((n[0] * n[0] + n[2] * n[2]).sqrt());
    let ankle_pitch = n[0].atan2(n[2]);
    LegSolution {
        angles: LegAngles {
            hip_yaw_pitch,
            hip_roll,
            hip_pitch,
            knee_pitch: knee,
            ankle_pitch,
            ankle_roll,
        },
        reachable,
    }
}

/// The HipYawPitch angle (radians) that one leg alone needs to reach `sole` in full
/// 6-D (position and orientation), from the closed-form solution.
pub fn hip_yaw_pitch_for(geom: &LegGeometry, side: Side, sole: &Pose) -> f64 {
    let ankle = sole.translated_local([0.0, 0.0, geom.foot_height]);
    let tilted = Pose {
        position: hip(geom, side),
        rotation: hip_tilt(geom, side),
    };
    // m = Rz(∓q0) Rx(·) Ry(·) T Ry(·) T Ry(·) Rx(·): the hip seen from the ankle only
    // depends on the knee and the ankle joints.
    let m = tilted.inverse().compose(&ankle);
    let h = mat_vec(&transpose(&m.rotation), &m.position.map(|x| -x));
    let (knee, _) = knee_from_distance(geom, norm(&h));
    let ankle_roll = h[1].atan2(h[2]);
    let v = [
        -geom.thigh * knee.sin(),
        geom.tibia + geom.thigh * knee.cos(),
    ];
    let ankle_pitch = v[0].atan2(v[1]) - h[0].atan2((h[1] * h[1] + h[2] * h[2]).sqrt());
    let lower = mat_mul(&rot_y(knee + ankle_pitch), &rot_x(ankle_roll));
    let n = mat_mul(&m.rotation, &transpose(&lower));
    // n = Rz(a) Rx(b) Ry(c) with a = ∓q0 (tilted) or q0 (vertical).
    let a = (-n[0][1]).atan2(n[1][1]);
    hip_yaw_from_turn(geom, side, a)
}

/// Full 6-D inverse kinematics of one leg, HipYawPitch free.
///
/// ```
/// use gait_walk::kinematics::{LegAngles, LegGeometry, forward, inverse};
/// use gait_robot::Side;
/// // The NAO leg (data sheet section 1.1), as robots/nao/nao.toml holds it.
/// let nao = LegGeometry { hip_offset_z: 0.085, hip_offset_y: 0.050, thigh: 0.100,
///     tibia: 0.1029, foot_height: 0.04519, hip_yaw_axis: gait_robot::HipYawAxis::Tilted45 };
/// let q = LegAngles { hip_pitch: -0.349, knee_pitch: 0.873, ankle_pitch: -0.524, ..Default::default() };
/// let sole = forward(&nao, Side::Right, &q);
/// let back = inverse(&nao, Side::Right, &sole).angles;
/// assert!((back.knee_pitch - 0.873).abs() < 1e-12 && back.hip_yaw_pitch.abs() < 1e-12);
/// ```
pub fn inverse(geom: &LegGeometry, side: Side, sole: &Pose) -> LegSolution {
    inverse_with_hyp(geom, side, hip_yaw_pitch_for(geom, side, sole), sole)
}

/// Both legs' inverse kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegsSolution {
    /// Left leg.
    pub left: LegSolution,
    /// Right leg (with a shared hip yaw its `hip_yaw_pitch` equals the left one).
    pub right: LegSolution,
    /// Orientation error of the left and the right sole against the targets, radians
    /// (zero unless a shared hip yaw met two feet that asked for different values).
    pub yaw_error: [f64; 2],
}

/// Both legs. With `shared_hip_yaw` (the NAO's one HipYawPitch motor) the hip yaw is
/// the mean of what each sole pose needs on its own, then each leg meets its position
/// and sole plane with that shared value; without, each leg takes its own.
///
/// ```
/// use gait_walk::frame::Pose;
/// use gait_walk::kinematics::{LegGeometry, solve_legs};
/// // Feet straight below the hips, 0.25 m down, turned out by 0.1 rad each.
/// let l = Pose::from_xyz_yaw([0.0, 0.05, -0.25], 0.1);
/// let r = Pose::from_xyz_yaw([0.0, -0.05, -0.25], -0.1);
/// // The NAO leg (data sheet section 1.1), as robots/nao/nao.toml holds it.
/// let nao = LegGeometry { hip_offset_z: 0.085, hip_offset_y: 0.050, thigh: 0.100,
///     tibia: 0.1029, foot_height: 0.04519, hip_yaw_axis: gait_robot::HipYawAxis::Tilted45 };
/// let s = solve_legs(&nao, true, &l, &r);
/// assert_eq!(s.left.angles.hip_yaw_pitch, s.right.angles.hip_yaw_pitch);
/// assert!(s.left.angles.hip_yaw_pitch < 0.0); // turning out is negative
/// assert!(s.yaw_error[0] < 1e-6 && s.yaw_error[1] < 1e-6); // mirror images: exact
/// ```
pub fn solve_legs(
    geom: &LegGeometry,
    shared_hip_yaw: bool,
    left: &Pose,
    right: &Pose,
) -> LegsSolution {
    let own = [
        hip_yaw_pitch_for(geom, Side::Left, left),
        hip_yaw_pitch_for(geom, Side::Right, right),
    ];
    let yaw = if shared_hip_yaw {
        let mean = 0.5 * (own[0] + own[1]);
        [mean, mean]
    } else {
        own
    };
    let l = inverse_with_hyp(geom, Side::Left, yaw[0], left);
    let r = inverse_with_hyp(geom, Side::Right, yaw[1], right);
    let err = |side, s: &LegSolution, target: &Pose| {
        crate::frame::angle_between(&forward(geom, side, &s.angles).rotation, &target.rotation)
    };
    LegsSolution {
        left: l,
        right: r,
        yaw_error: [err(Side::Left, &l, left), err(Side::Right, &r, right)],
    }
}
