//! `gaitlab eval GAIT`: trials of any gait, with the paper's measures.
//!
//! GAIT names: `baseline:normal`, `baseline:fast`, `baseline:FILE.toml` (walk
//! settings from a file), `poses:FILE:1,3,4,7` (a cyclic sequence of poses from a
//! pose library), a learned walker (`walker:DIR`), a learned pose, held
//! (`pose:DIR`), or a walker's extracted cycle (`cycle:FILE`); see `gait_runs::gaits`.

use std::path::Path;

use anyhow::{Context, Result};
use gait_runs::eval::{EvalReport, Gait, TrialConfig, evaluate};
use gait_runs::gaits::{GaitOptions, set_up_gait};
use gait_runs::prelude::{
    Activity, FallDetection, JointWalkRandomisation, Measure, RobotModel, SensorNoise, SimConfig,
};
use gait_runs::preset::Preset;

use crate::progress::bar;

/// The distance trials time unless `--goal` says otherwise: the paper's 8 cm.
const DEFAULT_GOAL_M: f64 = 0.08;

/// The gait and trial options `gaitlab eval` and `gaitlab view` share.
#[derive(clap::Args, Debug)]
pub struct GaitArgs {
    /// The gait: baseline:normal, baseline:fast, baseline:FILE.toml, poses:FILE:1,3,4,7,
    /// walker:DIR, pose:DIR, cycle:FILE, activity:DIR, or a level-3 task: task:DIR
    /// (learned over DQN activities), goto:DIR (the `goto` markers reached by the
    /// command walker in DIR under a geometric controller; `--preset`'s [goto]).
    pub gait: String,
    /// Simulated seconds per trial.
    #[arg(long, default_value_t = 5.0)]
    pub seconds: f64,
    /// Seconds each pose of a `poses:` gait is held (the paper's action time).
    #[arg(long, default_value_t = 0.15)]
    pub action_time: f64,
    /// Root seed of the trials (a replay shows trial 0).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Largest random offset of each joint's target at the start, degrees: without
    /// it (or sensor noise) every trial of a deterministic gait is the same.
    #[arg(long, default_value_t = 2.0)]
    pub perturb_deg: f64,
    /// Distance from the torso to the wall ahead, metres, the sonars' obstacle
    /// (default: for a walker or a task the wall it was trained with, otherwise 0.8).
    #[arg(long)]
    pub wall_distance: Option<f64>,
    /// Preset whose simulation settings to use.
    #[arg(long, default_value = "paper")]
    pub preset: String,
    /// Each trial's servo stiffness drawn within this many percent of the model's
    /// (a robustness test: 10 gives 0.9 to 1.1 times the stiffness).
    #[arg(long, default_value_t = 0.0)]
    pub stiffness_pct: f64,
    /// End a trial once the centre of mass has covered the goal distance (a course
    /// that ends there) instead of running all `--seconds`.
    #[arg(long)]
    pub stop_at_goal: bool,
    /// What the robot walks on: a shipped terrain by name (flat, ramp-up-4,
    /// bumps-1cm, friction-0.3, step-down-1cm, ...; `gaitlab info` lists them) or a
    /// terrain file.
    #[arg(long, default_value = "flat")]
    pub terrain: String,
    /// Push the torso once a trial with this impulse, newton-seconds (over 0.1 s, at a
    /// random time, forward, backward or sideways).
    #[arg(long, default_value_t = 0.0)]
    pub push: f64,
    /// The command a command walker holds: forward m/s, leftward m/s, turning
    /// rad/s (`--command=0.1,0,0.5`; a leading minus needs the `=`).
    #[arg(long, value_name = "VX,VY,WZ", value_parser = parse_command)]
    pub command: Option<[f64; 3]>,
    /// A command walker measured as this activity (walk_forward, walk_backward,
    /// side_left, side_right, turn_left, turn_right): it holds the activity's
    /// command (or `--command`'s) and its trials stop at the activity's goal, as
    /// the DQN activities' (`presets/gait.toml`'s `[activity.NAME]`).
    #[arg(long, value_name = "NAME", value_parser = parse_activity)]
    pub activity: Option<Activity>,
}

/// An activity by name.
fn parse_activity(text: &str) -> std::result::Result<Activity, String> {
    Activity::parse(text)
        .ok_or_else(|| format!("{text:?}: not an activity (one of {})", Activity::names()))
}

