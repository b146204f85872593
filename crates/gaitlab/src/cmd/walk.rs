//! `gaitlab walk learn`: level 2, one walker per action time, then Table 3 and the
//! stability trials.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use gait_learn::derive_seed_indexed;
use gait_sim::SensorNoise;
use gait_tasks::{DistanceFrom, PoseLibrary};
use gaitlab::eval::{EvalReport, TrialConfig, evaluate};
use gaitlab::preset::Preset;
use gaitlab::progress;
use gaitlab::rundir::{default_dir, write_json};
use gaitlab::walk::{self, WalkJob, WalkerGait, WalkerResult};
use rayon::prelude::*;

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
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `gaitlab walk ...`.
pub fn run(robot_path: &Path, args: &WalkArgs) -> Result<()> {
    match &args.step {
        WalkStep::Learn(a) => learn(robot_path, a),
    }
}

fn learn(robot_path: &Path, a: &LearnArgs) -> Result<()> {
    let robot = super::load_robot(robot_path)?;
    let (name, mut preset) = Preset::load(&a.preset)?;
    if let Some(steps) = a.steps {
        if steps == 0 {
            bail!("--steps 0: give at least one environment step");
        }
        preset.walk_dqn.total_steps = steps;
    }
    if a.robust_trials > 10_000 {
        bail!("--robust-trials {}: at most 10000", a.robust_trials);
    }
    let times = if a.action_time.is_empty() {
        preset.walk_learning.action_times_s.clone()
    } else {
        a.action_time.clone()
    };
    for &t in &times {
        preset
            .sim
            .steps_per(t, "--action-time")
            .with_context(|| format!("--action-time {t}"))?;
        if !(0.02..=2.0).contains(&t) {
            bail!("--action-time {t}: give action times between 0.02 and 2 s");
        }
    }
    let mut library = PoseLibrary::load(&a.poses, &robot)?;
    if !preset.walk_learning.use_unfound_poses {
        let unfound: Vec<u8> = library
            .pose
            .iter()
            .filter(|p| !p.found)
            .map(|p| p.id)
            .collect();
        library.pose.retain(|p| p.found);
        if library.pose.is_empty() {
            bail!(
                "{}: no pose of the library was found by level 1; learn the poses again, or \
                 set walk_learning.use_unfound_poses = true in the preset",
                a.poses.display()
            );
        }
        if !unfound.is_empty() && !a.json {
            eprintln!(
                "level 2 acts on the {} poses level 1 found; not found, left out: {unfound:?}",
                library.pose.len()
            );
        }
    }
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| default_dir("walk", &name, a.seed));
    let given_module = super::given_fall_module(a.fall_module.as_deref(), &robot)?;
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let header = format!(
        "# gaitlab {} walk run\nrobot = {:?}\npreset = {name:?}\nseed = {}\naction_times_s = {times:?}\nposes = {:?}\n",
        env!("CARGO_PKG_VERSION"),
        robot.name,
        a.seed,
        a.poses.display().to_string(),
    );
    super::claim_run_dir(&out, &header, &preset, super::WALK_TABLES)?;
    library.save(&out.join("poses.toml"))?;

    let fall = super::fall_choice(&out, &robot, &preset, given_module, a.seed, a.json)?;
    let stop = super::stop_flag();
    let bar = progress::bar(
        preset.walk_dqn.total_steps * times.len() as u64,
        "walk",
        "steps",
        a.json,
    );
    let job = WalkJob {
        robot: &robot,
        sim: &preset.sim,
        library: &library,
        task: &preset.walk,
        dqn: &preset.walk_dqn,
        learning: &preset.walk_learning,
        fall: &fall,
        stop: Some(&stop),
        bar: &bar,
    };
    // Walkers finished by an earlier invocation are read back, not trained again.
    let read_back = times
        .iter()
        .filter(|&&t| walk::walker_dir(&out, t).join(walk::WALKER_FILE).exists())
        .count();
    let start = std::time::Instant::now();
    let results: Vec<Result<WalkerResult>> = times
        .par_iter()
        .enumerate()
        .map(|(k, &t)| {
            let seed = derive_seed_indexed(a.seed, "walker", k as u64);
            walk::learn_walker(&job, t, seed, &walk::walker_dir(&out, t))
                .with_context(|| format!("action time {t} s"))
        })
        .collect();
    bar.finish_and_clear();
    let results: Vec<WalkerResult> = results.into_iter().collect::<Result<_>>()?;
    let train_wall = start.elapsed().as_secs_f64();
    // Each walker run's own time, summed: stays true when a resumed run reads finished walkers back.
    let run_seconds: f64 = results.iter().map(|r| r.wall_s).sum();

    // Stability: the paper's 10 trials of 5 s, then a harder test with perturbations and noise.
    let trials = progress::bar(
        (times.len() * (10 + a.robust_trials)) as u64,
        "trials",
        "trials",
        a.json,
    );
    let evals: Vec<Result<(EvalReport, EvalReport)>> = times
        .par_iter()
        .map(|&t| {
            let dir = walk::walker_dir(&out, t);
            let mut gait = WalkerGait::load(&dir)?;
            let paper = TrialConfig {
                trials: 10,
                seconds: 5.0,
                seed: a.seed,
                ..TrialConfig::default()
            };
            let r1 = evaluate(&mut gait, &robot, &preset.sim, &paper, &mut |_| {
                trials.inc(1)
            })?;
            let noise = SensorNoise {
                joint_rad: 0.002,
                fsr_n: 0.3,
                imu_angle_rad: 0.005,
                sonar_m: 0.005,
            };
            let hard = TrialConfig {
                trials: a.robust_trials.max(1),
                seconds: 5.0,
                seed: derive_seed_indexed(a.seed, "robust", 0),
                start_perturbation_deg: 2.0,
                noise,
                ..TrialConfig::default()
            };
            let r2 = evaluate(&mut gait, &robot, &preset.sim, &hard, &mut |_| {
                trials.inc(1)
            })?;
            write_json(&dir.join("trials.json"), &r1)?;
            write_json(&dir.join("trials_robust.json"), &r2)?;
            Ok((r1, r2))
        })
        .collect();
    trials.finish_and_clear();
    let evals: Vec<(EvalReport, EvalReport)> = evals.into_iter().collect::<Result<_>>()?;

    let goal = preset.walk.goal_distance_m;
    let rows: Vec<serde_json::Value> = results
        .iter()
        .zip(&evals)
        .map(|(r, (paper, hard))| {
            serde_json::json!({
                "action_time_s": r.action_time_s,
                "reached": r.reached,
                "poses_used": r.poses_used,
                "time_to_goal_s": r.time_to_goal_s,
                "speed_cm_s": r.speed_cm_s(goal),
                "truth_distance_m": r.truth_distance_m,
                "iterations_to_converge": r.iterations_to_converge,
                "falls": paper.summary.falls,
                "deviations": paper.summary.deviations,
                "trials": paper.summary.trials,
                "trials_reached": paper.summary.reached_goal,
                "trial_distance_m": paper.summary.mean_distance_m,
                "trial_speed_cm_s": paper.summary.mean_speed_cm_s,
                "robust_trials": hard.summary.trials,
                "robust_falls": hard.summary.falls,
                "robust_deviations": hard.summary.deviations,
                "robust_reached": hard.summary.reached_goal,
            })
        })
        .collect();
    let steps: u64 = results.iter().map(|r| r.steps).sum();
    let summary = serde_json::json!({
        "preset": name, "seed": a.seed, "poses": a.poses.display().to_string(),
        "train_wall_seconds": train_wall, "walkers_read_back": read_back,
        "walker_run_seconds": run_seconds,
        "wall_seconds": start.elapsed().as_secs_f64(),
        "env_steps": steps, "distance_from": preset.walk.distance_from, "walkers": rows,
    });
    write_json(&out.join("summary.json"), &summary)?;
    let curves = times
        .iter()
        .map(|&t| {
            let metrics = walk::walker_dir(&out, t).join("metrics.jsonl");
            gaitlab::curves::success_curve(&[(metrics, 0)], &format!("{t:.2} s"))
        })
        .collect::<Result<Vec<_>>>()?;
    gaitlab::curves::write_svg(
        &out.join(gaitlab::curves::FILE),
        "Level 2: training episodes that covered the 8 cm, by action time",
        &curves,
    )?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(());
    }
    print_table_3(&results, &evals, goal, preset.walk.distance_from);
    let earlier = super::read_back_note(read_back);
    println!(
        "\ntrained {} walkers in {train_wall:.1} s of wall time ({run_seconds:.1} s of walker runs, {steps} environment steps, {:.0} steps/s a core{earlier}); trials took {:.1} s",
        results.len(),
        steps as f64 / run_seconds.max(1e-9),
        start.elapsed().as_secs_f64() - train_wall
    );
    println!(
        "wrote {}/summary.json, {}/{} (learning curves) and {}/at-T/ (walker, metrics, trials)",
        out.display(),
        out.display(),
        gaitlab::curves::FILE,
        out.display()
    );
    Ok(())
}

