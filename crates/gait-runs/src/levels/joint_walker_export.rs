//! A continuous walker for another runtime: its ONNX graph (the raw
//! observation to the clipped action, the normaliser inside) and beside it
//! `NAME.spec.json`, what each input and output is, the rate, the phase clock
//! and the command, with check values; both made before either is written.

use std::path::{Path, PathBuf};

use gait_learn::{BoxPolicy, OBS_CLIP};
use gait_robot::RobotModel;
use gait_sim::{SimConfig, World};
use gait_tasks::JointWalkConfig;
use gait_tasks::joint_walk::observation::JOINT_SPEED_SCALE;
use gait_tasks::joint_walk::{JOINT_WALK_NAME, JOINT_WALK_VERSION, LegLayout};
use serde::Serialize;

use crate::levels::joint_walker::{SavedJointWalker, load_joint_walker};
use crate::runner::error::{Result, RunError};

/// What an export wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportedWalker {
    /// The ONNX file.
    pub onnx: PathBuf,
    /// The spec beside it.
    pub spec: PathBuf,
    /// Observation components the graph takes.
    pub inputs: usize,
    /// Action components it gives.
    pub outputs: usize,
    /// The network's parameters.
    pub params: usize,
    /// The control rate, hertz.
    pub rate_hz: f64,
    /// The phase clock's frequency, hertz.
    pub clock_hz: f64,
    /// The forward speed command, m/s.
    pub command_m_s: f64,
}

/// The format tag of a continuous walker's spec file.
const WALKER_SPEC_FORMAT: &str = "gaitlab-joint-walker-spec-1";

/// What a robot runtime needs beside the ONNX graph of a continuous walker
/// (`NAME.spec.json`): the rate, what each observation component is and where
/// it comes from, what each action moves and how, the phase clock and the
/// command, and a few observations with the actions gaitlab gives them.
#[derive(Serialize)]
struct WalkerSpec {
    format: &'static str,
    /// The ONNX file this describes (its name, beside this file).
    onnx: String,
    /// The run it was exported from.
    source: String,
    robot: String,
    /// The environment the policy was learned in (name and version).
    environment: String,
    rate: Rate,
    input: Port,
    output: Port,
    normalisation: String,
    observation: Vec<ObservationComponent>,
    action: Vec<ActionComponent>,
    /// Joints the observation reads that have no action: each follows a motor.
    followers: Vec<Follower>,
    target: String,
    /// The state the walk starts from.
    start: String,
    phase: PhaseClock,
    command: SpeedCommand,
    /// The weight the FSRs are divided by: the robot's mass times 9.80665 m/s^2, N.
    body_weight_n: f64,
    /// Observations and the actions `BoxPolicy::act` gives them; the ONNX graph
    /// agrees within 1e-5 (it takes the exact tanh where gaitlab's is within 2e-7).
    checks: Vec<CheckVector>,
}

#[derive(Serialize)]
struct Rate {
    control_dt_s: f64,
    hz: f64,
}

