//! What the robot senses, and the ground truth kept apart from it.

use gait_robot::{FsrReading, Joints, Side, distribute_to_fsr, zmp_from_fsr};
use rand_distr::{Distribution, Normal};
use serde::Serialize;

use crate::World;

/// The inertial unit's outputs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Imu {
    /// TorsoAngleX: roll of the torso relative to gravity, radians (positive: rolled toward its right).
    pub angle_x: f64,
    /// TorsoAngleY: pitch of the torso relative to gravity, radians (positive: pitched forward).
    pub angle_y: f64,
    /// Torso yaw about the vertical since the start heading, radians (positive: turned left).
    pub yaw: f64,
    /// Angular velocity in the torso frame, rad/s.
    pub gyro: [f64; 3],
    /// Specific force in the torso frame, m/s^2 (reads +9.81 on z at rest).
    pub accelerometer: [f64; 3],
}

/// Everything the robot's own sensors report at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sensors {
    /// Joint encoders, radians.
    pub joints: Joints<f64>,
    /// The four FSR forces of the left and the right foot, newtons (order f1..f4).
    pub fsr: [FsrReading; 2],
    /// ZMP of the left and the right foot by eq. 1-2, metres `[x across (right +), y along (front +)]`
    /// from the centre of the sensor rectangle; `None` for a foot carrying less than
    /// the robot's `fsr_min_contact_n`.
    pub zmp: [Option<[f64; 2]>; 2],
    /// The inertial unit.
    pub imu: Imu,
    /// Left and right sonar distances, metres (`no_echo_m` when nothing is in range).
    pub sonar: [f64; 2],
}

impl Sensors {
    /// Sum of the 8 FSRs, newtons.
    pub fn fsr_total(&self) -> f64 {
        self.fsr[0].total() + self.fsr[1].total()
    }
}

/// Ground truth, for evaluation and for labelling data. Learners must not read it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GroundTruth {
    /// Torso origin in the world, metres.
    pub torso_pos: [f64; 3],
    /// Torso orientation, unit quaternion `[w, x, y, z]`.
    pub torso_quat: [f64; 4],
    /// Torso linear velocity in the world frame, m/s.
    pub torso_linvel: [f64; 3],
    /// Whole-robot centre of mass in the world, metres.
    pub com: [f64; 3],
    /// Angle between the torso's z axis and the vertical, radians.
    pub tilt: f64,
    /// Torso yaw, radians.
    pub yaw: f64,
    /// The engine's centre of pressure of each sole's contacts, in that foot's ankle
    /// frame `[x forward, y left]`, metres, with its normal force (newtons); `None` without contact.
    pub foot_cop: [Option<([f64; 2], f64)>; 2],
    /// Origin of each foot's body (left, right) in the world, metres: where the feet
    /// are, to tell steps from slides.
    pub foot_pos: [[f64; 3]; 2],
    /// Centre of pressure of all floor contacts of the robot in the world `[x, y]`, metres.
    pub cop: Option<[f64; 2]>,
    /// Distance from the torso origin to the wall face along x, metres.
    pub wall_distance_m: f64,
    /// Height of the torso origin above the terrain under it, metres (on the flat
    /// floor, its height).
    pub torso_height_m: f64,
    /// The fall rule of the robot description holds: the torso too low above the
    /// terrain under it, or too tilted.
    pub fell: bool,
}

impl GroundTruth {
    /// The midpoint of the two feet's body origins, `[x, y]`, metres.
    pub fn feet_midpoint(&self) -> [f64; 2] {
        [0, 1].map(|k| (self.foot_pos[0][k] + self.foot_pos[1][k]) / 2.0)
    }
}

fn mat_t_mul(m: &[f64; 9], v: [f64; 3]) -> [f64; 3] {
    [
        m[0] * v[0] + m[3] * v[1] + m[6] * v[2],
        m[1] * v[0] + m[4] * v[1] + m[7] * v[2],
        m[2] * v[0] + m[5] * v[1] + m[8] * v[2],
    ]
}

/// Roll, pitch, yaw (ZYX Euler) of a rotation matrix in row-major order.
fn roll_pitch_yaw(m: &[f64; 9]) -> [f64; 3] {
    let roll = m[7].atan2(m[8]);
    let pitch = (-m[6]).atan2((m[7] * m[7] + m[8] * m[8]).sqrt());
    let yaw = m[3].atan2(m[0]);
    [roll, pitch, yaw]
}

