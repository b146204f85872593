//! The level runner: one loop for every level and every learner.
//!
//! A [`Level`] says what its environments are, how a greedy check of a policy goes
//! and what counts as a success, and which success it keeps ([`Keep`]). A
//! [`gait_learn::Learner`] trains. [`run_level`] alternates the two: train until the
//! next multiple of `check_every_steps`, check the greedy policy once, keep the first
//! or the best success, stop when the budget is spent (or at the first success for
//! [`Keep::First`]), save the kept policy and the level's typed result. With
//! `restart_every_steps`, a learner that has found nothing by then is set aside in
//! `attempt-K/` and a fresh one, seeded apart, takes the next share of the budget.
//!
//! Every step is resumable: the learner checkpoints into the run directory when
//! stopped, archived attempts are moved in whole, and a finished run's result file is
//! read back instead of learned again.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use gait_env::Env;
use gait_learn::{LearnerConfig, OpenLearner, Policy, Trained, derive_seed_indexed, open_learner};
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::runner::error::{Result, RunError, io, parse};
use crate::runner::progress::Progress;
use crate::runner::rundir::{write_atomic, write_json};

/// Which success of the greedy checks a level keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Keep {
    /// The first: learning stops there (a pose is found once).
    First,
    /// The one with the lowest score over the whole budget (the fastest walk).
    Best,
}

/// What one greedy check of a policy found.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct Check<O> {
    /// Whether the episode is a success of the level.
    pub success: bool,
    /// The episode met the level's goal but a further check of the level refused it
    /// (a pose that, commanded directly, misses its region); `success` is then false.
    pub rejected: bool,
    /// Lower is better, among successes (for [`Keep::Best`]).
    pub score: f64,
    /// What the level needs of the episode for its result.
    pub outcome: O,
}

/// What an environment is built for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Purpose {
    /// Training episodes (which a level may randomise).
    Train,
    /// The greedy checks (the nominal task).
    Check,
}

/// A level of the hierarchy, as the runner sees it: poses, an activity, a task.
pub trait Level {
    /// Its environment.
    type Env: Env<Space: OpenLearner> + Send + 'static;
    /// What a greedy check keeps of its episode.
    type Outcome: Clone + Serialize + DeserializeOwned;
    /// Its typed result, written to [`Level::result_file`] and read back on resume.
    type Result: Serialize + DeserializeOwned;

    /// The label its random streams derive from (`pose`: `pose-eval`,
    /// `pose-attempt`).
    fn seed_label(&self) -> &'static str;
    /// The result file inside the run directory.
    fn result_file(&self) -> &'static str;
    /// The kept policy's file inside the run directory.
    fn policy_file(&self) -> &'static str;
    /// Which success it keeps.
    fn keep(&self) -> Keep;
    /// A header line for the run directory's `config.toml` (what is learned).
    fn describe(&self) -> String;
    /// Builds an environment.
    fn make_env(&self, purpose: Purpose) -> Result<Self::Env>;
    /// One greedy episode of `policy` in `env`, reset with `seed`, and its verdict.
    fn check(
        &mut self,
        policy: &mut dyn Policy<<Self::Env as Env>::Space>,
        env: &mut Self::Env,
        seed: u64,
    ) -> Result<Check<Self::Outcome>>;
    /// The result of a finished run.
    fn result(&self, learned: Learned<Self::Outcome>) -> Self::Result;
    /// What a finished run in `dir` is as a gait for `eval` and `view`, for `robot`
    /// (a walker walks; a pose is held). The gait names of `gaitlab eval` map to it
    /// (`walker:DIR`, `pose:DIR`; see [`crate::gaits::by_name`]).
    fn gait(
        dir: &Path,
        robot: &gait_robot::RobotModel,
    ) -> Result<Box<dyn crate::runner::gait::Gait>>
    where
        Self: Sized;
}

/// How a level is learned: the learner, its budget and the rhythm of the checks.
#[derive(Debug, Clone)]
pub struct LevelPlan {
    /// The algorithm with its configuration; its `total_steps` is the budget of
    /// the whole run.
    pub learner: LearnerConfig,
    /// Environment steps between greedy checks.
    pub check_every_steps: u64,
    /// Steps after which a learner that has kept nothing makes way for a fresh one;
    /// 0 = never.
    pub restart_every_steps: u64,
    /// The run's seed (attempt 0 uses it; attempt k a seed derived from it).
    pub seed: u64,
}

