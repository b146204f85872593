//! `poses verify --trials N`: whether each pose of a library holds when it is
//! commanded as a step (no ramp) and held 5 s, from StandInit and from the library's
//! other found poses, with each trial's servo stiffness drawn within ±10 % and the
//! walkers' robust sensor noise. A pose a gait can build on lands there however it is reached
//! and whatever the servos are like today.

use gait_env::derive_seed_indexed;
use gait_robot::{Joints, RobotModel};
use gait_sim::{SimConfig, World};
use gait_tasks::{PoseLibrary, PoseReading, PoseTarget};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::eval::trials::ROBUST_NOISE;
use crate::eval::trials::drawn_stiffness;
use crate::runner::error::{Result, RunError};
use crate::runner::preset::Preset;

/// How a randomised check runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustCheck {
    /// Trials per pose: even ones start from StandInit, odd ones from another pose of
    /// the library (in turn): another found pose, the ones a walker acts with
    /// (`from_found_only`), or any other.
    pub trials: usize,
    /// The odd trials start only from poses level 1 found (`found = true`), as a
    /// walker's poses follow each other; from any pose of the library if none is
    /// found. Absent (false) in checks written before it was an option, which started
    /// from any pose, an unfound one included. Default true.
    #[serde(default)]
    pub from_found_only: bool,
    /// Seconds the pose is held after its step command. Default 5.
    pub hold_s: f64,
    /// Each trial's servo stiffness drawn within this many percent. Default 10.
    pub stiffness_pct: f64,
    /// Seconds the preceding pose is held before the step to the checked one.
    /// Default 1.
    pub before_s: f64,
    /// The region is judged on the ZMP averaged over this last stretch of the hold,
    /// seconds (the FSR noise of one reading is a few millimetres). Default 0.5.
    pub judge_s: f64,
    /// Root seed.
    pub seed: u64,
    /// The poses each pose follows in a walker's gait (pose id → ids, the most
    /// frequent first; [`crate::gaits::cycle::predecessors`]): a pose listed here starts its
    /// odd trials from those poses only, "the poses it will follow"; one not listed
    /// from every other (found) pose. Empty (the default): every pose from every other.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub after: std::collections::BTreeMap<u8, Vec<u8>>,
    /// The walker `after` was read from, for the record.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub after_walker: Option<String>,
}

impl RobustCheck {
    /// `trials` trials a pose with the settings the gait-cycle work asks for.
    pub fn new(trials: usize, seed: u64) -> RobustCheck {
        RobustCheck {
            trials,
            from_found_only: true,
            hold_s: 5.0,
            stiffness_pct: 10.0,
            before_s: 1.0,
            judge_s: 0.5,
            seed,
            after: Default::default(),
            after_walker: None,
        }
    }
}

/// How one pose fared.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustRow {
    /// The pose id.
    pub id: u8,
    /// Trials run.
    pub trials: usize,
    /// Trials in which it held: the robot stood throughout and the target was met by
    /// the readings averaged over the last `judge_s` (the target foot's ZMP inside the
    /// region, a stepping pose's swing foot inside its ranges).
    pub held: usize,
    /// Of those, the trials that started from StandInit.
    pub held_from_stand: usize,
    /// Trials that started from StandInit.
    pub from_stand: usize,
    /// Trials that fell.
    pub falls: usize,
    /// The target foot's ZMP of each trial that stood and loaded that foot, averaged
    /// over the last `judge_s`, cm (the spread the report draws on the soles).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub zmp_cm: Vec<[f64; 2]>,
}

/// Checks every pose of `lib`, in parallel over the poses.
pub fn verify_robust(
    robot: &RobotModel,
    preset: &Preset,
    lib: &PoseLibrary,
    check: &RobustCheck,
) -> Result<Vec<RobustRow>> {
    if !(1..=10_000).contains(&check.trials) {
        return Err(RunError::argument(
            "--trials",
            check.trials,
            "give 1 to 10000 trials",
        ));
    }
    let poses: Vec<Joints<f64>> = lib
        .pose
        .iter()
        .map(|p| p.targets(robot))
        .collect::<std::result::Result<_, _>>()?;
    let found: Vec<bool> = lib.pose.iter().map(|p| p.found).collect();
    let any_found = found.iter().any(|&f| f);
    lib.pose
        .par_iter()
        .enumerate()
        .map(|(i, p)| {
            // The pose itself first, then the poses it may follow: those a walker
            // commands before it, or every other from the next one on.
            let n = poses.len();
            let mut order = vec![i];
            match check.after.get(&p.id) {
                Some(ids) if !ids.is_empty() => order.extend(
                    ids.iter()
                        .filter_map(|id| lib.pose.iter().position(|q| q.id == *id))
                        .filter(|&k| k != i),
                ),
                _ => order.extend(
                    (1..n)
                        .map(|d| (i + d) % n)
                        .filter(|&k| !check.from_found_only || !any_found || found[k]),
                ),
            }
            let from: Vec<Joints<f64>> = order.iter().map(|&k| poses[k]).collect();
            robust_row(robot, preset, &from, p.target(), check)
        })
        .collect()
}