/// The unit quaternion `[w, x, y, z]` of the rotation Rz(yaw)·Ry(pitch)·Rx(roll), the
/// inverse of [`roll_pitch_yaw`].
fn quat_from_roll_pitch_yaw(roll: f64, pitch: f64, yaw: f64) -> [f64; 4] {
    let (sr, cr) = (roll / 2.0).sin_cos();
    let (sp, cp) = (pitch / 2.0).sin_cos();
    let (sy, cy) = (yaw / 2.0).sin_cos();
    [
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    ]
}

impl World {
    /// How far the sonars are ahead of the feet, metres: the mean of the two sonar
    /// sites' forward positions minus the mean of the two foot frames', along the
    /// world's x (the wall's normal).
    ///
    /// It is computed from the robot's own readings only (no ground truth): forward
    /// kinematics of the model with the joints at the encoder readings of `s` and
    /// the torso at the inertial unit's roll, pitch and yaw. Added to the sonars'
    /// reading it gives the distance from the feet to the wall, which a bow or a lean
    /// of the chest does not change.
    pub fn sonar_lead_over_feet_m(&mut self, s: &Sensors) -> f64 {
        self.sensed_kinematics(s);
        let idx = &self.idx;
        let sites = self.kin.site_xpos();
        let bodies = self.kin.xpos();
        let sonar_x = (sites[idx.sonar_site[0]][0] + sites[idx.sonar_site[1]][0]) / 2.0;
        let feet_x = (bodies[idx.foot_body[0]][0] + bodies[idx.foot_body[1]][0]) / 2.0;
        sonar_x - feet_x
    }

    /// The two feet (the foot bodies' origins: the NAO's ankle frames), relative to the
    /// torso origin, in a frame with the world's axes, metres (left, then right).
    ///
    /// Like [`World::sonar_lead_over_feet_m`] it reads only the robot's own sensors:
    /// forward kinematics with the joints at the encoder readings of `s` and the torso
    /// at the inertial unit's roll, pitch and yaw. [`crate::Odometry`] chains it from
    /// one stance foot to the next.
    pub fn feet_from_torso(&mut self, s: &Sensors) -> [[f64; 3]; 2] {
        self.sensed_kinematics(s);
        let bodies = self.kin.xpos();
        self.idx.foot_body.map(|b| bodies[b])
    }

    /// The two hands (the robot file's `[arms] hand_bodies`), relative to the torso
    /// origin, in a frame with the world's axes, metres (left, then right), by the same
    /// kinematics of the robot's own sensors as [`World::feet_from_torso`]; `None` when
    /// the robot names no hands.
    pub fn hands_from_torso(&mut self, s: &Sensors) -> Option<[[f64; 3]; 2]> {
        let hands = self.idx.hand_body?;
        self.sensed_kinematics(s);
        let bodies = self.kin.xpos();
        Some(hands.map(|b| bodies[b]))
    }

    /// Ground truth of the hands: each hand body's origin relative to the torso origin,
    /// in a frame with the world's axes, metres (left, right); `None` without hands.
    pub fn hands_truth(&self) -> Option<[[f64; 3]; 2]> {
        let hands = self.idx.hand_body?;
        let torso = self.data.xpos()[self.idx.torso_body];
        Some(hands.map(|b| {
            let p = self.data.xpos()[b];
            [p[0] - torso[0], p[1] - torso[1], p[2] - torso[2]]
        }))
    }

    /// How high the torso origin is above the lower of the two feet's ankle frames,
    /// metres: [`World::feet_from_torso`]'s heights (the robot's own sensors only).
    /// The height of a sitting or standing posture.
    pub fn torso_over_feet_m(&mut self, s: &Sensors) -> f64 {
        let [l, r] = self.feet_from_torso(s);
        (-l[2]).max(-r[2])
    }

    /// [`World::feet_from_torso`], and each foot's yaw (the heading of its x axis
    /// about the vertical, radians) by the same kinematics: how far a foot is turned.
    pub fn feet_and_yaw_from_torso(&mut self, s: &Sensors) -> ([[f64; 3]; 2], [f64; 2]) {
        let (pos, frames) = self.feet_frames_from_torso(s);
        // The body's x axis is the rotation matrix's first column (row-major).
        (pos, frames.map(|m| m[3].atan2(m[0])))
    }

