//! Level 1: the 12 poses as [`Level`]s, learned in parallel into a pose library,
//! and the checks of a library (`poses verify`) and its pictures.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use gait_env::Env;
use gait_learn::{Policy, derive_seed_indexed};
use gait_robot::{Joints, RobotModel};
use gait_sim::World;
use gait_tasks::{LibraryPose, PoseEnv, PoseLibrary, PoseReading, PoseTarget};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::runner::error::{Result, ResultExt, RunError, io};
use crate::runner::fall::{FallChoice, FallModule};
use crate::runner::level::{
    Check, Keep, Learned, Level, LevelPlan, LevelRun, PhysicsSteps, Purpose, run_level, tally,
};
use crate::runner::preset::Preset;
use crate::runner::progress::Progress;
use crate::runner::prologue::RunStart;
use crate::runner::rundir::{POSE_TABLES, write_atomic, write_json};

/// What one pose run found.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PoseResult {
    /// The paper's pose number.
    pub id: u8,
    /// Whether the greedy policy reached the region.
    pub found: bool,
    /// Environment steps until then (or the whole budget).
    pub iterations: u64,
    /// The ZMP of the target foot at the end of the greedy episode, cm.
    pub zmp_cm: Option<[f64; 2]>,
    /// Servo targets of the pose, degrees.
    pub joint_deg: BTreeMap<String, f64>,
    /// Module calls of the greedy episode (its length).
    pub greedy_steps: u32,
    /// Greedy successes whose pose failed the direct-command check
    /// (`pose_learning.verify_found`), so that training went on.
    #[serde(default)]
    pub rejected: u32,
    /// Wall time of the run, over every invocation that worked on it, seconds.
    pub wall_s: f64,
    /// Physics steps the run simulated, over every invocation that worked on it (a
    /// resumed run adds to what the interrupted one spent); zero in runs written
    /// before they were counted.
    #[serde(default)]
    pub physics: PhysicsSteps,
}

/// How a greedy episode of a pose task ended.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PoseEpisode {
    /// The servo targets it ended in, degrees (hands: normalised), by joint name.
    pub joint_deg: BTreeMap<String, f64>,
    /// The target foot's ZMP at its end, cm.
    pub zmp_cm: Option<[f64; 2]>,
    /// Its module calls.
    pub steps: u32,
}

/// The result file of a finished pose run (lets an interrupted `poses learn` skip it).
pub const RESULT_FILE: &str = "result.json";
/// The kept Q-network of a pose run.
pub const POLICY_FILE: &str = "q_network.safetensors";

/// One pose of level 1 as a [`Level`]: reach the target foot's region (`PoseEnv`),
/// the first success kept, and (with `pose_learning.verify_found`) only if the pose,
/// commanded directly from StandInit, passes `poses verify`.
pub struct PoseLevel<'a> {
    robot: &'a RobotModel,
    preset: &'a Preset,
    fall: &'a FallChoice,
    target: PoseTarget,
    start: Option<StartPosture>,
    check_world: Option<World>,
}

/// The posture a pose's episodes begin from instead of StandInit
/// (`pose_learning.start_from`): a found pose's servo targets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartPosture {
    /// The found pose.
    pub from: u8,
    /// Its servo targets, degrees (hands: normalised), by joint name.
    pub joint_deg: BTreeMap<String, f64>,
}

/// Where a pose run that begins from another pose records that posture.
pub const START_FILE: &str = "start.json";

/// Where a pose's episodes begin, as [`start_posture`] finds it.
#[derive(Debug, Clone, PartialEq)]
enum Start {
    /// At StandInit (no `start_from` row, or finished before it had one).
    StandInit,
    /// At a found pose's posture.
    From(StartPosture),
    /// At pose `from`'s posture, which is not found anywhere.
    Missing {
        /// The pose it begins from.
        from: u8,
    },
}

/// A pose a `poses learn` run did not learn: it begins from a pose the same run did
/// not find.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PoseSkipped {
    /// The pose.
    pub pose: u8,
    /// The pose it begins from.
    pub from: u8,
}

