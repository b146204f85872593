//! Level 1 runs: learn the 12 poses (in parallel), write the pose library, verify it.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use gait_env::Env;
use gait_learn::derive_seed_indexed;
use gait_learn::dqn::{CHECKPOINT_FILE, Dqn, GreedyPolicy, Outcome, TrainControl, train};
use gait_robot::{Joints, RobotModel};
use gait_sim::World;
use gait_tasks::{FallDetection, LibraryPose, PoseEnv, PoseLibrary, PoseTarget};
use indicatif::ProgressBar;
use serde::{Deserialize, Serialize};

use crate::fall::FallModule;
use crate::preset::Preset;
use crate::rundir::{write_atomic, write_json};

/// How the pose tasks detect falls.
#[derive(Debug, Clone)]
pub enum FallChoice {
    /// Ground truth.
    GroundTruth,
    /// The learned module, fallen below `threshold`.
    Learned(FallModule, f32),
}

impl FallChoice {
    /// A fresh detector for one environment.
    pub fn detection(&self) -> FallDetection {
        match self {
            FallChoice::GroundTruth => FallDetection::GroundTruth,
            FallChoice::Learned(m, threshold) => FallDetection::Learned {
                classifier: Box::new(m.clone()),
                threshold: *threshold,
            },
        }
    }
}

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
    pub joint_deg: std::collections::BTreeMap<String, f64>,
    /// Module calls of the greedy episode (its length).
    pub greedy_steps: u32,
    /// Greedy successes whose pose failed the direct-command check
    /// (`pose_learning.verify_found`), so that training went on.
    #[serde(default)]
    pub rejected: u32,
    /// Wall time of the run, seconds.
    pub wall_s: f64,
}

/// How a greedy episode of a pose task ended.
struct Greedy {
    goal: bool,
    targets: Joints<f64>,
    zmp_cm: Option<[f64; 2]>,
    steps: u32,
}

/// Runs the greedy policy for one episode.
fn greedy_episode(policy: &mut GreedyPolicy, env: &mut PoseEnv, seed: u64) -> Result<Greedy> {
    let mut obs = env.reset(Some(seed))?;
    let foot = match env.target().foot {
        gait_tasks::FootName::Left => 0,
        gait_tasks::FootName::Right => 1,
    };
    let mut n = 0;
    loop {
        let action = policy.act(&obs, &env.action_mask());
        let step = env.step(action)?;
        n += 1;
        if step.done() {
            let goal = step.reward.term("goal").is_some_and(|g| g > 0.0);
            return Ok(Greedy {
                goal,
                targets: *env.targets(),
                zmp_cm: step.info.zmp_cm[foot],
                steps: n,
            });
        }
        obs = step.observation;
    }
}

/// The result file of a finished pose run (lets an interrupted `poses learn` skip it).
pub const RESULT_FILE: &str = "result.json";

/// What every pose run of one `poses learn` shares.
pub struct PoseJob<'a> {
    /// The robot.
    pub robot: &'a RobotModel,
    /// The settings.
    pub preset: &'a Preset,
    /// Fall detection.
    pub fall: &'a FallChoice,
    /// Set by Ctrl-C: checkpoint and stop.
    pub stop: Option<&'a AtomicBool>,
    /// Progress over all poses, in environment steps.
    pub bar: &'a ProgressBar,
}

/// What one attempt of a pose run (a fresh network) ended with.
struct Attempt {
    greedy: Greedy,
    steps: u64,
    rejected: u32,
}

/// The record a failed attempt leaves in its archive directory.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct AttemptRecord {
    seed: u64,
    steps: u64,
    rejected: u32,
}

/// The record file of an archived attempt.
const ATTEMPT_FILE: &str = "attempt.json";

/// Where the `k`-th failed attempt (1-based) of a pose run is archived.
pub fn attempt_dir(dir: &Path, k: u64) -> PathBuf {
    dir.join(format!("attempt-{k}"))
}

