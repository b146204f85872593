//! `gaitlab walk learn`: level 2, one walker per action time, then Table 3 and the
//! stability trials.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use gait_runs::fall::given_fall_module;
use gait_runs::prelude::PoseLibrary;
use gait_runs::rundir::default_dir;
use gait_runs::walk_run::{self as walk, WalkJob, WalkRun};

use crate::progress::Bars;

/// Options of `gaitlab walk`.
#[derive(Args, Debug)]
pub struct WalkArgs {
    #[command(subcommand)]
    step: WalkStep,
}

#[derive(Subcommand, Debug)]
enum WalkStep {
    /// Learn to walk with the poses of a library, one walker per action time.
    Learn(LearnArgs),
    /// Learn a walk by continuous control of the leg joints (beyond the paper): a
    /// policy every 20 ms sends each motorised leg joint a target around a bent-knee
    /// posture, learned by PPO (the preset's `[joint_walk]`; `joint_walk` ships one).
    Continuous(ContinuousArgs),
    /// Measure a command walker (`walk continuous` with [joint_walk.task.commands]):
    /// its six moves (walk forward and backward, side steps, turns in place) by the
    /// DQN activities' goals, and its tracking of commands over its range; writes
    /// commands.json into the run directory.
    Commands(CommandsArgs),
    /// Extract a learned walker's repeating cycle (poses, period, stride, duty
    /// factor, speed) into a cycle file that `eval` and `view` run as `cycle:FILE`.
    Cycle(CycleArgs),
}

#[derive(Args, Debug)]
struct ContinuousArgs {
    /// Preset with a `[joint_walk]` table (name in presets/ or a path).
    #[arg(long, default_value = "joint_walk")]
    preset: String,
    /// Root seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Run directory (default runs/joint-walk-<preset>-seed<seed>); an existing one
    /// resumes.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Environment (control) steps to learn for (overrides joint_walk.total_steps).
    #[arg(long)]
    steps: Option<u64>,
    /// Begin from the policy of another `walk continuous` run (its directory):
    /// PPO's networks and normalisers, the command's parts new inputs (overrides
    /// joint_walk.init_from).
    #[arg(long, value_name = "DIR")]
    init_from: Option<PathBuf>,
    /// Print the result as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
struct CommandsArgs {
    /// The command walker's run directory (or its walker/ folder).
    walker: PathBuf,
    /// Trials of each move and of each tracking row.
    #[arg(long, default_value_t = 100)]
    trials: usize,
    /// Seconds of each tracking row's trials (the zero command's: --still-seconds).
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    /// Seconds of the zero command's trials (its drift is measured over them).
    #[arg(long, default_value_t = gait_runs::command_walker::STILL_SECONDS)]
    still_seconds: f64,
    /// Root seed of the trials.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Largest random offset of each joint's target at the start, degrees.
    #[arg(long, default_value_t = 2.0)]
    perturb_deg: f64,
    /// Preset whose simulation settings to use.
    #[arg(long, default_value = "paper")]
    preset: String,
    /// The file to write (default: commands.json in the run directory).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
struct CycleArgs {
    /// The walker's directory (`at-T/` of a `walk learn` run).
    walker: PathBuf,
    /// Simulated seconds to run the walker; the second half is searched for a cycle.
    #[arg(long, default_value_t = 30.0)]
    seconds: f64,
    /// Where no period repeats, the least share of the transitions the walker's dominant
    /// loop must carry to be taken as its cycle.
    #[arg(long, default_value_t = gait_runs::cycle::MIN_LOOP_SHARE)]
    min_loop_share: f64,
    /// Preset whose simulation settings to use.
    #[arg(long, default_value = "paper")]
    preset: String,
    /// The cycle file to write (default: the walker's directory's cycle.json).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the cycle as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
struct LearnArgs {
    /// The pose library (poses.toml of `gaitlab poses learn`).
    #[arg(long)]
    poses: PathBuf,
    /// Action times, seconds, comma separated (default: the preset's sweep).
    #[arg(long, value_delimiter = ',')]
    action_time: Vec<f64>,
    /// Preset (name in presets/ or a path).
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Root seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Run directory (default runs/walk-<preset>-seed<seed>); an existing one resumes.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Environment steps per walker (overrides walk_dqn.total_steps).
    #[arg(long)]
    steps: Option<u64>,
    /// Trials of the harder test (random start perturbation and sensor noise).
    #[arg(long, default_value_t = 100)]
    robust_trials: usize,
    /// A trained fall module to use instead of building one in the run directory: its
    /// `fall_module.safetensors`, or the `fall` directory of a run.
    #[arg(long)]
    fall_module: Option<PathBuf>,
    /// What the robot walks on, in training, checks and trials: a shipped terrain
    /// by name (`gaitlab info` lists them) or a terrain file; default the preset's
    /// `[sim] terrain`, the flat floor. `walk_learning.train_terrains` draws
    /// training episodes' terrains instead.
    #[arg(long)]
    terrain: Option<String>,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `gaitlab walk ...`.
pub fn run(robot_path: &Path, args: &WalkArgs) -> Result<()> {
    match &args.step {
        WalkStep::Learn(a) => learn(robot_path, a),
        WalkStep::Continuous(a) => continuous(robot_path, a),
        WalkStep::Commands(a) => commands(robot_path, a),
        WalkStep::Cycle(a) => cycle(robot_path, a),
    }
}

fn learn(robot_path: &Path, a: &LearnArgs) -> Result<()> {
    let robot = super::load_robot(robot_path)?;
    let (name, mut preset) = super::preset_with_steps(&a.preset, a.steps, "--steps", |p| {
        &mut p.walk_dqn.total_steps
    })?;
    if let Some(t) = &a.terrain {
        preset.sim.terrain = gait_runs::data::load_terrain(t)?;
    }
    // An error names where the bad value came from: the flag or the preset's field.
    let (times, source) = if a.action_time.is_empty() {
        (
            preset.walk_learning.action_times_s.clone(),
            "walk_learning.action_times_s",
        )
    } else {
        (a.action_time.clone(), "--action-time")
    };
    walk::check_action_times(&preset, &times, source)?;
    let full = PoseLibrary::load(&a.poses, &robot)?;
    let (library, unfound) = walk::walk_library(full, &preset, &a.poses)?;
    if !unfound.is_empty() && !a.json {
        eprintln!(
            "level 2 acts on the {} poses level 1 found; not found, left out: {unfound:?}",
            library.pose.len()
        );
    }
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| default_dir("walk", &name, a.seed));
    let fall_module = given_fall_module(a.fall_module.as_deref(), &robot)?;
    let stop = super::stop_flag();
    let run = walk::run_walk(
        WalkJob {
            robot: &robot,
            preset: &preset,
            preset_name: &name,
            library: &library,
            library_path: &a.poses,
            action_times_s: &times,
            seed: a.seed,
            out: &out,
            fall_module,
            robust_trials: a.robust_trials,
            stop: Some(&stop),
        },
        &Bars::new(a.json),
    )?;
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&run.summary)?);
        return Ok(());
    }
    print_summary(&run, &out);
    Ok(())
}