impl<'a> PoseLevel<'a> {
    /// The level of one pose target.
    pub fn new(
        robot: &'a RobotModel,
        preset: &'a Preset,
        fall: &'a FallChoice,
        target: PoseTarget,
    ) -> Self {
        PoseLevel {
            robot,
            preset,
            fall,
            target,
            start: None,
            check_world: None,
        }
    }

    /// Begins every episode from `start` instead of StandInit.
    pub fn starting_from(mut self, start: Option<StartPosture>) -> Self {
        self.start = start;
        self
    }

    /// Whether the pose a greedy episode ended in passes the direct-command check and,
    /// with `pose_learning.robust_trials`, holds in every randomised trial.
    /// `seed` is the greedy check's, so that a resumed run draws the same trials.
    fn verified(&mut self, targets: &Joints<f64>, seed: u64) -> Result<bool> {
        if !self.verified_ramped(targets)? {
            return Ok(false);
        }
        let trials = self.preset.pose_learning.robust_trials;
        if trials == 0 {
            return Ok(true);
        }
        let check = crate::eval::robust_poses::RobustCheck::new(
            trials,
            gait_env::derive_seed(seed, "robust check"),
        );
        let row = crate::eval::robust_poses::robust_row(
            self.robot,
            self.preset,
            std::slice::from_ref(targets),
            self.target,
            &check,
        )?;
        Ok(row.held == trials)
    }

    /// Whether the pose passes `poses verify`'s ramped check.
    fn verified_ramped(&mut self, targets: &Joints<f64>) -> Result<bool> {
        let world = match &mut self.check_world {
            Some(w) => w,
            none => none.insert(World::new(self.robot, self.preset.sim.clone())?),
        };
        let row = verify_pose(world, targets, self.target, VERIFY_RAMP_S, VERIFY_HOLD_S)?;
        Ok(row.passes())
    }
}

impl Level for PoseLevel<'_> {
    type Env = PoseEnv;
    type Outcome = PoseEpisode;
    type Result = PoseResult;

    fn seed_label(&self) -> &'static str {
        "pose"
    }
    fn result_file(&self) -> &'static str {
        RESULT_FILE
    }
    fn policy_file(&self) -> &'static str {
        POLICY_FILE
    }
    fn keep(&self) -> Keep {
        Keep::First
    }
    fn describe(&self) -> String {
        format!("pose {}", self.target.id)
    }

    fn make_env(&self, purpose: Purpose) -> Result<PoseEnv> {
        let mut task = self.preset.pose_task(&self.target).clone();
        if purpose == Purpose::Check
            && let Some(n) = self.preset.pose_learning.greedy_max_steps
        {
            task.max_episode_steps = task.max_episode_steps.min(n);
        }
        let world = World::new(self.robot, self.preset.sim.clone())?;
        let mut env = PoseEnv::new(world, self.target, task, self.fall.detection())?;
        if let Some(start) = &self.start {
            let posture = LibraryPose::targets_from_deg(self.robot, start.from, &start.joint_deg)?;
            env.start_from(start.from, &posture)?;
        }
        Ok(env)
    }

    fn check(
        &mut self,
        policy: &mut dyn Policy,
        env: &mut PoseEnv,
        seed: u64,
    ) -> Result<Check<PoseEpisode>> {
        let mut obs = env.reset(Some(seed))?;
        let foot = env.target().foot.index();
        let mut steps = 0;
        let (goal, targets, episode) = loop {
            let action = policy.act(&obs, &env.action_mask());
            let step = env.step(action)?;
            steps += 1;
            if step.done() {
                let goal = step.reward.term("goal").is_some_and(|g| g > 0.0);
                // The pose is what the servos were commanded: a module may have
                // pushed a target past its joint's range, where the servo stops.
                let targets = self.robot.clamped(env.targets());
                let episode = PoseEpisode {
                    joint_deg: LibraryPose::joint_deg_from(self.robot, &targets),
                    zmp_cm: step.info.zmp_cm[foot],
                    steps,
                };
                break (goal, targets, episode);
            }
            obs = step.observation;
        };
        let rejected =
            goal && self.preset.pose_learning.verify_found && !self.verified(&targets, seed)?;
        Ok(Check {
            success: goal && !rejected,
            rejected,
            score: 0.0,
            outcome: episode,
        })
    }

    fn result(&self, learned: Learned<PoseEpisode>) -> PoseResult {
        let found = learned.kept.is_some();
        let episode = learned.kept.unwrap_or(learned.last).outcome;
        PoseResult {
            id: self.target.id,
            found,
            iterations: learned.steps,
            zmp_cm: episode.zmp_cm,
            joint_deg: episode.joint_deg,
            greedy_steps: episode.steps,
            rejected: learned.rejected,
            wall_s: learned.wall_s,
            physics: learned.physics,
        }
    }

    fn gait(dir: &Path, robot: &RobotModel) -> Result<Box<dyn crate::eval::trials::Gait>> {
        let file = dir.join(RESULT_FILE);
        let result: PoseResult = crate::runner::rundir::read_summary(&file)?;
        let Some(target) = PoseTarget::for_robot(result.id, robot) else {
            return Err(RunError::Parse {
                what: "invalid pose result",
                path: file,
                message: format!("id = {}: poses are {}", result.id, PoseTarget::ID_RANGES),
            });
        };
        let pose = library(robot, "", std::slice::from_ref(&result))
            .pose
            .remove(0);
        let targets = pose
            .targets(robot)
            .with_context(|| format!("pose {}", file.display()))?;
        Ok(Box::new(
            crate::eval::pose_sequence::PoseSequence::new(
                format!("pose:{}", dir.display()),
                vec![targets],
                HOLD_TICK_S,
            )
            .with_target(target),
        ))
    }
}