/// The `metrics.jsonl` files of a pose run in order, each with the environment steps
/// spent before it: the archived attempts, then the last one.
pub fn metrics_files(dir: &Path) -> Vec<(PathBuf, u64)> {
    let mut files = Vec::new();
    let mut before = 0;
    for k in 1.. {
        let a = attempt_dir(dir, k);
        let Ok(text) = std::fs::read_to_string(a.join(ATTEMPT_FILE)) else {
            break;
        };
        files.push((a.join("metrics.jsonl"), before));
        before += serde_json::from_str::<AttemptRecord>(&text).map_or(0, |r| r.steps);
    }
    files.push((dir.join("metrics.jsonl"), before));
    files
}

/// Learns one pose in `dir` (resuming from its checkpoint if there is one).
///
/// With `pose_learning.restart_every_steps`, a network that has not found the pose
/// within that many steps is set aside (its files move to `attempt-K/`) and a fresh
/// one, with a seed of its own, gets the next share of `dqn.total_steps`.
pub fn learn_pose(
    job: &PoseJob<'_>,
    target: PoseTarget,
    seed: u64,
    dir: &Path,
) -> Result<PoseResult> {
    let result_file = dir.join(RESULT_FILE);
    if result_file.exists() {
        let text = std::fs::read_to_string(&result_file)?;
        let r: PoseResult = serde_json::from_str(&text)
            .with_context(|| format!("reading {}", result_file.display()))?;
        job.bar.inc(job.preset.dqn.total_steps);
        return Ok(r);
    }
    let start = Instant::now();
    std::fs::create_dir_all(dir)?;
    let total = job.preset.dqn.total_steps;
    let share = match job.preset.pose_learning.restart_every_steps {
        0 => total,
        n => n.min(total),
    };
    let mut spent = 0;
    let mut rejected = 0;
    let mut k = 0;
    while let Ok(text) = std::fs::read_to_string(attempt_dir(dir, k + 1).join(ATTEMPT_FILE)) {
        let record: AttemptRecord = serde_json::from_str(&text)
            .with_context(|| format!("reading {}", attempt_dir(dir, k + 1).display()))?;
        spent += record.steps;
        rejected += record.rejected;
        k += 1;
    }
    job.bar.inc(spent);
    let greedy = loop {
        let attempt_seed = if k == 0 {
            seed
        } else {
            derive_seed_indexed(seed, "pose-attempt", k)
        };
        let budget = share.min(total - spent);
        let last = spent + budget >= total;
        let out = learn_attempt(job, target, attempt_seed, dir, budget)?;
        spent += out.steps;
        rejected += out.rejected;
        if out.greedy.goal || last {
            break out.greedy;
        }
        k += 1;
        archive_attempt(
            dir,
            k,
            &AttemptRecord {
                seed: attempt_seed,
                steps: out.steps,
                rejected: out.rejected,
            },
        )?;
    };
    if greedy.goal {
        job.bar.inc(total - spent);
    }
    let result = PoseResult {
        id: target.id,
        found: greedy.goal,
        iterations: spent,
        zmp_cm: greedy.zmp_cm,
        joint_deg: LibraryPose::joint_deg_from(&greedy.targets),
        greedy_steps: greedy.steps,
        rejected,
        wall_s: start.elapsed().as_secs_f64(),
    };
    write_json(&result_file, &result)?;
    Ok(result)
}

/// Moves the files of a failed attempt into `attempt-K/` through a temporary
/// directory: `attempt-K/` appears complete or not at all, and after an interrupted
/// move the next run redoes the attempt from what is left (deterministically, so to
/// the same end) and moves it again.
fn archive_attempt(dir: &Path, k: u64, record: &AttemptRecord) -> Result<()> {
    let partial = dir.join(format!(".attempt-{k}.partial"));
    std::fs::create_dir_all(&partial)?;
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        if entry.file_type()?.is_file() {
            std::fs::rename(entry.path(), partial.join(entry.file_name()))?;
        }
    }
    write_json(&partial.join(ATTEMPT_FILE), record)?;
    std::fs::rename(&partial, attempt_dir(dir, k))
        .with_context(|| format!("archiving attempt {k} of {}", dir.display()))?;
    Ok(())
}