/// What a run learned.
#[derive(Debug, Clone)]
pub struct Learned<O> {
    /// The kept check (the first or the best success), if any.
    pub kept: Option<Check<O>>,
    /// The last check of the last attempt.
    pub last: Check<O>,
    /// Environment steps, over all attempts, until the first success (or the whole
    /// budget without one).
    pub steps_to_first_success: Option<u64>,
    /// Environment steps of the whole run, over all attempts.
    pub steps: u64,
    /// Checks whose success the level rejected, over all attempts.
    pub rejected: u32,
    /// Wall time of the run, over all attempts and every invocation that worked on
    /// it (a resumed run adds to what the interrupted one had spent), seconds.
    pub wall_s: f64,
    /// Physics steps the run simulated, over all attempts and every invocation that
    /// worked on it (steps after the last record of a killed process are lost).
    pub physics: PhysicsSteps,
}

/// Physics steps a run simulated, by what for.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct PhysicsSteps {
    /// In training episodes.
    pub training: u64,
    /// In greedy checks (and what a level's check simulates besides, such as a
    /// pose's direct-command check).
    pub checks: u64,
}

impl PhysicsSteps {
    /// Both.
    pub fn total(&self) -> u64 {
        self.training + self.checks
    }
}

impl std::ops::Add for PhysicsSteps {
    type Output = PhysicsSteps;
    fn add(self, o: PhysicsSteps) -> PhysicsSteps {
        PhysicsSteps {
            training: self.training + o.training,
            checks: self.checks + o.checks,
        }
    }
}

/// How [`run_level`] ended.
pub enum LevelRun<R> {
    /// Learned now.
    Learned(R),
    /// Read back from the result file of an earlier invocation.
    ReadBack(R),
}

impl<R> LevelRun<R> {
    /// The result, however it came.
    pub fn result(&self) -> &R {
        match self {
            LevelRun::Learned(r) | LevelRun::ReadBack(r) => r,
        }
    }

    /// The result, however it came.
    pub fn into_result(self) -> R {
        match self {
            LevelRun::Learned(r) | LevelRun::ReadBack(r) => r,
        }
    }
}

/// What a set of level runs of one invocation adds up to: how many were read back,
/// and the physics steps of them all, read back or learned now, each over its whole
/// run (`physics` picks them out of a result).
pub fn tally<R>(
    runs: &[LevelRun<R>],
    physics: impl Fn(&R) -> PhysicsSteps,
) -> (usize, PhysicsSteps) {
    runs.iter()
        .fold((0, PhysicsSteps::default()), |(back, sum), run| match run {
            LevelRun::Learned(r) => (back, sum + physics(r)),
            LevelRun::ReadBack(r) => (back + 1, sum + physics(r)),
        })
}

/// The record an archived attempt leaves (`attempt.json`).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct AttemptRecord {
    seed: u64,
    steps: u64,
    rejected: u32,
    /// Its physics steps (absent in records written before they were kept: 0).
    #[serde(default)]
    physics: PhysicsSteps,
    /// Its wall time, seconds (absent in records written before: 0).
    #[serde(default)]
    wall_s: f64,
}

/// The record file of an archived attempt.
const ATTEMPT_FILE: &str = "attempt.json";

/// Where the `k`-th failed attempt (1-based) of a run is archived.
pub fn attempt_dir(dir: &Path, k: u64) -> PathBuf {
    dir.join(format!("attempt-{k}"))
}

/// The `metrics.jsonl` files of a run in order, each with the environment steps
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