/// `VX,VY,WZ` as three numbers.
fn parse_command(text: &str) -> std::result::Result<[f64; 3], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let numbers: Vec<f64> = parts.iter().filter_map(|p| p.parse().ok()).collect();
    match numbers[..] {
        [vx, vy, wz] if parts.len() == 3 && numbers.iter().all(|v| v.is_finite()) => {
            Ok([vx, vy, wz])
        }
        _ => Err(format!(
            "{text:?}: give three numbers VX,VY,WZ (forward m/s, leftward m/s, turning rad/s)"
        )),
    }
}

/// What trials of a gait run on, from [`GaitArgs`].
pub struct GaitSetup {
    /// The robot.
    pub robot: RobotModel,
    /// The preset's simulation settings with the wall of `--wall-distance` (or the
    /// gait's own, [`Gait::wall_distance_m`]).
    pub sim: SimConfig,
    /// The gait, built.
    pub gait: Box<dyn Gait>,
}

impl GaitArgs {
    /// The folder of a level-3 task (`task:DIR`), if the gait is one.
    pub fn task_dir(&self) -> Option<std::path::PathBuf> {
        self.gait
            .strip_prefix("task:")
            .filter(|d| !d.is_empty())
            .map(std::path::PathBuf::from)
    }

    /// The simulation a task's trials in `dir` run in: the preset's, on `--terrain`,
    /// with the wall of `--wall-distance` or else the one the task learned with.
    pub fn task_sim(&self, dir: &Path) -> Result<SimConfig> {
        let (_, preset) = Preset::load(&self.preset)?;
        let wall_distance_m = match self.wall_distance {
            Some(d) => d,
            None => gait_runs::goto::trained_wall_m(dir)?.unwrap_or(preset.sim.wall_distance_m),
        };
        Ok(SimConfig {
            terrain: gait_runs::data::load_terrain(&self.terrain)?,
            wall_distance_m,
            ..preset.sim
        })
    }

    /// Checks the options, loads the robot and preset, and builds the gait.
    pub fn set_up(&self, robot_path: &Path) -> Result<GaitSetup> {
        let robot = super::load_robot(robot_path)?;
        let (_, preset) = Preset::load(&self.preset)?;
        let options = GaitOptions {
            seconds: self.seconds,
            action_time_s: self.action_time,
            wall_distance_m: self.wall_distance,
            command: self.command,
            activity: self.activity,
        };
        let setup = set_up_gait(&self.gait, &robot, &preset, &options)?;
        let sim = SimConfig {
            terrain: gait_runs::data::load_terrain(&self.terrain)?,
            ..setup.sim
        };
        Ok(GaitSetup {
            robot,
            sim,
            gait: setup.gait,
        })
    }

    /// The trials of `gait`: [`GaitArgs::trials`], measuring the gait's activity if it
    /// has one (its distance unless `goal` is given; each trial ends at its goal).
    pub fn trials_of(
        &self,
        gait: &dyn Gait,
        trials: usize,
        goal: Option<f64>,
        noise: SensorNoise,
    ) -> TrialConfig {
        let config = self.trials(trials, goal.unwrap_or(DEFAULT_GOAL_M), noise);
        match gait.activity() {
            Some(a) => TrialConfig {
                stop_at_goal: true,
                ..a.apply(config, goal.is_some())
            },
            None => config,
        }
    }

    /// The trial settings: `trials` trials with sensor `noise`.
    pub fn trials(&self, trials: usize, goal_distance_m: f64, noise: SensorNoise) -> TrialConfig {
        TrialConfig {
            trials,
            seconds: self.seconds,
            goal_distance_m,
            seed: self.seed,
            start_perturbation_deg: self.perturb_deg,
            noise,
            stiffness_spread_pct: self.stiffness_pct,
            stop_at_goal: self.stop_at_goal,
            push_n_s: self.push,
            ..TrialConfig::default()
        }
    }
}

