//! `activity learn` as a library call: one level-2 activity beyond walking forward
//! (a walk backward, a side step, a turn in place; [`Activity`]) learned over a pose
//! library as the preset learns its walk, then its trials, measured by that
//! activity's own goal.
//!
//! The run directory holds the run's `config.toml`, `poses.toml`, the fall module
//! (`fall/`), the walker in `walker/` (`walker_run.json`, `walker.safetensors`,
//! metrics, checkpoints), `summary.json`, `trials.json`, `trials_robust.json` and
//! `replay.html`; `eval` and `view` run it as `activity:DIR`.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use gait_learn::derive_seed_indexed;
use gait_learn::dqn::GreedyPolicy;
use gait_robot::RobotModel;
use gait_tasks::{Activity, PoseLibrary, WalkObserver, WalkTaskConfig};
use serde::{Deserialize, Serialize};

use crate::eval::trials::{EvalSummary, evaluate, evaluate_recorded};
use crate::levels::walk::{
    WALKER_FILE, WALKER_NET, WalkLevel, WalkerFile, WalkerGait, WalkerResult,
};
use crate::levels::walk_run::{
    REPLAY_FILE, check_action_times, check_robust_trials, paper_trials, robust_trials,
};
use crate::runner::error::{Result, ResultExt, RunError, io};
use crate::runner::fall::FallModule;
use crate::runner::level::{LevelPlan, run_level};
use crate::runner::preset::Preset;
use crate::runner::progress::Progress;
use crate::runner::prologue::RunStart;
use crate::runner::rundir::{SUMMARY_FILE, write_atomic, write_json};

/// The preset tables an activity run reads (a change to one blocks a resume); its
/// own `[activity.NAME]` (laid over `[walk]`) is compared as the run header's `task`,
/// so that another activity's table may change.
pub const ACTIVITY_TABLES: &[&str] = &["sim", "fall", "walk_learning", "walk_dqn"];

pub use crate::levels::walk::{WALKER_DIR, load_activity};

/// An `activity learn` run.
pub struct ActivityJob<'a> {
    /// The robot.
    pub robot: &'a RobotModel,
    /// The settings; the activity's task is its `[activity.NAME]`.
    pub preset: &'a Preset,
    /// The preset's name.
    pub preset_name: &'a str,
    /// The activity.
    pub activity: Activity,
    /// The poses it acts with (the library's found ones, [`crate::levels::walk_run::walk_library`]).
    pub library: &'a PoseLibrary,
    /// Where the library was read from.
    pub library_path: &'a Path,
    /// Root seed.
    pub seed: u64,
    /// The run directory.
    pub out: &'a Path,
    /// A trained fall module given by the user, in place of building one.
    pub fall_module: Option<FallModule>,
    /// Trials of the harder test (start perturbed by up to 2° a joint, sensor noise).
    pub robust_trials: usize,
    /// Set by Ctrl-C.
    pub stop: Option<&'a AtomicBool>,
}

/// What `activity learn` writes to `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActivitySummary {
    /// The activity.
    pub activity: Activity,
    /// The preset's name.
    pub preset: String,
    /// Root seed.
    pub seed: u64,
    /// The pose library's path.
    pub poses: String,
    /// The action time, seconds.
    pub action_time_s: f64,
    /// The goal in the activity's measure: metres walked, degrees turned, or the
    /// torso's height above the feet, metres (sitting down: at most; standing up: at
    /// least).
    pub goal: f64,
    /// Its unit, `m` or `deg`.
    pub goal_unit: String,
    /// A turn's or a posture's drift limit, metres (None for a walk).
    pub drift_limit_m: Option<f64>,
    /// Whether a greedy episode reached the goal.
    pub reached: bool,
    /// The kept greedy episode's pose ids, in order.
    pub poses_used: Vec<u8>,
    /// Its progress by the robot's own account, in the goal's unit (a posture: the
    /// metres its torso moved its way).
    pub kept_progress: Option<f64>,
    /// Its time to the goal, seconds.
    pub time_to_goal_s: Option<f64>,
    /// Environment steps until a greedy episode first reached the goal or came
    /// [`crate::levels::walk::COURSE_KEEP_SHARE`] of the way.
    pub iterations_to_converge: Option<u64>,
    /// Environment steps of the run.
    pub env_steps: u64,
    /// Wall time of this invocation, trials included, seconds.
    pub wall_seconds: f64,
    /// The 10 trials from the exact standing state, measured by ground truth.
    pub trials: EvalSummary,
    /// The harder trials (start perturbed by up to 2° a joint, sensor noise).
    pub robust: EvalSummary,
    /// The activity directory this one is the mirror image of (`activity mirror`;
    /// its learning figures are that one's), if it is one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mirror_of: Option<String>,
}