fn continuous(robot_path: &Path, a: &ContinuousArgs) -> Result<()> {
    use gait_runs::joint_walk::{JointWalkCheck, JointWalkJob, learn_joint_walk};
    let robot = super::load_robot(robot_path)?;
    let (name, preset) = gait_runs::preset::Preset::load(&a.preset)?;
    let Some(mut settings) = preset.table_if::<gait_runs::joint_walk::JointWalkSettings>()? else {
        anyhow::bail!(
            "preset {name} has no [joint_walk] table: `walk continuous` needs one (the preset joint_walk has it)"
        );
    };
    if let Some(dir) = &a.init_from {
        settings.init_from = Some(std::path::absolute(dir).unwrap_or_else(|_| dir.clone()));
    }
    if let Some(steps) = a.steps {
        settings.total_steps = steps;
        settings
            .validate()
            .with_context(|| format!("--steps {steps}"))?;
    }
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| default_dir("joint-walk", &name, a.seed));
    let stop = super::stop_flag();
    let job = JointWalkJob {
        robot: &robot,
        preset: &preset,
        preset_name: &name,
        settings: &settings,
        seed: a.seed,
        out: &out,
    };
    let run = learn_joint_walk(&job, Some(&stop), &Bars::new(a.json))?;
    let result = run.result();
    if a.json {
        outln!("{}", serde_json::to_string_pretty(result)?);
        return Ok(());
    }
    let line = |c: &JointWalkCheck| match c.tracking_error {
        // A command walker's check: its commands followed, or a fall.
        Some(e) => format!(
            "{:.1} s of drawn commands{}, tracking error {e:.2} (kernel widths), return {:.1}",
            c.seconds,
            if c.fell { ", fell" } else { "" },
            c.episode_return
        ),
        None => format!(
            "{:.2} m in {:.1} s ({:.1} cm/s){}, return {:.1}",
            c.forward_m,
            c.seconds,
            100.0 * c.speed_m_s,
            if c.fell { ", fell" } else { "" },
            c.episode_return
        ),
    };
    match &result.kept {
        Some(k) => outln!("kept: {}", line(k)),
        None if settings.task.commands.is_some() => {
            outln!("no check followed its commands without a fall")
        }
        None => outln!("no check covered {} m without a fall", settings.goal_m),
    }
    outln!("last check: {}", line(&result.last));
    outln!(
        "{} environment steps; {} {w}/policy.safetensors (the kept policy), {w}/result.json and {w}/ppo_metrics.jsonl (a line an iteration)",
        result.steps,
        super::wrote(),
        w = out.join(gait_runs::joint_walk::JOINT_WALKER_DIR).display(),
    );
    Ok(())
}