/// One network's try at a pose, `budget` steps at most, in `dir` (resumed from its
/// checkpoint if there is one).
fn learn_attempt(
    job: &PoseJob<'_>,
    target: PoseTarget,
    seed: u64,
    dir: &Path,
    budget: u64,
) -> Result<Attempt> {
    let PoseJob {
        robot,
        preset,
        fall,
        stop,
        bar,
    } = *job;
    let make = |task: gait_tasks::PoseTaskConfig| -> Result<PoseEnv> {
        let world = World::new(robot, preset.sim.clone())?;
        PoseEnv::new(world, target, task, fall.detection()).map_err(anyhow::Error::msg)
    };
    let mut env = make(preset.pose.clone())?;
    let mut greedy_task = preset.pose.clone();
    if let Some(n) = preset.pose_learning.greedy_max_steps {
        greedy_task.max_episode_steps = greedy_task.max_episode_steps.min(n);
    }
    let mut eval_env = make(greedy_task)?;
    let mut check_world = World::new(robot, preset.sim.clone())?;
    let mut rejected = 0;
    let mut config = preset.dqn.clone();
    config.total_steps = budget;
    let checkpoint = dir.join(CHECKPOINT_FILE);
    let mut dqn = if checkpoint.exists() {
        Dqn::load_checkpoint(&checkpoint, config, seed, &env)?
    } else {
        Dqn::new(config, seed, &env)?
    };
    let header = format!(
        "# pose {} run\nseed = {seed}\nenv_id = {:?}\n\n",
        target.id,
        env.id().to_string()
    );
    write_atomic(
        &dir.join("config.toml"),
        (header + &dqn.config().to_toml()).as_bytes(),
    )?;
    let every = preset.pose_learning.eval_every_steps;
    let eval_seed = derive_seed_indexed(seed, "pose-eval", 0);
    bar.inc(dqn.counters().steps);
    let greedy = loop {
        let before = dqn.counters().steps;
        let next = ((before / every + 1) * every).min(budget);
        let control = TrainControl {
            until_step: Some(next),
            run_dir: Some(dir),
            stop,
        };
        if let Outcome::Interrupted { checkpoint, .. } = train(&mut dqn, &mut env, &control)? {
            bail!(
                "interrupted at step {}; checkpoint {}",
                dqn.counters().steps,
                checkpoint.map_or("(none)".into(), |p| p.display().to_string())
            );
        }
        bar.inc(dqn.counters().steps - before);
        let mut policy = dqn.policy();
        let mut greedy = greedy_episode(&mut policy, &mut eval_env, eval_seed)?;
        if greedy.goal && preset.pose_learning.verify_found {
            let row = verify_pose(
                &mut check_world,
                preset,
                &greedy.targets,
                target,
                VERIFY_RAMP_S,
                VERIFY_HOLD_S,
            )?;
            if !row.passes() {
                rejected += 1;
                greedy.goal = false;
            }
        }
        if greedy.goal || dqn.counters().steps >= budget {
            policy.save(&dir.join("q_network.safetensors"))?;
            break greedy;
        }
    };
    Ok(Attempt {
        greedy,
        steps: dqn.counters().steps,
        rejected,
    })
}

/// The pose library of a set of results (the poses in the order of `results`).
pub fn library(robot: &RobotModel, preset_name: &str, results: &[PoseResult]) -> PoseLibrary {
    let pose = results
        .iter()
        .map(|r| {
            let t = PoseTarget::paper(r.id).expect("paper pose ids");
            LibraryPose {
                id: r.id,
                foot: t.foot,
                region: t.region,
                found: r.found,
                iterations: r.iterations,
                zmp_cm: r.zmp_cm,
                joint_deg: r.joint_deg.clone(),
            }
        })
        .collect();
    PoseLibrary {
        robot: robot.name.clone(),
        preset: preset_name.to_owned(),
        pose,
    }
}