/// What an `activity learn` run produced.
pub struct ActivityRun {
    /// Its summary (also in `summary.json`).
    pub summary: ActivitySummary,
    /// The walker's result.
    pub result: WalkerResult,
}

/// The task of `activity` in `preset` (checked against its physics when the preset
/// was read), its action time within what a run allows.
pub fn activity_task(preset: &Preset, activity: Activity) -> Result<WalkTaskConfig> {
    let task = preset.activity_task(activity)?;
    check_action_times(preset, &[task.action_time_s], "activity action_time_s")?;
    Ok(task)
}

/// Runs `activity learn`: claims the directory, learns the activity's walker (or
/// reads back a finished one, or resumes), runs its trials (recording trial 0 as a
/// replay page) and writes the summary.
pub fn run_activity(job: ActivityJob<'_>, progress: &dyn Progress) -> Result<ActivityRun> {
    let (robot, preset, out) = (job.robot, job.preset, job.out);
    let task = activity_task(preset, job.activity)?;
    check_robust_trials(job.robust_trials)?;
    preset.validate_learners()?;
    task.check_against(job.library, robot)?;
    // The activities its training starts from are read before anything is written.
    for (i, dir) in preset.walk_learning.train_start_from.iter().enumerate() {
        load_activity(dir, robot)
            .with_context(|| format!("walk_learning.train_start_from[{i}]"))?;
    }
    let (_lock, fall) = RunStart {
        out,
        kind: "activity",
        robot,
        preset,
        preset_name: job.preset_name,
        seed: job.seed,
        extra: &[
            format!("learns = {:?}", job.activity.name()),
            format!("task = {}", toml::Value::try_from(&task)?),
        ],
        tables: ACTIVITY_TABLES,
        poses: Some((job.library, job.library_path)),
    }
    .claim_with_fall(job.fall_module.clone(), progress)?;
    let start = std::time::Instant::now();
    progress.stage(job.activity.name(), preset.walk_dqn.total_steps, "steps");
    let mut level = WalkLevel::with_task(robot, preset, job.library, &fall, task.clone());
    let plan = LevelPlan {
        learner: preset.walk_learner(),
        check_every_steps: preset.walk_learning.eval_every_steps,
        restart_every_steps: 0,
        seed: derive_seed_indexed(job.seed, job.activity.name(), 0),
    };
    let walker = out.join(WALKER_DIR);
    let run = run_level(&mut level, &plan, &walker, job.stop, progress)?;
    progress.finish();
    let result = run.into_result().result;

    let summary = measure(
        &Measured {
            robot,
            preset,
            preset_name: job.preset_name,
            activity: job.activity,
            task: &task,
            poses: job.library_path,
            seed: job.seed,
            out,
            robust_trials: job.robust_trials,
            mirror_of: None,
        },
        &result,
        start,
        progress,
    )?;
    Ok(ActivityRun { summary, result })
}

/// An `activity mirror` run: a learned activity's mirror image, measured.
pub struct MirrorJob<'a> {
    /// The robot; it must have a mirror (`[mirror]` in its file).
    pub robot: &'a RobotModel,
    /// The settings of the trials (`[sim]`) and the directory's claim.
    pub preset: &'a Preset,
    /// The preset's name.
    pub preset_name: &'a str,
    /// The activity directory to mirror (`activity learn`'s).
    pub from: &'a Path,
    /// The new activity directory.
    pub out: &'a Path,
    /// Root seed of the trials.
    pub seed: u64,
    /// Trials of the harder test.
    pub robust_trials: usize,
}