/// How often a held pose (`pose:DIR`) resends its targets, seconds.
const HOLD_TICK_S: f64 = 0.1;

/// The plan of a pose run from the preset.
fn plan(preset: &Preset, seed: u64) -> LevelPlan {
    LevelPlan {
        learner: preset.pose_learner(),
        check_every_steps: preset.pose_learning.eval_every_steps,
        restart_every_steps: preset.pose_learning.restart_every_steps,
        seed,
    }
}

/// A `poses learn` run: which poses, into which directory.
pub struct PosesJob<'a> {
    /// The robot.
    pub robot: &'a RobotModel,
    /// The settings.
    pub preset: &'a Preset,
    /// The preset's name (for the run directory and the library).
    pub preset_name: &'a str,
    /// The pose targets.
    pub targets: Vec<PoseTarget>,
    /// Root seed.
    pub seed: u64,
    /// The run directory.
    pub out: &'a Path,
    /// A trained fall module given by the user, in place of building one.
    pub fall_module: Option<FallModule>,
    /// A library whose found poses `pose_learning.start_from` may name, beside the
    /// run directory's own (`poses learn --start-poses`).
    pub start_poses: Option<&'a StartPoses>,
    /// Set by Ctrl-C: checkpoint and stop.
    pub stop: Option<&'a AtomicBool>,
}

/// The library of `poses learn --start-poses`.
pub struct StartPoses {
    /// Its file.
    pub file: PathBuf,
    /// Its poses.
    pub library: PoseLibrary,
}

/// A row of a `poses learn` summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseRow {
    /// The pose number.
    pub id: u8,
    /// Found and verified.
    pub found: bool,
    /// Environment steps spent on it.
    pub iterations: u64,
    /// The target foot's ZMP at the end of the kept (or last) greedy episode, cm.
    pub zmp_cm: Option<[f64; 2]>,
    /// Servo targets of the pose, degrees.
    pub joint_deg: BTreeMap<String, f64>,
}