/// One row of `poses verify`.
#[derive(Debug, Clone, Serialize)]
pub struct VerifyRow {
    /// Pose id.
    pub id: u8,
    /// The ZMP of the target foot after settling, cm.
    pub zmp_cm: Option<[f64; 2]>,
    /// Inside the region after settling.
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

/// Commands each pose of `lib` from StandInit (ramped over `ramp_s`), holds it for
/// `hold_s`, and checks that the ZMP is in its region and the robot stands.
pub fn verify(
    robot: &RobotModel,
    preset: &Preset,
    lib: &PoseLibrary,
    ramp_s: f64,
    hold_s: f64,
) -> Result<Vec<VerifyRow>> {
    let mut world = World::new(robot, preset.sim.clone())?;
    lib.pose
        .iter()
        .map(|p| {
            let goal = p.targets().map_err(anyhow::Error::msg)?;
            let target = PoseTarget {
                id: p.id,
                foot: p.foot,
                region: p.region,
            };
            verify_pose(&mut world, preset, &goal, target, ramp_s, hold_s)
        })
        .collect()
}

/// The check of one pose: from StandInit the servo targets ramp to `goal` over
/// `ramp_s` and hold for `hold_s`; the robot must stand throughout and the target
/// foot's ZMP must end inside the region.
pub fn verify_pose(
    world: &mut World,
    preset: &Preset,
    goal: &Joints<f64>,
    target: PoseTarget,
    ramp_s: f64,
    hold_s: f64,
) -> Result<VerifyRow> {
    world.reset();
    let start = world.targets();
    let n = (ramp_s / preset.sim.timestep_s).round().max(1.0) as usize;
    for k in 1..=n {
        let a = k as f64 / n as f64;
        world.set_targets_clamped(&Joints::from_fn(|j| start[j] + a * (goal[j] - start[j])));
        world.step()?;
    }
    let mut stood = true;
    let checks = (hold_s / 0.1).round().max(1.0) as usize;
    for _ in 0..checks {
        world.run_for(0.1)?;
        stood &= !world.ground_truth().fell;
    }
    let s = world.sense();
    let foot = match target.foot {
        gait_tasks::FootName::Left => 0,
        gait_tasks::FootName::Right => 1,
    };
    let zmp_cm = s.zmp[foot].map(|[x, y]| [x * 100.0, y * 100.0]);
    let in_region = zmp_cm.is_some_and(|z| target.region.contains(z));
    Ok(VerifyRow {
        id: target.id,
        zmp_cm,
        in_region,
        stood,
    })
}

/// Draws each pose of `lib` into `out/pose-NN.png`: commanded from StandInit, held
/// 1.5 s, side and front stick figures with the robot's centre of pressure in red.
pub fn pictures(
    robot: &RobotModel,
    preset: &Preset,
    lib: &PoseLibrary,
    out: &Path,
) -> Result<Vec<PathBuf>> {
    let mut world = World::new(robot, preset.sim.clone())?;
    let mut files = Vec::new();
    for p in &lib.pose {
        world.reset();
        world.set_targets_clamped(&p.targets().map_err(anyhow::Error::msg)?);
        world.run_for(1.5)?;
        let mark = world.ground_truth().cop.map(|c| [c[0], c[1], 0.0]);
        let file = out.join(format!("pose-{:02}.png", p.id));
        crate::picture::write_png(&file, &world.skeleton(), mark)?;
        files.push(file);
    }
    Ok(files)
}

/// Where a `poses learn` run keeps one pose.
pub fn pose_dir(out: &Path, id: u8) -> PathBuf {
    out.join(format!("pose-{id:02}"))
}