/// Runs `activity mirror`: writes into `job.out` the mirror image of the activity
/// learned in `job.from` (a left turn's is a right turn, a left side step's a right
/// one, any other activity's its own mirror image), then its trials and summary, as
/// `activity learn` does; `eval` and `view` run it as `activity:DIR`, and a level-3
/// task acts with it.
///
/// The mirror image is made, not learned again: its network is the original's with
/// its inputs permuted and signed ([`gait_tasks::WalkObserver::mirror`],
/// [`gait_learn::nn::Mlp::with_inputs_mapped`]), so that what it sees is what the
/// original would see in the mirror; its action `a` commands the mirror image of
/// pose `a` ([`PoseLibrary::mirrored`]). On a robot whose two sides are the same
/// it acts as the original does, reflected; the trials measure how nearly.
pub fn mirror_activity(job: MirrorJob<'_>, progress: &dyn Progress) -> Result<ActivitySummary> {
    let (robot, from, out) = (job.robot, job.from, job.out);
    check_robust_trials(job.robust_trials)?;
    let start = std::time::Instant::now();
    let source = from.join(WALKER_DIR);
    let file = source.join(WALKER_FILE);
    if !file.is_file() {
        return Err(RunError::argument(
            "DIR",
            from.display(),
            format!(
                "holds no learned activity (no {WALKER_DIR}/{WALKER_FILE}); `gaitlab activity learn` writes one"
            ),
        ));
    }
    let walker = WalkerFile::read(&source)?;
    let mirror = robot.mirror.as_ref().ok_or_else(|| {
        RunError::argument(
            "--robot",
            &robot.name,
            format!("has no [mirror] in {}", robot.toml_path.display()),
        )
    })?;
    let activity = walker.task.activity;
    let observer = WalkObserver::new(robot, &walker.task, 1.0, walker.library.pose.len());
    let map = observer.mirror(mirror).ok_or_else(|| {
        let what = if activity.reads_hand() {
            "a gesture of one hand".to_owned()
        } else {
            format!("the observation {:?}", walker.task.observation)
        };
        RunError::argument(
            "DIR",
            from.display(),
            format!("learned {activity}: {what} has no mirror image here"),
        )
    })?;
    let policy = GreedyPolicy::load(&source.join(WALKER_NET), None)?;
    let network = policy.q_network().with_inputs_mapped(&map)?;
    let task = WalkTaskConfig {
        activity: activity.mirrored(),
        ..walker.task.clone()
    };
    let library = walker.library.mirrored(robot)?;

    let _lock = RunStart {
        out,
        kind: "activity mirror",
        robot,
        preset: job.preset,
        preset_name: job.preset_name,
        seed: job.seed,
        extra: &[
            format!("mirrors = {:?}", from.display().to_string()),
            format!("task = {}", toml::Value::try_from(&task)?),
        ],
        tables: ACTIVITY_TABLES,
        poses: None,
    }
    .claim()?;
    // A finished mirror of the same activity is read back, as a finished run is.
    let summary_file = out.join(SUMMARY_FILE);
    if summary_file.is_file() {
        return crate::runner::rundir::read_summary(&summary_file);
    }
    let poses = out.join("poses.toml");
    write_atomic(&poses, library.to_toml(&poses)?.as_bytes())?;
    let dir = out.join(WALKER_DIR);
    std::fs::create_dir_all(&dir).map_err(io("creating", &dir))?;
    GreedyPolicy::new(network).save(&dir.join(WALKER_NET))?;
    let result = walker.result.clone();
    write_json(
        &dir.join(WALKER_FILE),
        &WalkerFile {
            task: task.clone(),
            library,
            ..walker
        },
    )?;
    measure(
        &Measured {
            robot,
            preset: job.preset,
            preset_name: job.preset_name,
            activity: task.activity,
            task: &task,
            poses: &poses,
            seed: job.seed,
            out,
            robust_trials: job.robust_trials,
            mirror_of: Some(from.display().to_string()),
        },
        &result,
        start,
        progress,
    )
}

/// What [`measure`] runs the trials of and writes the summary for.
struct Measured<'a> {
    robot: &'a RobotModel,
    preset: &'a Preset,
    preset_name: &'a str,
    activity: Activity,
    task: &'a WalkTaskConfig,
    poses: &'a Path,
    seed: u64,
    out: &'a Path,
    robust_trials: usize,
    mirror_of: Option<String>,
}