/// What `poses learn` writes to `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PosesSummary {
    /// The preset's name.
    pub preset: String,
    /// Root seed.
    pub seed: u64,
    /// Wall time of this invocation, seconds.
    pub wall_seconds: f64,
    /// Poses read back from an earlier invocation.
    #[serde(default)]
    pub poses_read_back: usize,
    /// Each pose run's own wall time over every invocation that worked on it,
    /// summed, seconds (true across resumes).
    pub pose_run_seconds: f64,
    /// Environment steps over all poses.
    pub env_steps: u64,
    /// Physics steps over all poses (training, greedy checks and direct-command
    /// checks), each over every invocation that worked on it (a resumed run counts
    /// what the interrupted one simulated); 0 in runs written before it was counted.
    #[serde(default)]
    pub physics_steps: u64,
    /// The pose runs' physics steps, by what for, likewise.
    #[serde(default)]
    pub physics: PhysicsSteps,
    /// The robot's factors `[across, along]` on the pose regions (its
    /// `pose_region_scale`); left out for the NAO's `[1, 1]`.
    #[serde(default = "unscaled", skip_serializing_if = "is_unscaled")]
    pub region_scale: [f64; 2],
    /// One row per pose, in the order learned.
    pub poses: Vec<PoseRow>,
    /// Poses not learned, as their start pose was not found in the same run.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub skipped: Vec<PoseSkipped>,
}

fn unscaled() -> [f64; 2] {
    [1.0, 1.0]
}

fn is_unscaled(scale: &[f64; 2]) -> bool {
    *scale == unscaled()
}

impl PosesSummary {
    /// The target of pose `id` as this run learned it (its region scaled to the
    /// robot's sole).
    pub fn target(&self, id: u8) -> Option<PoseTarget> {
        PoseTarget::by_id(id).map(|t| t.scaled(self.region_scale))
    }
}

/// What a `poses learn` run produced.
pub struct PosesRun {
    /// Its summary (also in `summary.json`).
    pub summary: PosesSummary,
    /// Each pose's full result.
    pub results: Vec<PoseResult>,
    /// The pose library written (`poses.toml`).
    pub library_file: PathBuf,
}

/// The pose library a `poses learn` run writes.
pub const LIBRARY_FILE: &str = "poses.toml";