/// Learns `level` in `dir` by `plan`, resuming whatever an earlier invocation left
/// there. `progress` counts environment steps (the whole budget for a run read
/// back).
pub fn run_level<L: Level>(
    level: &mut L,
    plan: &LevelPlan,
    dir: &Path,
    stop: Option<&AtomicBool>,
    progress: &dyn Progress,
) -> Result<LevelRun<L::Result>> {
    let total = plan.learner.total_steps();
    let result_file = dir.join(level.result_file());
    if result_file.exists() {
        let text = std::fs::read_to_string(&result_file).map_err(io("reading", &result_file))?;
        let r = serde_json::from_str(&text).map_err(parse("reading", &result_file))?;
        progress.inc(total);
        return Ok(LevelRun::ReadBack(r));
    }
    std::fs::create_dir_all(dir).map_err(io("creating", dir))?;
    let share = match plan.restart_every_steps {
        0 => total,
        n => n.min(total),
    };
    // Attempts archived by an earlier invocation count as spent.
    let (mut spent, mut rejected, mut k) = (0, 0, 0);
    let (mut physics, mut wall_s) = (PhysicsSteps::default(), 0.0);
    while let Ok(text) = std::fs::read_to_string(attempt_dir(dir, k + 1).join(ATTEMPT_FILE)) {
        let record: AttemptRecord = serde_json::from_str(&text).map_err(parse(
            "reading",
            &attempt_dir(dir, k + 1).join(ATTEMPT_FILE),
        ))?;
        spent += record.steps;
        rejected += record.rejected;
        physics = physics + record.physics;
        wall_s += record.wall_s;
        k += 1;
    }
    progress.inc(spent);
    let label = level.seed_label();
    let (attempt, attempt_steps) = loop {
        let seed = if k == 0 {
            plan.seed
        } else {
            derive_seed_indexed(plan.seed, &format!("{label}-attempt"), k)
        };
        let budget = share.min(total - spent);
        let last = spent + budget >= total;
        let out = run_attempt(level, plan, seed, budget, dir, stop, progress)?;
        rejected += out.rejected;
        physics = physics + out.physics;
        wall_s += out.wall_s;
        let attempt_steps = out.steps;
        if out.kept.is_some() || last {
            break (out, attempt_steps);
        }
        k += 1;
        spent += out.steps;
        archive_attempt(
            dir,
            k,
            &AttemptRecord {
                seed,
                steps: out.steps,
                rejected: out.rejected,
                physics: out.physics,
                wall_s: out.wall_s,
            },
        )?;
    };
    let steps = spent + attempt_steps;
    if level.keep() == Keep::First && attempt.kept.is_some() {
        // Learning stopped early: the rest of the budget is not spent.
        progress.inc(total - steps);
    }
    let learned = Learned {
        kept: attempt.kept,
        last: attempt.last,
        steps_to_first_success: attempt.first_success.map(|s| spent + s),
        steps,
        rejected,
        wall_s,
        physics,
    };
    let result = level.result(learned);
    write_json(&result_file, &result)?;
    Ok(LevelRun::Learned(result))
}

/// What one attempt (one learner) ended with.
struct Attempt<O> {
    kept: Option<Check<O>>,
    last: Check<O>,
    first_success: Option<u64>,
    steps: u64,
    rejected: u32,
    /// Over every invocation that worked on it.
    physics: PhysicsSteps,
    /// Over every invocation that worked on it, seconds.
    wall_s: f64,
}

/// What an attempt in progress has checked and kept, written after every check
/// (after the kept policy), so that a resumed attempt neither forgets a success nor
/// checks the same step twice.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
#[serde(bound = "O: Serialize + DeserializeOwned")]
struct AttemptState<O> {
    /// The learner's step count at the last check.
    checked_at: Option<u64>,
    /// Its step count at the first success.
    first_success: Option<u64>,
    /// Successes the level rejected.
    rejected: u32,
    /// The kept check; its policy is the level's policy file.
    kept: Option<Check<O>>,
    /// The last check.
    last: Option<Check<O>>,
    /// The attempt's physics steps until this state was written, over every
    /// invocation (absent in files written before they were kept: 0).
    #[serde(default)]
    physics: PhysicsSteps,
    /// The attempt's wall time until this state was written, seconds, likewise.
    #[serde(default)]
    wall_s: f64,
}

/// The state file of an attempt in progress.
const STATE_FILE: &str = "level_state.json";

