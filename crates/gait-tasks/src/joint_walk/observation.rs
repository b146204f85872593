//! What the walking policy observes: only what the robot senses (inertial unit,
//! encoders, FSRs), its own last action, the phase clock and the command. No ground
//! truth enters here; the rewards and the fall rule read it elsewhere.
//!
//! | components | what | unit | bounds |
//! | --- | --- | --- | --- |
//! | 3 | gravity's direction in the torso frame, from TorsoAngleX/Y | unit vector | [-1, 1] |
//! | 3 | gyro | rad/s | unbounded |
//! | L | leg encoders minus the default posture (L = 12 on the NAO) | rad | unbounded |
//! | L | leg joint speeds from successive encoder readings, x 0.1 | 0.1 rad/s | unbounded |
//! | 8 | the FSRs (left f1..f4, right f1..f4) over the body weight | 1 | [0, range / weight] |
//! | A | the last action (A = 11 on the NAO: RHipYawPitch follows) | 1 | [-1, 1] |
//! | 2 | the phase clock, cos and sin of 2 pi phase | 1 | [-1, 1] |
//! | C | the command: the forward speed (C = 1), or the command walker's forward and sideways speeds and yaw rate (C = 3) | m/s, rad/s | [-1, 1] |
//! | 1 | the inertial unit's yaw since the episode's first step, less the heading the commands have turned (the command walker) | rad | [-pi, pi] |

use gait_env::BoxSpace;
use gait_robot::{Joints, RobotModel};
use gait_sim::Sensors;

use super::ObservationNoise;
use super::legs::LegLayout;

/// The factor on joint speeds in the observation (B-Human's learned walk).
pub const JOINT_SPEED_SCALE: f64 = 0.1;

/// The readings of one control tick that the observation needs, noise added.
#[derive(Debug, Clone, Copy)]
pub struct Reading {
    /// Encoders, radians (only the legs' are used).
    pub joints: Joints<f64>,
    /// Gravity's direction in the torso frame.
    pub gravity: [f64; 3],
    /// Gyro, rad/s.
    pub gyro: [f64; 3],
    /// The 8 FSRs over the body weight.
    pub fsr: [f64; 8],
    /// The inertial unit's yaw, radians.
    pub yaw: f64,
}

/// Builds observations, and draws their noise from a stream of its own.
#[derive(Debug, Clone)]
pub struct Observer {
    space: BoxSpace,
    noise: ObservationNoise,
    stream: NoiseStream,
    weight_n: f64,
    start_yaw: f64,
}

/// Gaussian draws from a counter: the `k`-th uniform of an episode is
/// [`gait_env::derive_seed_indexed`] of its seed and `k`, so the stream is a
/// function of the reset seed alone.
#[derive(Debug, Clone, Copy)]
struct NoiseStream {
    seed: u64,
    drawn: u64,
}