/// Runs the trials of the walker in `m.out` (recording trial 0 as a replay page)
/// and writes them and the summary.
fn measure(
    m: &Measured<'_>,
    result: &WalkerResult,
    start: std::time::Instant,
    progress: &dyn Progress,
) -> Result<ActivitySummary> {
    let (robot, preset, task, out) = (m.robot, m.preset, m.task, m.out);
    progress.stage("trials", (10 + m.robust_trials) as u64, "trials");
    let mut gait = WalkerGait::load(&out.join(WALKER_DIR), robot)?;
    let (nominal, replay) = evaluate_recorded(
        &mut gait,
        robot,
        &preset.sim,
        &paper_trials(task, m.seed),
        &mut |_| progress.inc(1),
    )?;
    let robust = evaluate(
        &mut gait,
        robot,
        &preset.sim,
        &robust_trials(task, m.robust_trials, m.seed),
        &mut |_| progress.inc(1),
    )?;
    progress.finish();
    write_json(&out.join("trials.json"), &nominal)?;
    write_json(&out.join("trials_robust.json"), &robust)?;
    write_atomic(&out.join(REPLAY_FILE), replay.to_html().as_bytes())?;

    let summary = ActivitySummary {
        activity: m.activity,
        preset: m.preset_name.to_owned(),
        seed: m.seed,
        poses: crate::runner::rundir::absolute(m.poses)
            .display()
            .to_string(),
        action_time_s: task.action_time_s,
        goal: m.activity.goal(&task.goals()),
        goal_unit: m.activity.measure().unit().to_owned(),
        drift_limit_m: m.activity.in_place().then_some(task.drift_limit_m),
        reached: result.reached,
        poses_used: result.poses_used.clone(),
        kept_progress: result.kept_distance_m,
        time_to_goal_s: result.time_to_goal_s,
        iterations_to_converge: result.iterations_to_converge,
        env_steps: result.steps,
        wall_seconds: start.elapsed().as_secs_f64(),
        trials: nominal.summary,
        robust: robust.summary,
        mirror_of: m.mirror_of.clone(),
    };
    write_json(&out.join(SUMMARY_FILE), &summary)?;
    Ok(summary)
}

impl ActivitySummary {
    /// The goal in words: `1 m`, `90° (the feet within 10 cm)`, `the torso at most
    /// 0.21 m above the feet (the feet within 10 cm)`.
    pub fn goal_words(&self) -> String {
        let within = self.drift_limit_m.map_or(String::new(), |d| {
            format!(" (the feet within {:.0} cm)", 100.0 * d)
        });
        self.activity.measure().goal_words(self.goal, &within)
    }

    /// How far the kept greedy episode came, in words (`0.17 m`, `84.0°`, `the
    /// torso 3.2 cm its way`), if it was measured.
    pub fn kept_words(&self) -> Option<String> {
        let p = self.kept_progress?;
        Some(self.activity.measure().progress_words(p))
    }
}

/// Where a reproduction keeps its activities (`activities/NAME`) and its task.
pub const ACTIVITIES_DIR: &str = "activities";

/// The work of an [`After`]: it reports into the progress it is given.
pub type AfterRun<'a, T> = Box<dyn FnOnce(&dyn Progress) -> Result<T> + Send + 'a>;

/// A run that acts with some of the activities ([`activities_of_run`]): it starts
/// as soon as those are learned, beside the others still learning. The level-3 task.
pub struct After<'a, T> {
    /// The activities it needs.
    pub needs: &'a [Activity],
    /// Its units of progress (steps and trials), counted into the activities' stage.
    pub units: u64,
    /// The run; what it reports is counted into that stage too.
    pub run: AfterRun<'a, T>,
}

/// What a job of [`activities_of_run`] gives.
enum Finished<T> {
    Activity(Box<ActivitySummary>),
    After(T),
}