/// Options of `gaitlab eval`.
#[derive(clap::Args, Debug)]
pub struct EvalArgs {
    #[command(flatten)]
    gait: GaitArgs,
    /// Number of trials.
    #[arg(long, default_value_t = 10)]
    trials: usize,
    /// Distance whose covering time is measured, metres (default 0.08, the paper's;
    /// a learned activity's own distance for `activity:DIR`).
    #[arg(long)]
    goal: Option<f64>,
    /// A walk's (a side step's) trial reaches its goal only with the feet's midpoint
    /// kept within this many metres of the walk's line (default: a learned activity's
    /// own `off_course_limit_m`, if it has one; no limit otherwise).
    #[arg(long, value_name = "M")]
    off_course: Option<f64>,
    /// Draw each trial's physics as a training episode of PRESET's walk by
    /// continuous control draws it (its `[joint_walk.task.randomise]`: servos,
    /// masses, friction, joints, physics step, contacts; not its terrains, pushes or
    /// latencies), from the trial's seed. Any gait.
    #[arg(long, value_name = "PRESET")]
    randomise: Option<String>,
    /// Print the whole report as JSON.
    #[arg(long)]
    json: bool,
}

/// A level-3 task's trials (`task:DIR`): each places a marker of its own.
fn run_task(robot_path: &Path, args: &EvalArgs, dir: &Path) -> Result<()> {
    let g = &args.gait;
    let robot = super::load_robot(robot_path)?;
    let sim = g.task_sim(dir)?;
    let bar = bar(args.trials as u64, "eval", "trials", args.json);
    let (report, _) = gait_runs::goto::evaluate_task(
        dir,
        &robot,
        &sim,
        FallDetection::GroundTruth,
        args.trials,
        g.seed,
        g.perturb_deg,
        false,
        &mut |_| bar.inc(1),
    )?;
    bar.finish_and_clear();
    print_task_report(&report, args.json)
}

/// A level-3 task's report: as JSON, or a line a trial and the summary.
fn print_task_report(report: &gait_runs::goto::TaskReport, json: bool) -> Result<()> {
    if json {
        outln!("{}", serde_json::to_string_pretty(report)?);
        return Ok(());
    }
    outln!(
        "{}: {} trials, the start perturbed by up to {}° a joint (ground truth)",
        report.task,
        report.rows.len(),
        report.perturb_deg
    );
    outln!(
        "  trial  marker (m)        heading  result        time     distance  heading error  activities"
    );
    for t in &report.rows {
        outln!(
            "  {:5}  {:+.2}, {:+.2}  {:+7.1}°  {:12}  {:5.1} s  {:6.1} cm  {:+12.1}°  {}",
            t.trial,
            t.marker_m[0],
            t.marker_m[1],
            t.goal_heading_deg,
            if t.fell {
                "fell"
            } else if t.success {
                "reached"
            } else {
                "not reached"
            },
            t.time_s,
            100.0 * t.final_distance_m,
            t.final_heading_error_deg,
            t.activities.len()
        );
    }
    super::task::print_task_summary(report);
    Ok(())
}

/// The `goto` task over a command walker (`goto:DIR`): the geometric controller's
/// commands, `--preset`'s `[goto]` markers and reach.
fn run_command_goto(robot_path: &Path, args: &EvalArgs, dir: &Path) -> Result<()> {
    let g = &args.gait;
    let robot = super::load_robot(robot_path)?;
    let (_, preset) = Preset::load(&g.preset)?;
    let walker = gait_runs::joint_walker::JointWalkerGait::load(dir, &robot)?;
    let sim = SimConfig {
        terrain: gait_runs::data::load_terrain(&g.terrain)?,
        wall_distance_m: g
            .wall_distance
            .or(gait_runs::eval::Gait::wall_distance_m(&walker))
            .unwrap_or(preset.sim.wall_distance_m),
        ..preset.sim.clone()
    };
    let bar = bar(args.trials as u64, "goto", "trials", args.json);
    let report = gait_runs::command_goto::evaluate_command_goto(
        dir,
        &robot,
        &sim,
        &preset.table()?,
        &Default::default(),
        args.trials,
        g.seed,
        g.perturb_deg,
        &mut |_| bar.inc(1),
    )?;
    bar.finish_and_clear();
    print_task_report(&report, args.json)
}