    /// [`World::feet_from_torso`], and each foot's orientation (its body's rotation
    /// matrix, row-major, in a frame with the world's axes) by the same kinematics.
    pub fn feet_frames_from_torso(&mut self, s: &Sensors) -> ([[f64; 3]; 2], [[f64; 9]; 2]) {
        self.sensed_kinematics(s);
        let (bodies, frames) = (self.kin.xpos(), self.kin.xmat());
        (
            self.idx.foot_body.map(|b| bodies[b]),
            self.idx.foot_body.map(|b| frames[b]),
        )
    }

    /// Forward kinematics of the scratch model at what `s` reads: the joints at the
    /// encoders, the torso at the origin with the inertial unit's roll, pitch and yaw.
    fn sensed_kinematics(&mut self, s: &Sensors) {
        let idx = &self.idx;
        let q = self.kin.qpos_mut();
        for (j, v) in s.joints.iter() {
            q[idx.qpos[j]] = v;
        }
        let quat = quat_from_roll_pitch_yaw(s.imu.angle_x, s.imu.angle_y, s.imu.yaw);
        q[idx.free_qpos..idx.free_qpos + 3].copy_from_slice(&[0.0; 3]);
        q[idx.free_qpos + 3..idx.free_qpos + 7].copy_from_slice(&quat);
        self.kin.kinematics();
    }

    /// Normal-force-weighted centre of the contacts of `geoms` (one sole) with
    /// anything, world frame.
    fn contact_cop(&self, geoms: &[usize]) -> Option<([f64; 3], f64)> {
        let mut sum = 0.0;
        let mut acc = [0.0; 3];
        for (i, c) in self.data.contact().iter().enumerate() {
            let [a, b] = [c.geom[0] as usize, c.geom[1] as usize];
            if !geoms.contains(&a) && !geoms.contains(&b) {
                continue;
            }
            let f = self.data.contact_force(i)[0]; // normal component, contact frame
            if f <= 0.0 {
                continue;
            }
            sum += f;
            for (a, p) in acc.iter_mut().zip(c.pos) {
                *a += f * p;
            }
        }
        (sum > 0.0).then(|| (acc.map(|a| a / sum), sum))
    }

    /// The force sensors as the contact forces split over them, before noise.
    pub(crate) fn fsr_noiseless(&self) -> [FsrReading; 2] {
        let mut fsr = [FsrReading::default(); 2];
        for (foot, reading) in fsr.iter_mut().enumerate() {
            if let Some((cop, total)) = self.foot_cop_local(foot) {
                *reading = distribute_to_fsr(cop, total, &self.robot.fsr[foot]);
            }
        }
        fsr
    }

    /// Whether `body` belongs to the robot (the torso's subtree).
    pub(crate) fn in_robot(&self, mut body: usize) -> bool {
        let parent = self.data.model().body_parentid();
        while body != 0 {
            if body == self.idx.torso_body {
                return true;
            }
            body = parent[body] as usize;
        }
        false
    }

    fn foot_cop_local(&self, foot: usize) -> Option<([f64; 2], f64)> {
        let (p, f) = self.contact_cop(&self.idx.sole_geom[foot])?;
        let b = self.idx.foot_body[foot];
        let x = self.data.xpos()[b];
        let m = self.data.xmat()[b];
        let local = mat_t_mul(&m, [p[0] - x[0], p[1] - x[1], p[2] - x[2]]);
        Some(([local[0], local[1]], f))
    }