/// Runs `poses learn`: claims the directory, builds or loads the fall module, learns
/// the poses in parallel (reading back those already finished), and writes the pose
/// library, the summary, a picture per pose and the learning curves.
pub fn run_poses(job: PosesJob<'_>, progress: &dyn Progress) -> Result<PosesRun> {
    let PosesJob {
        robot,
        preset,
        preset_name,
        ref targets,
        seed,
        out,
        fall_module,
        start_poses,
        stop,
    } = job;
    // Every setting is checked before anything is written (a budget a flag set
    // included); each pose has a folder of its own.
    preset.validate_learners()?;
    for (k, t) in targets.iter().enumerate() {
        if targets[..k].iter().any(|o| o.id == t.id) {
            return Err(RunError::argument(
                "--pose",
                t.id,
                "is given twice: each pose is learned once, in one folder",
            ));
        }
        preset
            .pose_task(t)
            .validate(robot, &preset.sim)
            .with_context(|| format!("pose {}", t.id))?;
    }
    // A pose that begins from a pose this run learns is learned after it, in a second
    // wave; the others' start postures are looked up now, before anything is written.
    let learned_here = |from: u8| targets.iter().any(|o| o.id == from);
    let (first, second): (Vec<PoseTarget>, Vec<PoseTarget>) = targets.iter().partition(|t| {
        preset
            .pose_learning
            .start_of(t.id)
            .is_none_or(|f| !learned_here(f))
    });
    let first_starts = first
        .iter()
        .map(
            |t| match start_posture(t.id, preset, out, &[], start_poses)? {
                Start::StandInit => Ok(None),
                Start::From(start) => Ok(Some(start)),
                Start::Missing { from } => Err(missing_start(t.id, from, out, start_poses)),
            },
        )
        .collect::<Result<Vec<_>>>()?;
    // A run directory belongs to one configuration: refuse to resume another.
    let (_lock, fall) = RunStart {
        out,
        kind: "poses",
        robot,
        preset,
        preset_name,
        seed,
        extra: &[],
        tables: POSE_TABLES,
        poses: None,
    }
    .claim_with_fall(fall_module, progress)?;
    progress.stage(
        "poses",
        preset.dqn.total_steps * targets.len() as u64,
        "steps",
    );
    let start = std::time::Instant::now();
    let learn = |wave: &[PoseTarget],
                 starts: Vec<Option<StartPosture>>|
     -> Result<Vec<LevelRun<PoseResult>>> {
        for (t, start) in wave.iter().zip(&starts) {
            if let Some(start) = start {
                record_start(t.id, start, out)?;
            }
        }
        let runs: Vec<Result<LevelRun<PoseResult>>> = wave
            .par_iter()
            .zip(starts)
            .map(|(t, start)| {
                let pose_seed = derive_seed_indexed(seed, "pose", u64::from(t.id));
                let dir = pose_dir(out, t.id);
                let mut level = PoseLevel::new(robot, preset, &fall, *t).starting_from(start);
                run_level(&mut level, &plan(preset, pose_seed), &dir, stop, progress)
                    .with_context(|| format!("pose {}", t.id))
            })
            .collect();
        runs.into_iter().collect()
    };
    let mut runs = learn(&first, first_starts)?;
    // A pose whose start pose this run did not find is not learned, and said so.
    let mut skipped = Vec::new();
    if !second.is_empty() {
        let done: Vec<PoseResult> = runs.iter().map(|r| r.result().clone()).collect();
        let mut wave = Vec::new();
        let mut starts = Vec::new();
        for t in &second {
            match start_posture(t.id, preset, out, &done, start_poses)? {
                Start::StandInit => starts.push(None),
                Start::From(start) => starts.push(Some(start)),
                Start::Missing { from } => {
                    skipped.push(PoseSkipped { pose: t.id, from });
                    continue;
                }
            }
            wave.push(*t);
        }
        runs.extend(learn(&wave, starts)?);
    }
    progress.finish();
    let (read_back, physics) = tally(&runs, |r| r.physics);
    let results: Vec<PoseResult> = runs.into_iter().map(LevelRun::into_result).collect();
    // Each run's own count, over its whole run: a resumed one adds to what was spent.
    let physics_steps = physics.total();
    // The library holds every pose the directory has learned: an earlier run's poses
    // stay beside this run's (ordered by id).
    let mut all = results.clone();
    for id in 1..=PoseTarget::LAST_ID {
        let file = pose_dir(out, id).join(RESULT_FILE);
        if !all.iter().any(|r| r.id == id) && file.is_file() {
            all.push(crate::runner::rundir::read_summary(&file)?);
        }
    }
    all.sort_by_key(|r| r.id);
    let lib = library(robot, preset_name, &all);
    let library_file = out.join(LIBRARY_FILE);
    write_atomic(&library_file, lib.to_toml(&library_file)?.as_bytes())?;
    let summary = PosesSummary {
        preset: preset_name.to_owned(),
        seed,
        wall_seconds: start.elapsed().as_secs_f64(),
        poses_read_back: read_back,
        pose_run_seconds: results.iter().map(|r| r.wall_s).sum(),
        env_steps: results.iter().map(|r| r.iterations).sum(),
        physics_steps,
        physics,
        region_scale: robot.pose_region_scale,
        poses: results
            .iter()
            .map(|r| PoseRow {
                id: r.id,
                found: r.found,
                iterations: r.iterations,
                zmp_cm: r.zmp_cm,
                joint_deg: r.joint_deg.clone(),
            })
            .collect(),
        skipped,
    };
    write_json(&out.join(crate::runner::rundir::SUMMARY_FILE), &summary)?;
    pictures(robot, preset, &lib, out)?;
    let curves = results
        .iter()
        .map(|r| {
            let files = crate::runner::level::metrics_files(&pose_dir(out, r.id));
            crate::runner::curves::success_curve(&files, &format!("pose {}", r.id))
        })
        .collect::<Result<Vec<_>>>()?;
    crate::runner::curves::write_svg(
        &out.join(crate::runner::curves::FILE),
        "Level 1: training episodes that reached their pose region",
        &curves,
    )?;
    Ok(PosesRun {
        summary,
        results,
        library_file,
    })
}

/// The pose targets of a list of ids (the preset's `pose_learning.poses` when empty)
/// on the robot's sole, refused by id.
pub fn targets(ids: &[u8], preset: &Preset, robot: &RobotModel) -> Result<Vec<PoseTarget>> {
    let (ids, what) = if ids.is_empty() {
        (&preset.pose_learning.poses[..], "pose_learning.poses")
    } else {
        (ids, "--pose")
    };
    ids.iter()
        .map(|&id| {
            PoseTarget::for_robot(id, robot).ok_or_else(|| {
                RunError::argument(what, id, format!("poses are {}", PoseTarget::ID_RANGES))
            })
        })
        .collect()
}