/// Runs `gaitlab eval`.
pub fn run(robot_path: &Path, args: &EvalArgs) -> Result<()> {
    if let Some(dir) = args.gait.task_dir() {
        return run_task(robot_path, args, &dir);
    }
    if let Some(dir) = args
        .gait
        .gait
        .strip_prefix("goto:")
        .filter(|d| !d.is_empty())
    {
        return run_command_goto(robot_path, args, Path::new(dir));
    }
    // `--off-course`, if given, in place of the gait's own line.
    let off_course = |c: TrialConfig| TrialConfig {
        off_course_limit_m: args.off_course.or(c.off_course_limit_m),
        ..c
    };
    // The trial settings are checked before anything is loaded.
    off_course(args.gait.trials(
        args.trials,
        args.goal.unwrap_or(DEFAULT_GOAL_M),
        SensorNoise::default(),
    ))
    .validate()
    .context("--trials/--seconds/--goal/--perturb-deg/--stiffness-pct/--push/--off-course")?;
    let GaitSetup {
        robot,
        sim,
        mut gait,
    } = args.gait.set_up(robot_path)?;
    // The preset's sensor noise, if any, applies to the trials too.
    let config = TrialConfig {
        physics: randomised_physics(args.randomise.as_deref())?,
        ..off_course(
            args.gait
                .trials_of(gait.as_ref(), args.trials, args.goal, sim.noise),
        )
    };
    let bar = bar(config.trials as u64, "eval", "trials", args.json);
    let report = evaluate(gait.as_mut(), &robot, &sim, &config, &mut |_| bar.inc(1))?;
    bar.finish_and_clear();
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_report(&report);
    }
    Ok(())
}

/// The randomisation of `--randomise PRESET`'s walk by continuous control.
fn randomised_physics(preset: Option<&str>) -> Result<Option<JointWalkRandomisation>> {
    let Some(name) = preset else {
        return Ok(None);
    };
    let (_, p) = Preset::load(name).context("--randomise")?;
    match p.table_if::<gait_runs::joint_walk::JointWalkSettings>()? {
        Some(j) => Ok(Some(j.task.randomise)),
        None => anyhow::bail!(
            "--randomise {name}: the preset has no [joint_walk] table to draw physics from \
             (joint_walk has one)"
        ),
    }
}

