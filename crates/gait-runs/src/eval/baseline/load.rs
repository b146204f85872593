//! What a baseline walk asks of its leg motors: each leg joint's commanded and
//! measured speed and its servo torque over steady steps, against the joint's
//! ratings (`gaitlab baseline --joint-load`).
//!
//! - **Commanded speed**: the engine's target change per control tick over the tick.
//! - **Measured speed**: the encoder's change per physics step over the step.
//! - **Torque**: the servo's torque as the model's position actuator makes it,
//!   `kp (a − q) − kv q̇`, with `a` the command through the actuator's first-order
//!   filter (`timeconst`), clamped to its `forcerange`: the same law MuJoCo applies,
//!   recomputed from the encoder each physics step (the simulator does not report
//!   actuator forces through its API).
//! - **Ratings**: the torque rating is the actuator's `forcerange` in the robot's
//!   MJCF (for the NAO the URDF effort column, data sheet §2.1); the speed rating is
//!   the NAO URDF's max velocity (data sheet §2.1: 6.40 rad/s for the pitch joints,
//!   4.16 rad/s for HipYawPitch and the roll joints), which the model's servos do not
//!   enforce, given by role for a robot whose file is the NAO's and absent otherwise.

use gait_robot::{JointId, RobotModel, Side};
use gait_sim::{SimConfig, World};
use serde::Serialize;

use super::BaselineGait;
use crate::eval::trials::Gait;
use crate::runner::error::{Result, RunError};

/// The NAO URDF's max velocity by leg role, rad/s (data sheet §2.1): hip yaw, hip
/// roll, hip pitch, knee pitch, ankle pitch, ankle roll.
const NAO_SPEED_RATING_RAD_S: [f64; 6] = [4.16174, 4.16174, 6.40239, 6.40239, 6.40239, 4.16174];

/// One leg joint's load over the measured window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointLoad {
    /// The joint's name.
    pub joint: String,
    /// Largest commanded speed, rad/s.
    pub commanded_rad_s: f64,
    /// Largest measured speed, rad/s.
    pub measured_rad_s: f64,
    /// Speed rating, rad/s (`None` where the robot has none here).
    pub speed_rating_rad_s: Option<f64>,
    /// Largest servo torque, N·m.
    pub torque_nm: f64,
    /// Root mean square of the servo torque, N·m.
    pub torque_rms_nm: f64,
    /// Torque rating (the actuator's force range), N·m.
    pub torque_rating_nm: f64,
    /// Share of the window the torque sat at its rating, percent.
    pub saturated_pct: f64,
    /// Largest distance between the command and the encoder, radians.
    pub lag_rad: f64,
}

/// A walk's load: where it was measured and each leg joint's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadReport {
    /// The gait measured.
    pub gait: String,
    /// Start and end of the window, seconds from the command.
    pub window_s: [f64; 2],
    /// Whether the robot fell before the window ended.
    pub fell: bool,
    /// Each leg joint (the left leg, then the right; a joint that follows another's
    /// motor left out).
    pub joints: Vec<JointLoad>,
}

/// A servo as the MJCF describes it.
#[derive(Debug, Clone, Copy)]
struct Servo {
    forcerange: f64,
    timeconst: f64,
}

/// Reads `forcerange` and `timeconst` of each `<position>` actuator by joint name (a
/// light scan: attributes given on the element, else on the root default's
/// `<position>`, else in the element's class default).
fn servos(robot: &RobotModel) -> Result<Vec<(String, Servo)>> {
    let path = &robot.mjcf_path;
    let text = std::fs::read_to_string(path).map_err(|e| {
        RunError::invalid(path.display().to_string(), "(unreadable)", e.to_string())
    })?;
    let attr = |tag: &str, key: &str| -> Option<String> {
        let at = tag.find(&format!(" {key}=\""))? + key.len() + 3;
        Some(tag[at..].split('"').next()?.to_owned())
    };
    let mut default_tau = 0.0;
    let mut classes: Vec<(String, f64)> = Vec::new();
    let mut class: Option<String> = None;
    let mut out = Vec::new();
    for piece in text.split('<').skip(1) {
        let tag = piece.split('>').next().unwrap_or("");
        if tag.starts_with("default") {
            class = attr(tag, "class");
        } else if tag.starts_with("position") {
            let tau = attr(tag, "timeconst").and_then(|v| v.parse().ok());
            match attr(tag, "joint") {
                None => {
                    let tau = tau.unwrap_or(default_tau);
                    match &class {
                        None => default_tau = tau,
                        Some(c) => classes.push((c.clone(), tau)),
                    }
                }
                Some(joint) => {
                    let class_tau = attr(tag, "class")
                        .and_then(|c| classes.iter().find(|(n, _)| *n == c).map(|x| x.1));
                    let forcerange = attr(tag, "forcerange")
                        .and_then(|v| v.split_whitespace().last()?.parse().ok())
                        .unwrap_or(f64::INFINITY);
                    let timeconst = tau.or(class_tau).unwrap_or(default_tau);
                    out.push((
                        joint,
                        Servo {
                            forcerange,
                            timeconst,
                        },
                    ));
                }
            }
        }
    }
    Ok(out)
}