fn print_table_3(
    results: &[WalkerResult],
    evals: &[(EvalReport, EvalReport)],
    goal: f64,
    from: DistanceFrom,
) {
    println!(
        "Table 3, Q-network results: ours (paper); time to {:.0} cm by the sonars, {}",
        goal * 100.0,
        gaitlab::report::measured_from(from)
    );
    println!(
        "action time  poses  list of poses                 distance  time              speed                body moved  10x5s: reached falls  robust falls"
    );
    for (r, (paper, hard)) in results.iter().zip(evals) {
        let p = gaitlab::report::TABLE_3
            .iter()
            .find(|row| (row.0 - r.action_time_s).abs() < 1e-9);
        let list = r
            .poses_used
            .iter()
            .map(u8::to_string)
            .collect::<Vec<_>>()
            .join(", ");
        let time = r
            .time_to_goal_s
            .map_or("not reached".to_owned(), |t| format!("{t:.3} s"));
        let speed = r
            .speed_cm_s(goal)
            .map_or("-".to_owned(), |v| format!("{v:.2} cm/s"));
        let (pt, ps, pl) = p.map_or(("".to_owned(), "".to_owned(), ""), |row| {
            (
                format!("({:.3} s)", row.2),
                format!("({:.2})", row.3),
                row.1,
            )
        });
        println!(
            "{:>6.2} s    {:>5}  {:<28}  {:>4.0} cm   {time:>11} {pt:<9} {speed:>10} {ps:<8}  {:>10}  {:>6}/{:<2} {:>3}/{:<2}   {}/{}",
            r.action_time_s,
            r.poses_used.len(),
            if list.is_empty() {
                "-".to_owned()
            } else {
                list
            },
            100.0 * goal,
            r.truth_distance_m
                .map_or("-".to_owned(), |d| format!("{:.1} cm", 100.0 * d)),
            paper.summary.reached_goal,
            paper.summary.trials,
            paper.summary.falls,
            paper.summary.trials,
            hard.summary.falls,
            hard.summary.trials
        );
        if !pl.is_empty() {
            println!("{:>12}  paper: {pl}", "");
        }
    }
}