/// The pose library of a set of results (the poses in the order of `results`).
pub fn library(robot: &RobotModel, preset_name: &str, results: &[PoseResult]) -> PoseLibrary {
    let pose = results
        .iter()
        .map(|r| {
            let t = PoseTarget::for_robot(r.id, robot).expect("pose ids are checked when read");
            // Within the joints' ranges, as the servos hold it (a result written before
            // the greedy check clamped its targets may hold one past a range).
            let joint_deg = LibraryPose::joint_deg_in_range(robot, &r.joint_deg);
            LibraryPose {
                id: r.id,
                foot: t.foot,
                region: t.region,
                step: t.step,
                torso_cm: t.torso_cm,
                hand: t.hand,
                found: r.found,
                iterations: r.iterations,
                zmp_cm: r.zmp_cm,
                joint_deg,
            }
        })
        .collect();
    PoseLibrary {
        robot: robot.name.clone(),
        preset: preset_name.to_owned(),
        pose,
        mirrored: false,
    }
}

/// One row of `poses verify`.
#[derive(Debug, Clone, Serialize)]
pub struct VerifyRow {
    /// Pose id.
    pub id: u8,
    /// The ZMP of the target foot after settling, cm.
    pub zmp_cm: Option<[f64; 2]>,
    /// The target met after settling: the ZMP inside the region and, for a stepping
    /// pose, the swing foot inside its ranges.
    pub in_region: bool,
    /// Stood the whole hold time.
    pub stood: bool,
}

/// How long `poses verify` ramps from StandInit to a pose, seconds.
pub const VERIFY_RAMP_S: f64 = 0.5;
/// How long `poses verify` holds a pose by default, seconds.
pub const VERIFY_HOLD_S: f64 = 2.0;

impl VerifyRow {
    /// Inside the region and standing.
    pub fn passes(&self) -> bool {
        self.in_region && self.stood
    }
}

/// Refuses a hold time that is not a positive number of seconds, or longer than 10
/// minutes of simulated time.
pub fn check_hold(hold_s: f64) -> Result<()> {
    if !(hold_s.is_finite() && hold_s > 0.0 && hold_s <= 600.0) {
        return Err(RunError::argument(
            "--hold",
            hold_s,
            "must be a positive number of seconds, at most 600",
        ));
    }
    Ok(())
}

/// Commands each pose of `lib` from StandInit (ramped over `ramp_s`), holds it for
/// `hold_s`, and checks that the ZMP is in its region and the robot stands.
pub fn verify(
    robot: &RobotModel,
    preset: &Preset,
    lib: &PoseLibrary,
    ramp_s: f64,
    hold_s: f64,
) -> Result<Vec<VerifyRow>> {
    check_hold(hold_s)?;
    let mut world = World::new(robot, preset.sim.clone())?;
    lib.pose
        .iter()
        .map(|p| {
            let goal = p.targets(robot)?;
            let target = p.target();
            verify_pose(&mut world, &goal, target, ramp_s, hold_s)
        })
        .collect()
}

/// The check of one pose: from StandInit the servo targets ramp to `goal` over
/// `ramp_s` and hold for `hold_s`; the robot must stand throughout and the target must
/// be met at the end (the target foot's ZMP inside the region, a stepping pose's swing
/// foot inside its ranges).
pub fn verify_pose(
    world: &mut World,
    goal: &Joints<f64>,
    target: PoseTarget,
    ramp_s: f64,
    hold_s: f64,
) -> Result<VerifyRow> {
    world.reset();
    world.ramp_targets(goal, ramp_s)?;
    let mut stood = true;
    let checks = (hold_s / 0.1).round().max(1.0) as usize;
    for _ in 0..checks {
        world.run_for(0.1)?;
        stood &= !world.ground_truth().fell;
    }
    let s = world.sense();
    let reading = PoseReading::sense(world, &s);
    Ok(VerifyRow {
        id: target.id,
        zmp_cm: reading.zmp_cm[target.foot.index()],
        in_region: target.met_by(&reading, 0.0),
        stood,
    })
}