/// Measures `gait` over `[from_s, to_s]` seconds after its command, on flat ground
/// from StandInit (no perturbation, no noise).
pub fn joint_load(
    gait: &mut BaselineGait,
    robot: &RobotModel,
    sim: &SimConfig,
    from_s: f64,
    to_s: f64,
) -> Result<LoadReport> {
    let servos = servos(robot)?;
    let mut legs: Vec<(JointId, usize)> = Vec::new();
    for side in Side::BOTH {
        let l = robot.leg(side);
        let roles = [
            l.hip_yaw,
            l.hip_roll,
            l.hip_pitch,
            l.knee_pitch,
            l.ankle_pitch,
            l.ankle_roll,
        ];
        for (role, j) in roles.into_iter().enumerate() {
            if robot.joints.follows(j).is_none() {
                legs.push((j, role));
            }
        }
    }
    let nao = robot.name.to_lowercase().starts_with("nao");
    let mut world = World::new(robot, sim.clone())?;
    world.reset();
    gait.start(&mut world)?;
    world.run_for(0.3)?;
    let dt = gait.control_dt_s();
    let h = sim.timestep_s;
    let per_tick = (dt / h).round() as usize;
    let n = legs.len();
    let mut act: Vec<f64> = legs.iter().map(|(j, _)| world.targets()[*j]).collect();
    let mut q_prev: Vec<f64> = {
        let s = world.sense();
        legs.iter().map(|(j, _)| s.joints[*j]).collect()
    };
    let mut target_prev = act.clone();
    let (mut cmd, mut meas, mut tau_max, mut tau_sq, mut sat, mut lag) = (
        vec![0.0f64; n],
        vec![0.0f64; n],
        vec![0.0f64; n],
        vec![0.0; n],
        vec![0usize; n],
        vec![0.0f64; n],
    );
    let mut samples = 0usize;
    let mut fell = false;
    let ticks = (to_s / dt).round() as usize;
    for tick in 0..ticks {
        let sensors = world.sense();
        if world.ground_truth().fell {
            fell = true;
            break;
        }
        gait.tick(&mut world, &sensors)?;
        let t = tick as f64 * dt;
        let inside = t >= from_s;
        let targets = world.targets();
        for (k, (j, _)) in legs.iter().enumerate() {
            if inside {
                cmd[k] = cmd[k].max((targets[*j] - target_prev[k]).abs() / dt);
            }
            target_prev[k] = targets[*j];
        }
        for _ in 0..per_tick {
            let s = world.sense();
            for (k, (j, _)) in legs.iter().enumerate() {
                let servo = servos
                    .iter()
                    .find(|(name, _)| name == robot.joint_name(*j))
                    .map(|x| x.1);
                let q = s.joints[*j];
                let qd = (q - q_prev[k]) / h;
                let (kp, kv) = (
                    world.servo_stiffness(*j).unwrap_or(0.0),
                    world.servo_damping(*j).unwrap_or(0.0),
                );
                let Servo {
                    forcerange,
                    timeconst,
                } = servo.unwrap_or(Servo {
                    forcerange: f64::INFINITY,
                    timeconst: 0.0,
                });
                let raw = kp * (act[k] - q) - kv * qd;
                let tau = raw.clamp(-forcerange, forcerange);
                if inside {
                    meas[k] = meas[k].max(qd.abs());
                    tau_max[k] = tau_max[k].max(tau.abs());
                    tau_sq[k] += tau * tau;
                    sat[k] += usize::from(raw.abs() >= forcerange);
                    lag[k] = lag[k].max((targets[*j] - q).abs());
                }
                // The actuator's filter (MuJoCo's `filterexact`) after the force.
                let a = if timeconst > 0.0 {
                    1.0 - (-h / timeconst).exp()
                } else {
                    1.0
                };
                act[k] += (targets[*j] - act[k]) * a;
                q_prev[k] = q;
            }
            samples += usize::from(inside);
            world.step()?;
        }
    }
    let joints = legs
        .iter()
        .enumerate()
        .map(|(k, (j, role))| {
            let name = robot.joint_name(*j).to_owned();
            let rating = servos
                .iter()
                .find(|(n, _)| *n == name)
                .map(|x| x.1.forcerange);
            let m = samples.max(1) as f64;
            JointLoad {
                joint: name,
                commanded_rad_s: cmd[k],
                measured_rad_s: meas[k],
                speed_rating_rad_s: nao.then_some(NAO_SPEED_RATING_RAD_S[*role]),
                torque_nm: tau_max[k],
                torque_rms_nm: (tau_sq[k] / m).sqrt(),
                torque_rating_nm: rating.unwrap_or(f64::INFINITY),
                saturated_pct: 100.0 * sat[k] as f64 / m,
                lag_rad: lag[k],
            }
        })
        .collect();
    Ok(LoadReport {
        gait: gait.name(),
        window_s: [from_s, to_s],
        fell,
        joints,
    })
}