    /// Reads every sensor of the robot (with noise, if the config asks for it).
    pub fn sense(&mut self) -> Sensors {
        let noise = self.config.noise;
        let max_n = self.robot.fsr_max_n;
        let mut fsr = self.fsr_noiseless();
        for reading in &mut fsr {
            for f in &mut reading.0 {
                *f = (*f + gauss(&mut self.noise_rng, noise.fsr_n)).clamp(0.0, max_n);
            }
        }
        let min_n = self.robot.fsr_min_contact_n;
        let zmp = [0, 1].map(|k| zmp_from_fsr(&fsr[k], &self.robot.fsr[k], min_n));

        let qpos = self.data.qpos();
        let mut joints = self.idx.qpos.map(|_, adr| qpos[adr]);
        if noise.joint_rad > 0.0 {
            for j in joints.ids() {
                joints[j] += gauss(&mut self.noise_rng, noise.joint_rad);
            }
        }

        let m = self.data.site_xmat()[self.idx.imu_site];
        let [roll, pitch, yaw] = roll_pitch_yaw(&m);
        let sd = self.data.sensordata();
        let gyro = [
            sd[self.idx.gyro_adr],
            sd[self.idx.gyro_adr + 1],
            sd[self.idx.gyro_adr + 2],
        ];
        let accelerometer = [
            sd[self.idx.accel_adr],
            sd[self.idx.accel_adr + 1],
            sd[self.idx.accel_adr + 2],
        ];
        let a = noise.imu_angle_rad;
        let imu = Imu {
            angle_x: roll + gauss(&mut self.noise_rng, a),
            angle_y: pitch + gauss(&mut self.noise_rng, a),
            yaw: yaw + gauss(&mut self.noise_rng, a),
            gyro,
            accelerometer,
        };
        let sonar = [0, 1].map(|k| self.sonar(k));
        Sensors {
            joints,
            fsr,
            zmp,
            imu,
            sonar,
        }
    }

    /// Reads every sensor as [`World::sense`] does, with the noise drawn from `rng`
    /// instead of the world's own stream: a measurement taken beside a run (odometry
    /// between a controller's ticks) leaves the readings the controller gets exactly as
    /// they would be without it.
    pub fn sense_aside(&mut self, rng: &mut rand_chacha::ChaCha8Rng) -> Sensors {
        std::mem::swap(&mut self.noise_rng, rng);
        let s = self.sense();
        std::mem::swap(&mut self.noise_rng, rng);
        s
    }

    /// One sonar: the nearest obstacle along a fan of rays inside the sound cone, clipped
    /// to the sensor's range and rounded to its resolution.
    fn sonar(&mut self, k: usize) -> f64 {
        let spec = self.robot.sonar.clone();
        let site = self.idx.sonar_site[k];
        let origin = self.data.site_xpos()[site];
        let m = self.data.site_xmat()[site];
        let half = spec.cone / 2.0;
        // Only geom group 0 (obstacles) echoes: not the floor, not the robot.
        let mut groups = [0u8; 6];
        groups[0] = 1;
        let mut nearest = f64::INFINITY;
        const N: i32 = 12; // rays per half-angle in yaw; 2.5 deg apart for a 60 deg cone
        for iy in -N..=N {
            for ip in [-1.0, -0.5, 0.0, 0.5, 1.0] {
                let yaw = half * iy as f64 / N as f64;
                let pitch = half * ip;
                if yaw.hypot(pitch) > half + 1e-9 {
                    continue;
                }
                // Direction in the site frame (x is the beam axis), then in the world.
                let d = [
                    yaw.cos() * pitch.cos(),
                    yaw.sin() * pitch.cos(),
                    -pitch.sin(),
                ];
                let w = [
                    m[0] * d[0] + m[1] * d[1] + m[2] * d[2],
                    m[3] * d[0] + m[4] * d[1] + m[5] * d[2],
                    m[6] * d[0] + m[7] * d[1] + m[8] * d[2],
                ];
                let (hit, dist) = self.data.ray(&origin, &w, Some(&groups), true, None, None);
                if hit.is_some() && dist >= 0.0 {
                    nearest = nearest.min(dist);
                }
            }
        }
        if nearest > spec.max_range_m {
            return spec.no_echo_m;
        }
        let noisy = nearest + gauss(&mut self.noise_rng, self.config.noise.sonar_m);
        let clipped = noisy.clamp(spec.min_range_m, spec.max_range_m);
        (clipped / spec.resolution_m).round() * spec.resolution_m
    }

    /// The ground's height under `(x, y)` as the engine's collision geometry has it: a
    /// ray cast straight down onto the floor's geom group (2), metres; None where it
    /// hits nothing. Ground truth, to check a terrain against its description.
    pub fn ground_height_by_ray(&mut self, x: f64, y: f64) -> Option<f64> {
        let mut groups = [0u8; 6];
        groups[2] = 1;
        let top = 2.0;
        let (hit, dist) = self.data.ray(
            &[x, y, top],
            &[0.0, 0.0, -1.0],
            Some(&groups),
            true,
            None,
            None,
        );
        (hit.is_some() && dist >= 0.0).then_some(top - dist)
    }