fn commands(robot_path: &Path, a: &CommandsArgs) -> Result<()> {
    use gait_runs::command_walker::{COMMANDS_FILE, commands_trials, measure_commands};
    let robot = super::load_robot(robot_path)?;
    let (_, preset) = gait_runs::preset::Preset::load(&a.preset)?;
    use gait_runs::eval::TrialConfig;
    let base = TrialConfig {
        trials: a.trials,
        seconds: a.seconds,
        seed: a.seed,
        start_perturbation_deg: a.perturb_deg,
        ..Default::default()
    };
    base.validate()?;
    TrialConfig {
        seconds: a.still_seconds,
        ..base.clone()
    }
    .validate()
    .context("--still-seconds")?;
    let out = match &a.out {
        Some(out) => out.clone(),
        None => {
            let dir = gait_runs::joint_walker::joint_walker_dir(&a.walker).ok_or_else(|| {
                anyhow::anyhow!(
                    "{}: holds no joint_walker.json: not a `walk continuous` run",
                    a.walker.display()
                )
            })?;
            let run = if dir.ends_with(gait_runs::joint_walk::JOINT_WALKER_DIR) {
                dir.parent().unwrap_or(&dir).to_path_buf()
            } else {
                dir
            };
            run.join(COMMANDS_FILE)
        }
    };
    // The walker's own wall, far: the moves and the tracking do not read it.
    let walker = gait_runs::joint_walker::JointWalkerGait::load(&a.walker, &robot)?;
    let sim = gait_runs::prelude::SimConfig {
        wall_distance_m: gait_runs::eval::Gait::wall_distance_m(&walker)
            .unwrap_or(preset.sim.wall_distance_m),
        ..preset.sim
    };
    let bar = crate::progress::bar(commands_trials(&base) as u64, "commands", "trials", a.json);
    let report = measure_commands(
        &a.walker,
        &robot,
        &sim,
        &base,
        a.seconds,
        a.still_seconds,
        &|| bar.inc(1),
    )?;
    bar.finish_and_clear();
    gait_runs::rundir::write_json(&out, &report)?;
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    out!("{}", gait_runs::command_walker::commands_md(&report));
    outln!("{} {}", super::wrote(), out.display());
    Ok(())
}

/// Prints Table 3 of a `walk learn` run and where its files went.
pub fn print_summary(run: &WalkRun, out: &Path) {
    let s = &run.summary;
    if s.distance_from == Some(gait_runs::prelude::DistanceFrom::Odometry) {
        outln!(
            "Level 2: a {} m course by odometry (beyond the paper)\n",
            s.goal_distance_m
        );
    } else {
        outln!("Table 3: learning to walk, ours [the paper's]\n");
    }
    out!("{}", gait_runs::report::table_3(s, &[]));
    let earlier = super::read_back_note(s.walkers_read_back);
    outln!(
        "\ntrained {} walkers in {:.1} s of wall time ({:.1} s of walker runs, {} environment steps, {:.0} steps/s a core; {} physics steps, {:.0}/s a core, {:.0} % of them in greedy checks{earlier}); trials took {:.1} s",
        s.walkers.len(),
        s.train_wall_seconds,
        s.walker_run_seconds,
        s.env_steps,
        s.env_steps as f64 / s.walker_run_seconds.max(1e-9),
        s.physics_steps,
        s.physics_steps as f64 / s.walker_run_seconds.max(1e-9),
        100.0 * s.physics.checks as f64 / s.physics.total().max(1) as f64,
        s.wall_seconds - s.train_wall_seconds
    );
    outln!(
        "{} {}/summary.json, {}/{} (learning curves) and {}/at-T/ (walker, metrics, trials, replay.html)",
        super::wrote(),
        out.display(),
        out.display(),
        gait_runs::curves::FILE,
        out.display()
    );
}

fn cycle(robot_path: &Path, a: &CycleArgs) -> Result<()> {
    use gait_runs::cycle::{CYCLE_FILE, Extracted, extract};
    let robot = super::load_robot(robot_path)?;
    let (_, preset) = gait_runs::preset::Preset::load(&a.preset)?;
    let cycle = match extract(&a.walker, &robot, &preset.sim, a.seconds, a.min_loop_share)? {
        Extracted::Cycle(cycle) => cycle,
        why => anyhow::bail!(
            "walker {}: no cycle in {} s: {why}",
            a.walker.display(),
            a.seconds
        ),
    };
    let out = a.out.clone().unwrap_or_else(|| a.walker.join(CYCLE_FILE));
    gait_runs::rundir::write_json(&out, &cycle)?;
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&cycle)?);
        return Ok(());
    }
    outln!(
        "cycle of {}: poses {:?} at {} s each ({})",
        cycle.walker,
        cycle.ids(),
        cycle.action_time_s,
        cycle.exactness()
    );
    outln!(
        "  period {:.2} s, stride {:.1} cm, duty factor left {:.0} % right {:.0} %, speed {:.2} cm/s",
        cycle.period_s,
        100.0 * cycle.stride_m,
        100.0 * cycle.duty_factor[0],
        100.0 * cycle.duty_factor[1],
        cycle.speed_cm_s
    );
    outln!(
        "wrote {} (run it with `gaitlab eval cycle:{}`)",
        out.display(),
        out.display()
    );
    Ok(())
}