/// Learns every activity of `preset` (its `[activity.NAME]` tables) on `library`
/// into `out/activities/NAME`, reading back those already finished, and mirrors
/// those `[reproduce] mirrored` names from their twins once these are learned; with
/// `after`, runs it as soon as the activities it needs are done. As many runs at a
/// time as rayon has threads ([`crate::levels::schedule::run_jobs`]): first the mirrors
/// and `after` once they can start, then the activities `after` needs, then the
/// rest, each group led by those `[reproduce] first` names, in its order, and then
/// in the preset's. Each run is the same whatever runs beside it.
/// The summaries, in the preset's order, and what `after` gave.
#[allow(clippy::too_many_arguments)]
pub fn activities_of_run<T: Send>(
    out: &Path,
    robot: &RobotModel,
    preset: &Preset,
    preset_name: &str,
    library: &PoseLibrary,
    library_path: &Path,
    fall_module: &FallModule,
    seed: u64,
    robust_trials: usize,
    stop: Option<&AtomicBool>,
    after: Option<After<'_, T>>,
    progress: &dyn Progress,
) -> Result<(Vec<ActivitySummary>, Option<T>)> {
    use crate::levels::schedule::{Job, run_jobs};
    let names = preset.activities();
    let needs = after.as_ref().map_or(&[][..], |t| t.needs);
    let (mirrors, learning) = learning_order(preset, needs);
    let dir = |a: Activity| out.join(ACTIVITIES_DIR).join(a.name());
    // Each run counts its steps and trials into one stage.
    let trials = 10 + robust_trials as u64;
    progress.stage(
        "activities",
        learning.len() as u64 * (preset.walk_dqn.total_steps + trials)
            + mirrors.len() as u64 * trials
            + after.as_ref().map_or(0, |t| t.units),
        "steps and trials",
    );
    let shared = crate::runner::progress::Shared(progress);
    let shared = &shared;
    // The jobs' order: mirrors, `after`, the activities it needs, the rest.
    let offset = mirrors.len() + usize::from(after.is_some());
    let index_of = |a: Activity| -> Option<usize> {
        (learning.iter().position(|&l| l == a).map(|k| offset + k))
            .or_else(|| mirrors.iter().position(|&m| m == a))
    };
    let mut jobs: Vec<Job<'_, Finished<T>>> = Vec::new();
    for &activity in &mirrors {
        let needs = index_of(activity.mirrored()).into_iter().collect();
        let from = dir(activity.mirrored());
        let to = dir(activity);
        jobs.push(Job::new(needs, move || {
            mirror_activity(
                MirrorJob {
                    robot,
                    preset,
                    preset_name,
                    from: &from,
                    out: &to,
                    seed,
                    robust_trials,
                },
                shared,
            )
            .map(|s| Finished::Activity(Box::new(s)))
            .with_context(|| format!("activity {activity}, mirrored"))
        }));
    }
    if let Some(t) = after {
        let needs = t.needs.iter().filter_map(|&a| index_of(a)).collect();
        let run = t.run;
        jobs.push(Job::new(needs, move || run(shared).map(Finished::After)));
    }
    for &activity in &learning {
        let to = dir(activity);
        let fall_module = fall_module.clone();
        jobs.push(Job::new(Vec::new(), move || {
            run_activity(
                ActivityJob {
                    robot,
                    preset,
                    preset_name,
                    activity,
                    library,
                    library_path,
                    seed,
                    out: &to,
                    fall_module: Some(fall_module),
                    robust_trials,
                    stop,
                },
                shared,
            )
            .map(|r| Finished::Activity(Box::new(r.summary)))
            .with_context(|| format!("activity {activity}"))
        }));
    }
    let finished = run_jobs(jobs, rayon::current_num_threads());
    progress.finish();
    let mut done = Vec::new();
    let mut task = None;
    for f in finished? {
        match f {
            Finished::Activity(s) => done.push(*s),
            Finished::After(t) => task = Some(t),
        }
    }
    done.sort_by_key(|s| names.iter().position(|&a| a == s.activity));
    Ok((done, task))
}