/// Checks the first of `poses` against `target`: even trials start from StandInit, odd
/// ones from the others in turn (every trial from StandInit when there are none).
pub fn robust_row(
    robot: &RobotModel,
    preset: &Preset,
    poses: &[Joints<f64>],
    target: PoseTarget,
    check: &RobustCheck,
) -> Result<RobustRow> {
    let mut row = RobustRow {
        id: target.id,
        trials: check.trials,
        held: 0,
        held_from_stand: 0,
        from_stand: 0,
        falls: 0,
        zmp_cm: Vec::new(),
    };
    for k in 0..check.trials {
        let seed = derive_seed_indexed(check.seed, &format!("robust-pose-{}", target.id), k as u64);
        let before = (k % 2 == 1 && poses.len() > 1).then(|| 1 + (k / 2) % (poses.len() - 1));
        let (stood, met, zmp) = trial(
            robot,
            preset,
            check,
            seed,
            before.map(|b| &poses[b]),
            &poses[0],
            target,
        )?;
        row.from_stand += usize::from(before.is_none());
        row.falls += usize::from(!stood);
        row.zmp_cm.extend(zmp.filter(|_| stood));
        if stood && met {
            row.held += 1;
            row.held_from_stand += usize::from(before.is_none());
        }
    }
    Ok(row)
}

/// One trial: a world of this trial's servos and noise, the preceding pose (if any)
/// held, then a step to `goal` held `hold_s`; whether the robot stood and the target
/// was met by the readings averaged over the last `judge_s`, and the target foot's
/// ZMP in those readings.
fn trial(
    robot: &RobotModel,
    preset: &Preset,
    check: &RobustCheck,
    seed: u64,
    before: Option<&Joints<f64>>,
    goal: &Joints<f64>,
    target: PoseTarget,
) -> Result<(bool, bool, Option<[f64; 2]>)> {
    let sim = SimConfig {
        servo_stiffness_scale: drawn_stiffness(
            preset.sim.servo_stiffness_scale,
            check.stiffness_pct,
            seed,
        ),
        noise: ROBUST_NOISE,
        seed,
        ..preset.sim.clone()
    };
    let mut world = World::new(robot, sim)?;
    if let Some(b) = before {
        world.set_targets_clamped(b);
        world.run_for(check.before_s)?;
    }
    world.set_targets_clamped(goal);
    let chunk = world.config().steps_near(gait_tasks::CHECK_EVERY_S);
    let checks = ((check.hold_s / gait_tasks::CHECK_EVERY_S).round() as usize).max(1);
    let judged = ((check.judge_s / gait_tasks::CHECK_EVERY_S).round() as usize).clamp(1, checks);
    let mut stood = true;
    let mut readings = Vec::with_capacity(judged);
    for c in 0..checks {
        world.step_n(chunk)?;
        stood &= !world.ground_truth().fell;
        if c + judged >= checks {
            let s = world.sense();
            readings.push(PoseReading::sense(&mut world, &s));
        }
    }
    let mean = PoseReading::mean(&readings);
    let zmp = mean.zmp_cm[target.foot.index()];
    Ok((stood, target.met_by(&mean, 0.0), zmp))
}

/// What a reproduction keeps of the randomised verify of its library
/// (`poses/robust_verify.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustVerify {
    /// How the trials ran.
    pub check: RobustCheck,
    /// The library checked (a rerun over another library checks again).
    pub library: PoseLibrary,
    /// One row per pose.
    pub rows: Vec<RobustRow>,
}

/// The file of a [`RobustVerify`] inside a reproduction's `poses/`.
pub const ROBUST_VERIFY_FILE: &str = "robust_verify.json";

/// The trials a pose gets in a reproduction's randomised verify (the gait-cycle
/// target: every pose holds in at least 90 of 100).
pub const REPRODUCE_TRIALS: usize = 100;

/// Runs the randomised verify of `lib` into `file`, or reads it back when the file
/// holds one of the same library and check.
pub fn verify_robust_into(
    robot: &RobotModel,
    preset: &Preset,
    lib: &PoseLibrary,
    check: &RobustCheck,
    file: &std::path::Path,
) -> Result<(RobustVerify, bool)> {
    if let Ok(old) = crate::runner::rundir::read_summary::<RobustVerify>(file)
        && old.library == *lib
        && old.check == *check
    {
        return Ok((old, true));
    }
    let rows = verify_robust(robot, preset, lib, check)?;
    let out = RobustVerify {
        check: check.clone(),
        library: lib.clone(),
        rows,
    };
    crate::runner::rundir::write_json(file, &out)?;
    Ok((out, false))
}