/// Draws each pose of `lib` into `out/pose-NN.png`: commanded from StandInit, held
/// 1.5 s, seen from the side and the front with the robot's centre of pressure in red.
pub fn pictures(
    robot: &RobotModel,
    preset: &Preset,
    lib: &PoseLibrary,
    out: &Path,
) -> Result<Vec<PathBuf>> {
    let mut world = World::new(robot, preset.sim.clone())?;
    let geoms = world.robot_geoms();
    let shapes = world.shapes(&geoms);
    let mut files = Vec::new();
    for p in &lib.pose {
        world.reset();
        world.set_targets_clamped(&p.targets(robot)?);
        world.run_for(1.5)?;
        let mark = world.ground_truth().cop.map(|c| [c[0], c[1], 0.0]);
        let file = out.join(format!("pose-{:02}.png", p.id));
        let placed: Vec<crate::runner::picture::PlacedShape> = shapes
            .iter()
            .cloned()
            .zip(world.geom_poses(&geoms))
            .collect();
        crate::runner::picture::write_png(&file, &placed, mark)?;
        files.push(file);
    }
    Ok(files)
}

/// The posture pose `id`'s episodes begin from (`pose_learning.start_from`), if
/// any: the start pose as this run found it (`done`), else as the run directory
/// holds it, else as the start library holds it, else as the pose's own folder
/// recorded it when it began; [`Start::Missing`] if none has it. A pose that
/// finished before it had a start posture begins at StandInit (it is read back).
fn start_posture(
    id: u8,
    preset: &Preset,
    out: &Path,
    done: &[PoseResult],
    start_poses: Option<&StartPoses>,
) -> Result<Start> {
    let Some(from) = preset.pose_learning.start_of(id) else {
        return Ok(Start::StandInit);
    };
    let recorded = pose_dir(out, id).join(START_FILE);
    if pose_dir(out, id).join(RESULT_FILE).is_file() && !recorded.is_file() {
        // Finished before it had a start posture: it is read back as it is.
        return Ok(Start::StandInit);
    }
    let result_file = pose_dir(out, from).join(RESULT_FILE);
    let joint_deg = if let Some(r) = done.iter().find(|r| r.id == from) {
        r.found.then(|| r.joint_deg.clone())
    } else if result_file.is_file() {
        let r: PoseResult = crate::runner::rundir::read_summary(&result_file)?;
        r.found.then_some(r.joint_deg)
    } else {
        start_poses
            .and_then(|s| s.library.get(from))
            .filter(|p| p.found)
            .map(|p| p.joint_deg.clone())
    };
    let Some(joint_deg) = joint_deg else {
        // A pose begun earlier goes on from the posture it recorded.
        if recorded.is_file() {
            return Ok(Start::From(crate::runner::rundir::read_summary(&recorded)?));
        }
        return Ok(Start::Missing { from });
    };
    Ok(Start::From(StartPosture { from, joint_deg }))
}

/// The refusal of a pose whose start pose is found nowhere.
fn missing_start(id: u8, from: u8, out: &Path, start_poses: Option<&StartPoses>) -> RunError {
    let library = start_poses.map_or(" (and no --start-poses library is given)".to_owned(), |s| {
        format!(", nor {}", s.file.display())
    });
    RunError::invalid(
        "pose_learning.start_from",
        format!("{{ pose = {id}, from = {from} }}"),
        format!(
            "needs pose {from} found: neither this run nor {} has it{library}",
            out.display()
        ),
    )
}