/// One learner's try, `budget` steps at most, in `dir` (resumed from its checkpoint
/// and state if there are some): train, check, keep, until the budget or the first
/// success.
fn run_attempt<L: Level>(
    level: &mut L,
    plan: &LevelPlan,
    seed: u64,
    budget: u64,
    dir: &Path,
    stop: Option<&AtomicBool>,
    progress: &dyn Progress,
) -> Result<Attempt<L::Outcome>> {
    let mut envs = vec![level.make_env(Purpose::Train)?];
    let mut check_env = level.make_env(Purpose::Check)?;
    let config = plan.learner.with_total_steps(budget);
    let mut learner = open_learner(&config, seed, &envs[0], dir)?;
    // A learner that steps several environments side by side gets them all.
    while envs.len() < learner.parallel_envs() {
        envs.push(level.make_env(Purpose::Train)?);
    }
    let header = format!(
        "# {} run\nseed = {seed}\nenv_id = {:?}\n\n",
        level.describe(),
        envs[0].id().to_string()
    );
    write_atomic(
        &dir.join("config.toml"),
        (header + &learner.config_toml()).as_bytes(),
    )?;
    let state_file = dir.join(STATE_FILE);
    let mut state: AttemptState<L::Outcome> = match std::fs::read_to_string(&state_file) {
        Ok(text) => serde_json::from_str(&text).map_err(parse("reading", &state_file))?,
        Err(_) => AttemptState {
            checked_at: None,
            first_success: None,
            rejected: 0,
            kept: None,
            last: None,
            physics: PhysicsSteps::default(),
            wall_s: 0.0,
        },
    };
    // What earlier invocations spent on this attempt, to which this one adds.
    let (spent_physics, spent_wall_s, start) = (state.physics, state.wall_s, Instant::now());
    let check_seed = derive_seed_indexed(seed, &format!("{}-eval", level.seed_label()), 0);
    let every = plan.check_every_steps;
    let keep = level.keep();
    let policy_file = dir.join(level.policy_file());
    // This thread's physics steps, counted apart for training and checks (a level
    // run keeps to one thread), over every invocation.
    let mut physics = spent_physics;
    let counted = gait_sim::thread_physics_steps;
    progress.inc(learner.steps());
    loop {
        let steps = learner.steps();
        let checked = state.checked_at == Some(steps);
        if checked && ((keep == Keep::First && state.kept.is_some()) || steps >= budget) {
            break;
        }
        // Checks fall on multiples of `every` and at the budget; a resumed learner
        // that stands on one not yet checked is checked before it trains on.
        let check_point = steps > 0 && (steps % every == 0 || steps >= budget);
        if checked || !check_point {
            let next = ((steps / every + 1) * every).min(budget);
            let before = counted();
            let trained = learner.train_until(&mut envs, next, dir, stop)?;
            physics.training += counted() - before;
            if let Trained::Stopped { checkpoint } = trained {
                // The resumed run goes on from the learner's checkpoint at this step:
                // what was spent up to it is recorded for it to add to.
                state.physics = physics;
                state.wall_s = spent_wall_s + start.elapsed().as_secs_f64();
                write_json(&state_file, &state)?;
                return Err(RunError::Interrupted {
                    steps: learner.steps(),
                    checkpoint,
                });
            }
            progress.inc(learner.steps() - steps);
        }
        let steps = learner.steps();
        let mut policy = learner.greedy_policy();
        let before = counted();
        let check = level.check(policy.as_mut(), &mut check_env, check_seed)?;
        physics.checks += counted() - before;
        state.rejected += u32::from(check.rejected);
        if check.success {
            state.first_success.get_or_insert(steps);
            let better = state.kept.as_ref().is_none_or(|k| check.score < k.score);
            if state.kept.is_none() || keep == Keep::Best && better {
                // A policy is a copy of the network: the one checked is the one kept.
                policy.save(&policy_file)?;
                state.kept = Some(check.clone());
            }
        }
        state.last = Some(check);
        state.checked_at = Some(steps);
        state.physics = physics;
        state.wall_s = spent_wall_s + start.elapsed().as_secs_f64();
        write_json(&state_file, &state)?;
    }
    if state.kept.is_none() {
        learner.greedy_policy().save(&policy_file)?;
    }
    Ok(Attempt {
        last: state.last.ok_or(RunError::Internal {
            what: "an attempt ends on a check",
        })?,
        kept: state.kept,
        first_success: state.first_success,
        steps: learner.steps(),
        rejected: state.rejected,
        physics,
        wall_s: spent_wall_s + start.elapsed().as_secs_f64(),
    })
}

/// Moves the files of a failed attempt into `attempt-K/` through a temporary
/// directory: `attempt-K/` appears complete or not at all, and after an interrupted
/// move the next run redoes the attempt from what is left (deterministically, so to
/// the same end) and moves it again.
fn archive_attempt(dir: &Path, k: u64, record: &AttemptRecord) -> Result<()> {
    let partial = dir.join(format!(".attempt-{k}.partial"));
    std::fs::create_dir_all(&partial).map_err(io("creating", &partial))?;
    for entry in std::fs::read_dir(dir).map_err(io("listing", dir))? {
        let entry = entry.map_err(io("listing", dir))?;
        let path = entry.path();
        if entry
            .file_type()
            .map_err(io("reading the type of", &path))?
            .is_file()
        {
            let to = partial.join(entry.file_name());
            std::fs::rename(&path, &to).map_err(|source| RunError::Rename {
                from: path,
                to,
                source,
            })?;
        }
    }
    write_json(&partial.join(ATTEMPT_FILE), record)?;
    let archive = attempt_dir(dir, k);
    std::fs::rename(&partial, &archive).map_err(|source| {
        RunError::Rename {
            from: partial.clone(),
            to: archive,
            source,
        }
        .context(format!("archiving attempt {k} of {}", dir.display()))
    })?;
    Ok(())
}