/// The order [`activities_of_run`] starts `preset`'s activities in: those mirrored
/// from their twins, and those learned, first the ones in `needs` (what the task
/// acts with), then the rest, each group led by `[reproduce] first` in its order,
/// and then in the preset's.
fn learning_order(preset: &Preset, needs: &[Activity]) -> (Vec<Activity>, Vec<Activity>) {
    let mirrored = &preset.reproduce.mirrored;
    let (learned, mirrors): (Vec<Activity>, Vec<Activity>) = preset
        .activities()
        .iter()
        .partition(|a| !mirrored.contains(a));
    let (mut needed, mut rest): (Vec<Activity>, Vec<Activity>) =
        learned.iter().partition(|a| needs.contains(a));
    // A stable sort keeps the preset's order behind those listed.
    let listed = &preset.reproduce.first;
    let lead = |a: &Activity| listed.iter().position(|f| f == a).unwrap_or(listed.len());
    needed.sort_by_key(lead);
    rest.sort_by_key(lead);
    needed.append(&mut rest);
    (mirrors, needed)
}

/// The summaries of a reproduction's activities in `dir/activities`, by name; none
/// when it has none.
pub fn read_activities(dir: &Path) -> Result<Vec<ActivitySummary>> {
    let root = dir.join(ACTIVITIES_DIR);
    let Ok(listing) = std::fs::read_dir(&root) else {
        return Ok(Vec::new());
    };
    let mut files: Vec<std::path::PathBuf> = listing
        .filter_map(|e| e.ok().map(|e| e.path().join(SUMMARY_FILE)))
        .filter(|f| f.is_file())
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| crate::runner::rundir::read_summary(f))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use gait_tasks::activity::{HELLO, SIT_DOWN, STAND_UP, TURN_LEFT, TURN_RIGHT, WALK_FORWARD};

    fn preset(reproduce: &str) -> Preset {
        let tables: String = ["walk_forward", "turn_left", "turn_right", "hello"]
            .iter()
            .chain(&["sit_down", "stand_up"])
            .map(|n| format!("[activity.{n}]\ndistance_from = \"odometry\"\n"))
            .collect();
        Preset::parse(&format!("[reproduce]\n{reproduce}\n{tables}")).unwrap()
    }

    #[test]
    fn the_task_s_activities_start_first_and_reproduce_first_leads_each_group() {
        let needs = [WALK_FORWARD, TURN_LEFT];
        // The preset's (alphabetical) order, the task's activities ahead.
        let (mirrors, learning) = learning_order(&preset(""), &needs);
        assert!(mirrors.is_empty());
        assert_eq!(
            learning,
            [
                TURN_LEFT,
                WALK_FORWARD,
                HELLO,
                SIT_DOWN,
                STAND_UP,
                TURN_RIGHT
            ]
        );
        // Listed ones lead their own group, in the list's order; a mirror is not
        // learned.
        let p = preset(
            "first = [\"stand_up\", \"walk_forward\", \"sit_down\"]\nmirrored = [\"turn_right\"]",
        );
        let (mirrors, learning) = learning_order(&p, &needs);
        assert_eq!(mirrors, [TURN_RIGHT]);
        assert_eq!(
            learning,
            [WALK_FORWARD, TURN_LEFT, STAND_UP, SIT_DOWN, HELLO]
        );
        // Without a task, one group.
        let (_, learning) = learning_order(&p, &[]);
        assert_eq!(
            learning,
            [STAND_UP, WALK_FORWARD, SIT_DOWN, HELLO, TURN_LEFT]
        );
    }

    #[test]
    fn reproduce_first_names_learned_activities_of_the_preset_once() {
        let refused = |first: &str| {
            let tables = "[activity.turn_left]\ndistance_from = \"odometry\"\n\
                          [activity.turn_right]\ndistance_from = \"odometry\"\n";
            Preset::parse(&format!(
                "[reproduce]\nmirrored = [\"turn_right\"]\nfirst = [{first}]\n{tables}"
            ))
            .unwrap_err()
            .chain()
            .to_string()
        };
        let text = refused("\"sit_down\"");
        assert!(
            text.contains("reproduce.first[0]") && text.contains("[activity.sit_down]"),
            "{text}"
        );
        let text = refused("\"turn_left\", \"turn_right\"");
        assert!(
            text.contains("reproduce.first[1]") && text.contains("is mirrored"),
            "{text}"
        );
        let text = refused("\"turn_left\", \"turn_left\"");
        assert!(text.contains("appears twice"), "{text}");
        // Left out when empty, so that a run written before it still resumes.
        assert!(!preset("").to_toml().contains("first"));
    }
}