#[derive(Serialize)]
struct Port {
    name: &'static str,
    /// `["N", width]`: any batch of rows.
    shape: (&'static str, usize),
}

#[derive(Serialize)]
struct ObservationComponent {
    index: usize,
    name: String,
    unit: &'static str,
    source: String,
}

#[derive(Serialize)]
struct ActionComponent {
    index: usize,
    joint: String,
    /// The joint's target at action 0, rad.
    default_rad: f64,
    /// Radians of target per unit of action.
    scale_rad_per_unit: f64,
    /// The action's bounds (the policy clips into them).
    low: f32,
    high: f32,
    /// The joint's range, rad: the target is clamped into it.
    range_rad: [f64; 2],
}

#[derive(Serialize)]
struct Follower {
    joint: String,
    follows: String,
}

#[derive(Serialize)]
struct PhaseClock {
    frequency_hz: f64,
    definition: String,
    swing: &'static str,
}

#[derive(Serialize)]
struct SpeedCommand {
    name: &'static str,
    unit: &'static str,
    /// The command the walker was learned with.
    value_m_s: f64,
    range_m_s: [f64; 2],
}

#[derive(Serialize)]
struct CheckVector {
    observation: Vec<f32>,
    action: Vec<f32>,
}

/// The observation's components, in [`Observer::observe`]'s order (see
/// `gait_tasks::joint_walk::observation`'s table).
fn observation_components(robot: &RobotModel, legs: &LegLayout) -> Vec<ObservationComponent> {
    let name = |j| robot.joints.name(j).to_owned();
    let mut rows: Vec<(String, &'static str, String)> = Vec::new();
    let gravity = "IMU TorsoAngleX (roll) and TorsoAngleY (pitch): gravity's direction \
                   in the torso frame, [sin pitch, -sin roll cos pitch, -cos roll cos pitch]";
    for axis in ["x", "y", "z"] {
        rows.push((format!("gravity_{axis}"), "1", gravity.into()));
    }
    for axis in ["x", "y", "z"] {
        let source = format!("IMU gyro about the torso's {axis} axis");
        rows.push((format!("gyro_{axis}"), "rad/s", source));
    }
    let default = legs.default_posture();
    for &j in legs.sensed() {
        let source = format!(
            "encoder of {} minus its default posture {:.6} rad",
            name(j),
            default[j]
        );
        rows.push((format!("{}_angle_minus_default", name(j)), "rad", source));
    }
    for &j in legs.sensed() {
        let source = format!(
            "(encoder of {} now - one control step before) / control_dt_s x {JOINT_SPEED_SCALE}; \
             0 at the first step",
            name(j)
        );
        rows.push((format!("{}_speed_x0.1", name(j)), "0.1 rad/s", source));
    }
    for side in ["left", "right"] {
        for (k, place) in ["front_left", "front_right", "rear_left", "rear_right"]
            .iter()
            .enumerate()
        {
            let source = format!(
                "force sensor f{} ({place}) of the {side} sole, N, over body_weight_n",
                k + 1
            );
            rows.push((format!("fsr_{side}_{place}"), "1", source));
        }
    }
    for &j in legs.actuated() {
        let source = format!(
            "the action output for {} at the previous control step; 0 at the start",
            name(j)
        );
        rows.push((format!("last_action_{}", name(j)), "1", source));
    }
    rows.push(("phase_cos".into(), "1", "cos(2 pi phase): see phase".into()));
    rows.push(("phase_sin".into(), "1", "sin(2 pi phase): see phase".into()));
    rows.push((
        "command_forward_speed".into(),
        "m/s",
        "the forward speed command: see command".into(),
    ));
    rows.push((
        "heading".into(),
        "rad",
        "the inertial unit's yaw minus its yaw at the first control step, wrapped to [-pi, pi)"
            .into(),
    ));
    rows.into_iter()
        .enumerate()
        .map(|(index, (name, unit, source))| ObservationComponent {
            index,
            name,
            unit,
            source,
        })
        .collect()
}

/// A few observations spread around the normaliser's mean (one far enough out
/// that the ±OBS_CLIP clip acts) and the policy's actions for them.
fn check_vectors(policy: &mut BoxPolicy) -> Vec<CheckVector> {
    let (mean, std) = policy.obs_normalizer();
    let (mean, std) = (mean.to_vec(), std.to_vec());
    let deviations: [&dyn Fn(usize) -> f32; 4] = [
        &|_| 0.0,
        &|i| 1.5 * ((i + 1) as f32).sin(),
        &|i| -2.0 * (i as f32 * 0.7).cos(),
        &|i| {
            if i % 2 == 0 {
                3.0 * OBS_CLIP
            } else {
                -3.0 * OBS_CLIP
            }
        },
    ];
    deviations
        .iter()
        .map(|z| {
            let observation: Vec<f32> = (0..mean.len()).map(|i| mean[i] + std[i] * z(i)).collect();
            let action = policy.act(&observation);
            CheckVector {
                observation,
                action,
            }
        })
        .collect()
}

/// The spec of the walker of `dir` (settings `config`, policy `policy`) on `robot`.
fn walker_spec(
    robot: &RobotModel,
    config: &JointWalkConfig,
    legs: &LegLayout,
    policy: &mut BoxPolicy,
    onnx: &Path,
    dir: &Path,
) -> Result<WalkerSpec> {
    let world = World::new(robot, SimConfig::default())?;
    let observation = observation_components(robot, legs);
    let (low, high) = policy.action_bounds();
    let name = |j| robot.joints.name(j).to_owned();
    let action = legs
        .actuated()
        .iter()
        .enumerate()
        .map(|(index, &j)| ActionComponent {
            index,
            joint: name(j),
            default_rad: legs.default_posture()[j],
            scale_rad_per_unit: config.action_scale_rad,
            low: low[index],
            high: high[index],
            range_rad: robot.joint_range[j],
        })
        .collect();
    let followers = legs
        .sensed()
        .iter()
        .filter_map(|&j| {
            robot.joints.follows(j).map(|l| Follower {
                joint: name(j),
                follows: name(l),
            })
        })
        .collect();
    let (n, m) = (policy.obs_normalizer().0.len(), low.len());
    Ok(WalkerSpec {
        format: WALKER_SPEC_FORMAT,
        onnx: onnx
            .file_name()
            .map_or_else(String::new, |f| f.to_string_lossy().into_owned()),
        source: dir.display().to_string(),
        robot: robot.name.clone(),
        environment: format!("{JOINT_WALK_NAME}-v{JOINT_WALK_VERSION}"),
        rate: Rate {
            control_dt_s: config.control_dt_s,
            hz: 1.0 / config.control_dt_s,
        },
        input: Port {
            name: BoxPolicy::ONNX_INPUT,
            shape: ("N", n),
        },
        output: Port {
            name: BoxPolicy::ONNX_OUTPUT,
            shape: ("N", m),
        },
        normalisation: format!(
            "folded in: the graph takes the raw observation below and computes \
             clip((observation - obs_mean) / obs_std, -{OBS_CLIP}, {OBS_CLIP}) itself, \
             then the network, then clips the action into [low, high]"
        ),
        observation,
        action,
        followers,
        target: "every control step: target[joint] = default_rad + scale_rad_per_unit x action, \
                 clamped into range_rad, sent to the joint's servo; a follower gets its leader's \
                 target; every joint not listed holds its StandInit target"
            .into(),
        start: "standing still in the default posture (every action's default_rad), the \
                last action 0 and step 0, so that the first joint speeds are 0"
            .into(),
        phase: PhaseClock {
            frequency_hz: config.clock_hz(),
            definition: "phase = fract(step x control_dt_s x frequency_hz), step counting the \
                         control steps from 0 at the walk's start; the observation holds \
                         cos(2 pi phase) and sin(2 pi phase)"
                .into(),
            swing: "the left foot swings for phase in [0, 0.5), the right in [0.5, 1)",
        },
        command: SpeedCommand {
            name: "forward_speed",
            unit: "m/s",
            value_m_s: config.target_speed_m_s,
            range_m_s: [-1.0, 1.0],
        },
        body_weight_n: world.robot_weight_n(),
        checks: check_vectors(policy),
    })
}

/// The walker of `dir` (a walker folder of a `walk continuous` run) for `robot`
/// as `out` (an `.onnx` file) and `out`'s `.spec.json`, both made before either
/// is written.
pub fn export_joint_walker(robot: &RobotModel, dir: &Path, out: &Path) -> Result<ExportedWalker> {
    if out.extension().is_none_or(|e| e != "onnx") {
        return Err(RunError::argument(
            "--out",
            out.display(),
            "the model is an .onnx file",
        ));
    }
    let SavedJointWalker {
        config,
        mut policy,
        legs,
    } = load_joint_walker(dir, robot)?;
    if config.feedforward {
        return Err(RunError::argument(
            "walker",
            dir.display(),
            "its actions are added to its teacher's targets (`feedforward`), which the ONNX \
             graph does not hold: such a walker is not exported yet",
        ));
    }
    let robot = robot.clone();
    let (inputs, outputs) = (
        policy.obs_normalizer().0.len(),
        policy.action_bounds().0.len(),
    );
    let spec = walker_spec(&robot, &config, &legs, &mut policy, out, dir)?;
    if spec.observation.len() != inputs {
        return Err(RunError::Internal {
            what: "the spec names another number of observation components than the policy takes",
        });
    }
    // The description names no path, so that one walker gives one file.
    let doc = format!(
        "gaitlab continuous walker ({}, {}): the raw observation to the leg actions, \
         normaliser folded in; what each input and output is: the .spec.json beside this file",
        spec.environment, robot.name,
    );
    let onnx = policy.to_onnx(&doc);
    let spec_text = serde_json::to_string_pretty(&spec).expect("a spec serialises") + "\n";
    let spec_file = spec_path(out);
    crate::runner::rundir::write_atomic(out, &onnx)?;
    if let Err(e) = crate::runner::rundir::write_atomic(&spec_file, spec_text.as_bytes()) {
        // Not one file without the other.
        let _ = std::fs::remove_file(out);
        return Err(e);
    }
    Ok(ExportedWalker {
        onnx: out.to_owned(),
        spec: spec_file,
        inputs,
        outputs,
        params: gait_learn::nn::Network::params(policy.network()).len(),
        rate_hz: spec.rate.hz,
        clock_hz: config.clock_hz(),
        command_m_s: config.target_speed_m_s,
    })
}

/// `NAME.spec.json` beside `NAME.onnx`.
fn spec_path(onnx: &Path) -> PathBuf {
    onnx.with_extension("spec.json")
}