impl NoiseStream {
    /// A uniform draw in (0, 1].
    fn uniform(&mut self) -> f64 {
        let bits = gait_env::derive_seed_indexed(self.seed, "observation noise", self.drawn);
        self.drawn += 1;
        ((bits >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// One standard normal draw (Box-Muller).
    fn gauss(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// Gravity's direction in the torso frame from roll (TorsoAngleX) and pitch
/// (TorsoAngleY): the last row of Rz·Ry·Rx, negated.
///
/// ```
/// let g = gait_tasks::joint_walk::observation::gravity_in_torso(0.0, 0.0);
/// assert_eq!(g, [0.0, -0.0, -1.0]);
/// let g = gait_tasks::joint_walk::observation::gravity_in_torso(0.0, std::f64::consts::FRAC_PI_2);
/// assert!((g[0] - 1.0).abs() < 1e-12, "pitched forward: gravity along +x");
/// ```
pub fn gravity_in_torso(roll: f64, pitch: f64) -> [f64; 3] {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    [sp, -sr * cp, -cr * cp]
}

impl Observer {
    /// The observer of `legs` for a robot of `weight_n` newtons whose FSRs read up
    /// to `fsr_max_n` each.
    /// `command_dims` components of command (1, or 3 for the command walker).
    pub fn new(
        legs: &LegLayout,
        noise: ObservationNoise,
        weight_n: f64,
        fsr_max_n: f64,
        command_dims: usize,
    ) -> Self {
        let (l, a) = (legs.sensed().len(), legs.actuated().len());
        let inf = f32::INFINITY;
        let fsr_high = (fsr_max_n / weight_n) as f32;
        let mut low = Vec::new();
        let mut high = Vec::new();
        let mut push = |n: usize, lo: f32, hi: f32| {
            low.extend(std::iter::repeat_n(lo, n));
            high.extend(std::iter::repeat_n(hi, n));
        };
        push(3, -1.0, 1.0);
        push(3 + 2 * l, -inf, inf);
        push(8, 0.0, fsr_high);
        push(a + 2 + command_dims, -1.0, 1.0);
        let pi = std::f32::consts::PI;
        push(1, -pi, pi);
        Observer {
            space: BoxSpace::new(low, high),
            noise,
            stream: NoiseStream { seed: 0, drawn: 0 },
            weight_n,
            start_yaw: 0.0,
        }
    }

    /// The observation space.
    pub fn space(&self) -> &BoxSpace {
        &self.space
    }

    /// Takes `first`, an episode's first reading, as the heading's origin.
    pub fn start_episode(&mut self, first: &Reading) {
        self.start_yaw = first.yaw;
    }

    /// The heading `now` senses since the episode's first reading, radians
    /// (unwrapped as the inertial unit reads it).
    pub fn heading_rad(&self, now: &Reading) -> f64 {
        now.yaw - self.start_yaw
    }

    /// Restarts the noise stream.
    pub fn reseed(&mut self, seed: u64) {
        self.stream = NoiseStream { seed, drawn: 0 };
    }

    /// What the observation takes of `s`, with the config's noise drawn (nothing is
    /// drawn where a deviation is 0, so noise off leaves the stream alone).
    pub fn read(&mut self, s: &Sensors, legs: &LegLayout) -> Reading {
        let n = self.noise;
        let mut joints = s.joints;
        if n.encoder_rad > 0.0 {
            for &j in legs.sensed() {
                joints[j] += n.encoder_rad * self.stream.gauss();
            }
        }
        let (mut roll, mut pitch) = (s.imu.angle_x, s.imu.angle_y);
        if n.imu_angle_rad > 0.0 {
            roll += n.imu_angle_rad * self.stream.gauss();
            pitch += n.imu_angle_rad * self.stream.gauss();
        }
        let mut gyro = s.imu.gyro;
        if n.gyro_rad_s > 0.0 {
            for g in &mut gyro {
                *g += n.gyro_rad_s * self.stream.gauss();
            }
        }
        let mut fsr = [0.0; 8];
        for (k, f) in s.fsr[0].0.iter().chain(&s.fsr[1].0).enumerate() {
            fsr[k] = f / self.weight_n;
        }
        Reading {
            joints,
            gravity: gravity_in_torso(roll, pitch),
            gyro,
            fsr,
            yaw: s.imu.yaw,
        }
    }

    /// The observation of `now`, given the reading one control step before
    /// (`before`, `dt_s` earlier; the same reading at an episode's start, for zero
    /// speeds), the last action, the phase (in [0, 1)), the command and the heading
    /// the commands have turned since the episode began (0 for the walk straight on).
    #[allow(clippy::too_many_arguments)]
    pub fn observe(
        &self,
        legs: &LegLayout,
        now: &Reading,
        before: &Reading,
        dt_s: f64,
        last_action: &[f32],
        phase: f64,
        command: &[f64],
        turned_rad: f64,
    ) -> Vec<f32> {
        let mut x = Vec::with_capacity(self.space.dim());
        x.extend(now.gravity.map(|v| v as f32));
        x.extend(now.gyro.map(|v| v as f32));
        let default = legs.default_posture();
        x.extend(
            legs.sensed()
                .iter()
                .map(|&j| (now.joints[j] - default[j]) as f32),
        );
        x.extend(
            legs.sensed()
                .iter()
                .map(|&j| ((now.joints[j] - before.joints[j]) / dt_s * JOINT_SPEED_SCALE) as f32),
        );
        x.extend(now.fsr.map(|v| v as f32));
        x.extend_from_slice(last_action);
        let angle = std::f64::consts::TAU * phase;
        x.extend([angle.cos() as f32, angle.sin() as f32]);
        x.extend(command.iter().map(|&c| c as f32));
        x.push(crate::wrap_rad(self.heading_rad(now) - turned_rad) as f32);
        debug_assert_eq!(x.len(), self.space.dim());
        x
    }
}

/// The left-right mirror image of the walk's observation and action, component by
/// component: the image's component `k` is `sign * x[from]` of the pair at `k`.
#[derive(Debug, Clone, PartialEq)]
pub struct MirrorImage {
    /// One `(from, sign)` per observation component, in the table's order.
    pub observation: Vec<(usize, f32)>,
    /// One `(from, sign)` per action component.
    pub action: Vec<(usize, f32)>,
}

/// How far apart an FSR and its twin's mirrored place may be, metres: the NAO's rear
/// sensors are 0.6 mm off each other's mirror image (data sheet 4.1).
const FSR_TWIN_TOLERANCE_M: f64 = 0.002;

/// The mirror image of the observation of `legs` with `command_dims` components of
/// command, from `robot`'s `[mirror]`: gravity's lateral part and the gyro's roll
/// and yaw rates negated; each leg joint's encoder and speed moved to its twin, the
/// sign [`gait_robot::Mirror::image`] gives; each FSR moved to the one at the
/// mirrored place under the other foot; the last action as actions are mirrored;
/// the phase clock half a cycle on (the other foot in swing: cos and sin negated);
/// the command's sideways speed and yaw rate negated, and the heading. An action's
/// image moves each motorised joint's value to its twin's (a twin that follows
/// another's motor, as the NAO's RHipYawPitch, stands for its leader).
///
/// None when the robot has no `[mirror]`; an error, saying why, when the walk is not
/// its own mirror image: a default posture that is not, or an FSR with no twin.
pub fn mirror_image(
    robot: &RobotModel,
    legs: &LegLayout,
    command_dims: usize,
) -> Result<Option<MirrorImage>, String> {
    let Some(mirror) = robot.mirror.as_ref() else {
        return Ok(None);
    };
    let default = legs.default_posture();
    let image = mirror.apply(default);
    if let Some((j, _)) = default.iter().find(|&(j, v)| (image[j] - v).abs() > 1e-9) {
        return Err(format!(
            "the default posture is not its own mirror image at {} ({} rad, its image {} rad)",
            robot.joints.name(j),
            default[j],
            image[j]
        ));
    }
    let position = |list: &[gait_robot::JointId], j| list.iter().position(|&x| x == j);
    let twin_in = |list: &[gait_robot::JointId], j| -> Result<(usize, f32), String> {
        let (twin, sign) = mirror.image(j);
        let twin = if list.contains(&twin) {
            twin
        } else {
            robot.joints.follows(twin).unwrap_or(twin)
        };
        position(list, twin)
            .map(|k| (k, sign as f32))
            .ok_or_else(|| {
                format!(
                    "{}'s twin {} is not a leg joint",
                    robot.joints.name(j),
                    robot.joints.name(twin)
                )
            })
    };
    let (sensed, actuated) = (legs.sensed(), legs.actuated());
    let mut fsr = Vec::with_capacity(8);
    for (side, layout) in robot.fsr.iter().enumerate() {
        let other = &robot.fsr[1 - side].positions;
        for p in &layout.positions {
            let (k, d) = (0..4)
                .map(|k| (k, (other[k][0] - p[0]).hypot(other[k][1] + p[1])))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .expect("four FSRs a foot");
            if d > FSR_TWIN_TOLERANCE_M {
                return Err(format!(
                    "FSR {} of foot {side} has no twin under the other foot ({d:.4} m from the nearest mirrored place)",
                    fsr.len() % 4 + 1
                ));
            }
            fsr.push(4 * (1 - side) + k);
        }
    }
    let mut observation = Vec::new();
    let block = |observation: &mut Vec<(usize, f32)>, map: Vec<(usize, f32)>| {
        let start = observation.len();
        observation.extend(map.into_iter().map(|(from, sign)| (start + from, sign)));
    };
    block(&mut observation, vec![(0, 1.0), (1, -1.0), (2, 1.0)]);
    block(&mut observation, vec![(0, -1.0), (1, 1.0), (2, -1.0)]);
    let joints: Vec<(usize, f32)> = (sensed.iter())
        .map(|&j| twin_in(sensed, j))
        .collect::<Result<_, _>>()?;
    block(&mut observation, joints.clone());
    block(&mut observation, joints);
    block(
        &mut observation,
        fsr.into_iter().map(|k| (k, 1.0)).collect(),
    );
    let action: Vec<(usize, f32)> = (actuated.iter())
        .map(|&j| twin_in(actuated, j))
        .collect::<Result<_, _>>()?;
    block(&mut observation, action.clone());
    block(&mut observation, vec![(0, -1.0), (1, -1.0)]);
    let command = match command_dims {
        1 => vec![(0, 1.0)],
        _ => vec![(0, 1.0), (1, -1.0), (2, -1.0)],
    };
    block(&mut observation, command);
    block(&mut observation, vec![(0, -1.0)]);
    Ok(Some(MirrorImage {
        observation,
        action,
    }))
}