    /// The truth about the robot's state, for evaluation only.
    pub fn ground_truth(&self) -> GroundTruth {
        let b = self.idx.torso_body;
        let fq = self.idx.free_qpos;
        let q = self.data.qpos();
        let torso_pos = [q[fq], q[fq + 1], q[fq + 2]];
        let torso_quat = [q[fq + 3], q[fq + 4], q[fq + 5], q[fq + 6]];
        let v = self.data.qvel();
        let fd = self.idx.free_dof;
        let torso_linvel = [v[fd], v[fd + 1], v[fd + 2]];
        let m = self.data.xmat()[b];
        let tilt = m[8].clamp(-1.0, 1.0).acos();
        let [_, _, yaw] = roll_pitch_yaw(&m);
        let com = self.data.subtree_com()[b];
        let foot_cop = [0, 1].map(|k| self.foot_cop_local(k));
        let foot_pos = self.idx.foot_body.map(|body| self.data.xpos()[body]);
        let mut sum = 0.0;
        let mut acc = [0.0; 2];
        for geoms in &self.idx.sole_geom {
            if let Some((p, f)) = self.contact_cop(geoms) {
                sum += f;
                acc[0] += f * p[0];
                acc[1] += f * p[1];
            }
        }
        let cop = (sum > 0.0).then(|| [acc[0] / sum, acc[1] / sum]);
        let wall_face =
            self.data.mocap_pos()[self.idx.wall_mocap][0] - self.idx.wall_half_thickness;
        let torso_height_m = torso_pos[2] - self.ground.height_at(torso_pos[0], torso_pos[1]);
        let fell = torso_height_m < self.robot.fall_torso_height_m || tilt > self.robot.fall_tilt;
        GroundTruth {
            torso_pos,
            torso_quat,
            torso_linvel,
            com,
            tilt,
            yaw,
            foot_cop,
            foot_pos,
            cop,
            wall_distance_m: wall_face - torso_pos[0],
            torso_height_m,
            fell,
        }
    }

    /// World position of the given foot's sole centre and its yaw, for evaluation and plots.
    pub fn foot_position(&self, foot: Side) -> [f64; 3] {
        self.data.xpos()[self.idx.foot_body[foot.index()]]
    }
}

fn gauss(rng: &mut rand_chacha::ChaCha8Rng, std: f64) -> f64 {
    if std > 0.0 {
        Normal::new(0.0, std).map(|n| n.sample(rng)).unwrap_or(0.0)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The rotation matrix (row-major) of a unit quaternion `[w, x, y, z]`.
    fn matrix(q: [f64; 4]) -> [f64; 9] {
        let [w, x, y, z] = q;
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ]
    }

    proptest! {
        #[test]
        fn quaternion_from_angles_round_trips(
            roll in -1.5f64..1.5,
            pitch in -1.5f64..1.5,
            yaw in -3.1f64..3.1,
        ) {
            let q = quat_from_roll_pitch_yaw(roll, pitch, yaw);
            let norm: f64 = q.iter().map(|c| c * c).sum();
            prop_assert!((norm - 1.0).abs() < 1e-12);
            let back = roll_pitch_yaw(&matrix(q));
            for (a, b) in back.iter().zip([roll, pitch, yaw]) {
                prop_assert!((a - b).abs() < 1e-9, "{back:?} vs {:?}", [roll, pitch, yaw]);
            }
        }
    }

    #[test]
    fn a_matrix_gives_back_its_quaternion_on_every_branch() {
        // Rotations near 0 and 180 degrees about each axis exercise all four branches.
        for q in [
            [1.0, 0.0, 0.0, 0.0],
            [0.1, 0.99, 0.0, 0.0],
            [0.1, 0.0, 0.99, 0.0],
            [0.1, 0.0, 0.0, 0.99],
            [0.5, 0.5, -0.5, 0.5],
            [0.3, -0.2, 0.6, -0.4],
        ] {
            let n = q.iter().map(|c| c * c).sum::<f64>().sqrt();
            let q = q.map(|c| c / n);
            let back = crate::scene::quat_of(&matrix(q));
            for k in 0..4 {
                assert!((back[k] - q[k]).abs() < 1e-12, "{q:?} -> {back:?}");
            }
        }
    }
}