/// Writes pose `id`'s start posture into its folder (`start.json`), or, if the folder
/// has one from an earlier invocation, refuses a different one.
fn record_start(id: u8, start: &StartPosture, out: &Path) -> Result<()> {
    let dir = pose_dir(out, id);
    let file = dir.join(START_FILE);
    if file.is_file() {
        let before: StartPosture = crate::runner::rundir::read_summary(&file)?;
        if before != *start {
            return Err(RunError::invalid(
                format!("{}: joint_deg", file.display()),
                format!("pose {}'s", before.from),
                format!(
                    "differs from the start posture given now (pose {}'s): pose {id} was begun from another; learn it in a new --out",
                    start.from
                ),
            ));
        }
        return Ok(());
    }
    std::fs::create_dir_all(&dir).map_err(io("creating", &dir))?;
    write_json(&file, start)
}

/// Where a `poses learn` run keeps one pose.
pub fn pose_dir(out: &Path, id: u8) -> PathBuf {
    out.join(format!("pose-{id:02}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn result(id: u8, found: bool, knee_deg: f64) -> PoseResult {
        PoseResult {
            id,
            found,
            iterations: 0,
            zmp_cm: None,
            joint_deg: BTreeMap::from([("LKneePitch".to_owned(), knee_deg)]),
            greedy_steps: 0,
            rejected: 0,
            wall_s: 0.0,
            physics: PhysicsSteps::default(),
        }
    }

    #[test]
    fn a_start_posture_is_this_runs_then_the_directorys_then_the_librarys() {
        let preset =
            Preset::parse("[pose_learning]\nstart_from = [{ pose = 2, from = 1 }]\n").unwrap();
        let out = std::env::temp_dir().join(format!("gaitlab-unit-{}-start", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let robot = RobotModel::load(crate::runner::data::resolve_robot("nao"))
            .expect("the shipped NAO loads");
        let library = |knee_deg: f64| StartPoses {
            file: PathBuf::from("lib.toml"),
            library: library(&robot, "test", &[result(1, true, knee_deg)]),
        };
        let at = |done: &[PoseResult], lib: Option<&StartPoses>| {
            start_posture(2, &preset, &out, done, lib).unwrap()
        };
        let knee = |s: Start| match s {
            Start::From(s) => s.joint_deg["LKneePitch"],
            other => panic!("{other:?}"),
        };
        // A pose without a start, and one whose start is found nowhere.
        assert_eq!(
            start_posture(1, &preset, &out, &[], None).unwrap(),
            Start::StandInit
        );
        assert_eq!(at(&[], None), Start::Missing { from: 1 });
        let err = missing_start(2, 1, &out, None).to_string();
        assert!(
            err.contains("needs pose 1 found") && err.contains("--start-poses"),
            "{err}"
        );
        // The library's, the directory's over it, and this run's over both.
        let lib = library(30.0);
        assert_eq!(knee(at(&[], Some(&lib))), 30.0);
        std::fs::create_dir_all(pose_dir(&out, 1)).unwrap();
        write_json(&pose_dir(&out, 1).join(RESULT_FILE), &result(1, true, 40.0)).unwrap();
        assert_eq!(knee(at(&[], Some(&lib))), 40.0);
        let done = [result(1, true, 50.0)];
        assert_eq!(knee(at(&done, Some(&lib))), 50.0);
        // This run's pose 1 not found: no start, whatever the others hold.
        let missed = [result(1, false, 50.0)];
        assert_eq!(at(&missed, Some(&lib)), Start::Missing { from: 1 });
        // Recorded, the start stays, and serves when nothing else has pose 1; another
        // is refused.
        let Start::From(start) = at(&done, None) else {
            panic!("pose 1 is done")
        };
        record_start(2, &start, &out).unwrap();
        record_start(2, &start, &out).unwrap();
        assert_eq!(knee(at(&missed, None)), 50.0);
        let other = StartPosture {
            joint_deg: BTreeMap::from([("LKneePitch".to_owned(), 60.0)]),
            ..start.clone()
        };
        let err = record_start(2, &other, &out).unwrap_err().to_string();
        assert!(err.contains("start.json"), "{err}");
        // A pose finished before it had a start posture is read back without one.
        std::fs::remove_file(pose_dir(&out, 2).join(START_FILE)).unwrap();
        write_json(&pose_dir(&out, 2).join(RESULT_FILE), &result(2, true, 0.0)).unwrap();
        assert_eq!(at(&done, None), Start::StandInit);
        let _ = std::fs::remove_dir_all(&out);
    }
}