fn print_report(r: &EvalReport) {
    let opt = |v: Option<f64>, unit: &str| v.map_or("-".to_owned(), |v| format!("{v:.3} {unit}"));
    let wall = r
        .wall_distance_m
        .map_or(String::new(), |d| format!(", the wall {d:.2} m ahead"));
    let terrain = r
        .terrain
        .as_ref()
        .filter(|t| !t.is_plain())
        .map_or(String::new(), |t| {
            format!(" on {} ({})", t.name, t.description)
        });
    let push = if r.config.push_n_s > 0.0 {
        format!(", a push of {} N·s each", r.config.push_n_s)
    } else {
        String::new()
    };
    let push = if r.config.physics.is_some() {
        format!("{push}, physics drawn a trial")
    } else {
        push
    };
    outln!(
        "{}: {} trials of {} s{terrain}{push} (ground truth; sonar beside it{wall})",
        r.gait,
        r.config.trials,
        r.config.seconds
    );
    outln!(
        "  trial  time to {:.0} cm  distance  odometry  speed cm/s  fell    max yaw  sonar     CoT",
        100.0 * r.config.goal_distance_m
    );
    for t in &r.rows {
        let fell = t
            .fall_time_s
            .map_or("no".to_owned(), |s| format!("{s:.2} s"));
        outln!(
            "  {:5}  {:>12}  {:6.3} m  {:6.3} m  {:10.2}  {:6}  {:5.1} deg{}  {:>7}  {}",
            t.trial,
            opt(t.time_to_goal_s, "s"),
            t.distance_m,
            t.odometry_distance_m,
            t.mean_speed_cm_s,
            fell,
            t.max_yaw_deg,
            if t.left_deviation_limit { "!" } else { " " },
            opt(t.sonar_distance_m, "m"),
            t.cost_of_transport
                .map_or("-".to_owned(), |c| format!("{c:.3}")),
        );
    }
    let s = &r.summary;
    outln!(
        "  reached {:.0} cm in {}/{} trials: mean {} median {} speed {}; mean speed {:.2} cm/s over {:.3} m; falls {}, deviations {}; cost of transport {}",
        100.0 * r.config.goal_distance_m,
        s.reached_goal,
        s.trials,
        opt(s.mean_time_to_goal_s, "s"),
        opt(s.median_time_to_goal_s, "s"),
        opt(s.goal_speed_cm_s, "cm/s"),
        s.mean_speed_cm_s,
        s.mean_distance_m,
        s.falls,
        s.deviations,
        s.cost_of_transport
            .map_or("-".to_owned(), |c| format!("{c:.3}"))
    );
    let c = &r.config;
    match c.activity.measure() {
        Measure::Strokes => outln!(
            "  {}: {} strokes of a wave with both feet down within {:.0} cm of drift in {}/{} trials (mean time {}); {:.1} strokes on average, the feet drifted up to {:.1} cm",
            c.activity,
            c.activity.goal(&c.goals()),
            100.0 * c.drift_limit_m,
            s.reached_goal,
            s.trials,
            opt(s.mean_time_to_goal_s, "s"),
            s.mean_strokes,
            100.0 * s.max_drift_m
        ),
        Measure::Height { rises } => outln!(
            "  {}: the torso {} {:.1} cm above the feet, held {} s with both feet down within {:.0} cm of drift, in {}/{} trials (mean time {}); the torso {:.1} cm above the feet at the end on average, the feet drifted up to {:.1} cm",
            c.activity,
            if rises { "at least" } else { "at most" },
            100.0 * c.activity.goal(&c.goals()),
            c.hold_s,
            100.0 * c.drift_limit_m,
            s.reached_goal,
            s.trials,
            opt(s.mean_time_to_goal_s, "s"),
            100.0 * s.mean_torso_height_m,
            100.0 * s.max_drift_m
        ),
        Measure::Angle => outln!(
            "  {}: {:.0}° within {:.0} cm of drift in {}/{} trials at {}; turned {:.1}° on average, the feet drifted up to {:.1} cm",
            c.activity,
            c.goal_turn_deg,
            100.0 * c.drift_limit_m,
            s.reached_goal,
            s.trials,
            opt(s.turn_rate_deg_s, "deg/s"),
            s.mean_turned_deg,
            100.0 * s.max_drift_m
        ),
        Measure::Distance if c.activity != Activity::default() => outln!(
            "  {}: distances are the centre of mass's {}",
            c.activity,
            match c.activity.direction() {
                Some([x, _]) if x < 0.0 => "backward",
                Some([_, y]) if y > 0.0 => "to the left",
                _ => "to the right",
            }
        ),
        Measure::Distance => {}
    }
    if let Some(off) = s.max_off_course_m {
        outln!(
            "  off the line: the feet's midpoint up to {:.1} cm from it{}",
            100.0 * off,
            c.off_course_limit_m
                .map_or(String::new(), |l| format!(" (limit {:.0} cm)", 100.0 * l))
        );
    }
    if let Some(e) = s.mean_odometry_error_m {
        outln!(
            "  odometry: the feet's midpoint by the robot's own estimate {:.1} cm from where it stood at the end, on average",
            100.0 * e
        );
    }
    let velocities: Vec<_> = r.rows.iter().filter_map(|t| t.velocity).collect();
    if let Some(v) = velocities.first() {
        let row = gait_runs::command_walker::tracking_row(v.command, &r.rows);
        let [cx, cy, cw] = row.command;
        let ([mx, my, mw], [sx, sy, sw]) = (row.mean, row.spread);
        outln!(
            "  command {cx:+.3} m/s forward, {cy:+.3} m/s left, {cw:+.2} rad/s: achieved {mx:+.3} ± {sx:.3}, {my:+.3} ± {sy:.3}, {mw:+.2} ± {sw:.2} (from {} s after the start, the {} trials that stayed up); the centre of mass ended {:.1} cm from its start, the torso turned {:+.0}°",
            gait_runs::eval::VELOCITY_SETTLE_S,
            r.rows.len() - row.falls,
            100.0 * row.displacement_m,
            row.turned_deg
        );
    }
    let counts = gait_runs::eval::pose_counts(&r.rows);
    if !counts.is_empty() {
        let actions: usize = counts.iter().map(|(_, n)| n).sum();
        let each: Vec<String> = counts.iter().map(|(id, n)| format!("{id} ×{n}")).collect();
        outln!(
            "  library poses commanded ({actions} actions): {}",
            each.join(", ")
        );
    }
}
