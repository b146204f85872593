//! `gaitlab export NETWORK --out FILE.onnx`: a learned network as ONNX;
//! `gaitlab export [walker:]DIR --out FILE.onnx` of a `walk continuous` run:
//! its policy as one ONNX graph, raw observation to action, with
//! `FILE.spec.json` beside it (what each input and output is, the rate, the
//! phase clock, the command); `gaitlab export poses:FILE|cycle:FILE --out
//! FILE.json`: poses as NAOqi keyframes.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use gait_runs::cycle::Cycle;
use gait_runs::fall::MODULE_FILE;
use gait_runs::joint_walk::JOINT_WALKER_FILE;
use gait_runs::joint_walker::{JOINT_WALKER_CONFIG, joint_walker_dir};
use gait_runs::poses::POLICY_FILE;
use gait_runs::prelude::{LibraryPose, PoseLibrary};
use gait_runs::prelude::{Network, load_mlp, save_onnx};
use gait_runs::walk::WALKER_NET;
use serde::Serialize;

/// Options of `gaitlab export`.
#[derive(clap::Args, Debug)]
pub struct ExportArgs {
    /// A network (`.safetensors` with its `.json` beside it), or the folder of
    /// one: a pose (`pose-NN`), a walker (`at-T`, or a `walk continuous` run or
    /// its `walker/`; `walker:DIR` as `eval` takes it is accepted too) or a fall
    /// module (`fall`); or `poses:FILE` (a pose library) or `cycle:FILE` (a
    /// walker's cycle) for keyframes.
    network: PathBuf,
    /// The file to write: `.onnx` for a network (and `NAME.spec.json` beside a
    /// continuous walker's `NAME.onnx`), `.json` for keyframes.
    #[arg(long)]
    out: PathBuf,
    /// Keyframes of a library: seconds from one pose to the next.
    #[arg(long, default_value_t = 1.0)]
    seconds_per_pose: f64,
    /// Keyframes of a cycle: how many times it is repeated.
    #[arg(long, default_value_t = 4)]
    repeat: u32,
}

/// Keyframes for NAOqi's `ALMotion.angleInterpolation(names, angleLists,
/// timeLists, isAbsolute)`: per joint, its angles (radians; the hands'
/// openings 0-1) and the times they are reached (seconds from the call).
#[derive(Serialize)]
struct Keyframes {
    source: String,
    pose_ids: Vec<u8>,
    names: Vec<String>,
    #[serde(rename = "angleLists")]
    angle_lists: Vec<Vec<f64>>,
    #[serde(rename = "timeLists")]
    time_lists: Vec<Vec<f64>>,
    #[serde(rename = "isAbsolute")]
    is_absolute: bool,
}

fn keyframes(source: String, poses: &[&LibraryPose], step_s: f64) -> Keyframes {
    let names: Vec<String> = poses[0].joint_deg.keys().cloned().collect();
    let angle = |name: &str, v: f64| {
        if name.ends_with("Hand") {
            v
        } else {
            v.to_radians()
        }
    };
    let angle_lists = names
        .iter()
        .map(|n| poses.iter().map(|p| angle(n, p.joint_deg[n])).collect())
        .collect();
    let times: Vec<f64> = (1..=poses.len()).map(|k| k as f64 * step_s).collect();
    Keyframes {
        source,
        pose_ids: poses.iter().map(|p| p.id).collect(),
        time_lists: vec![times; names.len()],
        names,
        angle_lists,
        is_absolute: true,
    }
}

fn export_keyframes(robot_path: &Path, args: &ExportArgs, spec: &str) -> Result<()> {
    if args.out.extension().is_none_or(|e| e != "json") {
        bail!("--out {}: keyframes are a .json file", args.out.display());
    }
    let frames = if let Some(file) = spec.strip_prefix("poses:") {
        let s = args.seconds_per_pose;
        if !(s > 0.0 && s <= 60.0) {
            bail!("--seconds-per-pose {s}: from 0 to 60 s");
        }
        let robot = super::load_robot(robot_path)?;
        let library = PoseLibrary::load(Path::new(file), &robot)
            .with_context(|| format!("reading the pose library {file}"))?;
        if library.pose.is_empty() {
            bail!("{file} holds no poses");
        }
        keyframes(spec.into(), &library.pose.iter().collect::<Vec<_>>(), s)
    } else if let Some(file) = spec.strip_prefix("cycle:") {
        if !(1..=1000).contains(&args.repeat) {
            bail!("--repeat {}: from 1 to 1000", args.repeat);
        }
        let robot = super::load_robot(robot_path)?;
        let cycle = Cycle::load(Path::new(file), &robot)?;
        if cycle.poses.is_empty() {
            bail!("{file} holds an empty cycle");
        }
        let poses: Vec<&LibraryPose> = (0..args.repeat).flat_map(|_| cycle.poses.iter()).collect();
        keyframes(spec.into(), &poses, cycle.action_time_s)
    } else {
        unreachable!("called for poses: and cycle: only")
    };
    let text = serde_json::to_string_pretty(&frames)?;
    gait_runs::rundir::write_atomic(&args.out, text.as_bytes())?;
    outln!(
        "wrote {} ({} keyframes of {} joints, {:.2} s, for ALMotion.angleInterpolation)",
        args.out.display(),
        frames.pose_ids.len(),
        frames.names.len(),
        frames.time_lists[0].last().copied().unwrap_or(0.0)
    );
    Ok(())
}

/// The network file a folder holds, by the names gaitlab writes.
fn network_file(path: &Path) -> Result<PathBuf> {
    if !path.is_dir() {
        return Ok(path.to_owned());
    }
    [POLICY_FILE, WALKER_NET, MODULE_FILE]
        .iter()
        .map(|name| path.join(name))
        .find(|p| p.is_file())
        .with_context(|| {
            format!(
                "{} holds no network ({POLICY_FILE}, {WALKER_NET} or {MODULE_FILE})",
                path.display()
            )
        })
}

/// Runs `gaitlab export`.
pub fn run(robot_path: &Path, args: &ExportArgs) -> Result<()> {
    let spec = args.network.to_string_lossy();
    if spec.starts_with("poses:") || spec.starts_with("cycle:") {
        return export_keyframes(robot_path, args, &spec);
    }
    if args.out.extension().is_none_or(|e| e != "onnx") {
        bail!("--out {}: the model is an .onnx file", args.out.display());
    }
    let path = Path::new(spec.strip_prefix("walker:").unwrap_or(&spec));
    if let Some(walker) = continuous_walker(path) {
        let robot = super::load_robot(robot_path)?;
        let e = gait_runs::joint_walker_export::export_joint_walker(&robot, &walker, &args.out)?;
        outln!(
            "wrote {} ({} observations -> {} actions, {} parameters, normaliser folded in) and {} ({} Hz, phase clock {} Hz, command {} m/s) from {}",
            e.onnx.display(),
            e.inputs,
            e.outputs,
            e.params,
            e.spec.display(),
            e.rate_hz,
            e.clock_hz,
            e.command_m_s,
            walker.display()
        );
        return Ok(());
    }
    let file = network_file(path)?;
    let mlp = load_mlp(&file, None).with_context(|| format!("reading {}", file.display()))?;
    let is_fall = file.file_name().is_some_and(|n| n == MODULE_FILE);
    let (output, doc) = if is_fall {
        (
            "p_standing",
            "gaitlab fall module: 10 features (the 8 FSR forces divided by the robot's \
             [fsr] max_n, TorsoAngleX and TorsoAngleY in rad) to p(standing)",
        )
    } else {
        (
            "q",
            "gaitlab Q-network: an observation to one Q-value per action; the greedy \
             action is the largest Q among the allowed ones",
        )
    };
    save_onnx(&args.out, &mlp, output, doc)?;
    outln!(
        "wrote {} ({} inputs -> {} `{output}`, {} parameters) from {}",
        args.out.display(),
        mlp.n_inputs(),
        mlp.n_outputs(),
        mlp.params().len(),
        file.display()
    );
    Ok(())
}

/// The walker folder of a `walk continuous` run at `path` (the run, its
/// `walker/`, or the policy file in it); None for anything else.
fn continuous_walker(path: &Path) -> Option<PathBuf> {
    if path.is_dir() {
        return joint_walker_dir(path);
    }
    let parent = path.parent()?;
    let is_policy = path.file_name().is_some_and(|n| n == JOINT_WALKER_FILE);
    (is_policy && parent.join(JOINT_WALKER_CONFIG).is_file()).then(|| parent.to_owned())
}
