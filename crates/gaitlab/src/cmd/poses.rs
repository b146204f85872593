//! `gaitlab poses`: learn the 12 poses of level 1, verify a pose library.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use clap::{Args, Subcommand};
use gait_runs::fall::given_fall_module;
use gait_runs::poses::{self, PosesJob, PosesRun, StartPoses};
use gait_runs::prelude::PoseLibrary;
use gait_runs::preset::Preset;
use gait_runs::rundir::default_dir;

use crate::progress::Bars;

/// Options of `gaitlab poses`.
#[derive(Args, Debug)]
pub struct PosesArgs {
    #[command(subcommand)]
    step: PosesStep,
}

#[derive(Subcommand, Debug)]
enum PosesStep {
    /// Learn poses with Q-networks and write the pose library `poses.toml`.
    Learn(LearnArgs),
    /// Command each pose of a library from StandInit and check it.
    Verify(VerifyArgs),
}

#[derive(Args, Debug)]
struct LearnArgs {
    /// Preset (name in presets/ or a path).
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Learn only this pose (1-12: the paper's; 13-20: stepping; 21-23: turning; 24: the crouch; 25-27: hello poses; 28: the half crouch; 29-31: side steps); repeat for
    /// several. Default: the preset's `pose_learning.poses`.
    #[arg(long = "pose")]
    poses: Vec<u8>,
    /// Root seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Run directory (default runs/poses-<preset>-seed<seed>); an existing one resumes.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Environment steps per pose (overrides the preset's dqn.total_steps).
    #[arg(long)]
    steps: Option<u64>,
    /// A trained fall module to use instead of building one in the run directory: its
    /// `fall_module.safetensors`, or the `fall` directory of a run.
    #[arg(long)]
    fall_module: Option<PathBuf>,
    /// A pose library (poses.toml) whose found poses the preset's
    /// `pose_learning.start_from` may begin from, when the run directory has not
    /// found them itself.
    #[arg(long)]
    start_poses: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Args, Debug)]
struct VerifyArgs {
    /// The pose library (poses.toml).
    library: PathBuf,
    /// Preset whose simulation settings to use.
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Seconds each pose must stand (default 2; with --trials, 5).
    #[arg(long)]
    hold: Option<f64>,
    /// Randomised trials a pose instead of the one direct check: each pose commanded
    /// as a step (no ramp) and held 5 s, from StandInit and from the other found poses, with
    /// the servos' stiffness drawn within ±10 % and sensor noise.
    #[arg(long)]
    trials: Option<usize>,
    /// With --trials: the share of trials every pose must hold in, percent.
    #[arg(long, default_value_t = 90.0)]
    min_held_pct: f64,
    /// With --trials: root seed of the trials.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// With --trials: a learned walker's directory (`at-T/` of `walk learn`); each pose
    /// it commands after another is tried from those poses only, the ones it follows in
    /// that walker's gait (a greedy run of 30 s from the standing state), instead of
    /// from every other found pose.
    #[arg(long)]
    after: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `gaitlab poses ...`.
pub fn run(robot_path: &Path, args: &PosesArgs) -> Result<()> {
    match &args.step {
        PosesStep::Learn(a) => learn(robot_path, a),
        PosesStep::Verify(a) => verify(robot_path, a),
    }
}

fn learn(robot_path: &Path, a: &LearnArgs) -> Result<()> {
    let robot = super::load_robot(robot_path)?;
    let (name, preset) =
        super::preset_with_steps(&a.preset, a.steps, "--steps", |p| &mut p.dqn.total_steps)?;
    let targets = poses::targets(&a.poses, &preset, &robot)?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| default_dir("poses", &name, a.seed));
    let fall_module = given_fall_module(a.fall_module.as_deref(), &robot)?;
    let start_poses = match &a.start_poses {
        Some(file) => Some(StartPoses {
            file: file.clone(),
            library: PoseLibrary::load(file, &robot)?,
        }),
        None => None,
    };
    let stop = super::stop_flag();
    let run = poses::run_poses(
        PosesJob {
            robot: &robot,
            preset: &preset,
            preset_name: &name,
            targets,
            seed: a.seed,
            out: &out,
            fall_module,
            start_poses: start_poses.as_ref(),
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

/// Prints what `poses learn` found: each pose, Table 2, where the files went.
pub fn print_summary(run: &PosesRun, out: &Path) {
    let s = &run.summary;
    outln!("Level 1: the poses, ours [the paper's]\n");
    out!("{}", gait_runs::report::pose_tables(s));
    let found = s.poses.iter().filter(|r| r.found).count();
    let earlier = super::read_back_note(s.poses_read_back);
    let per_core = |n: u64| n as f64 / s.pose_run_seconds.max(1e-9);
    outln!(
        "\n{found} of {} poses found in {:.1} s of wall time ({:.1} s of pose runs, {} environment steps, {:.0} steps/s a core; {} physics steps, {:.0}/s a core, {:.0} % of them in greedy checks{earlier})",
        s.poses.len(),
        s.wall_seconds,
        s.pose_run_seconds,
        s.env_steps,
        per_core(s.env_steps),
        s.physics_steps,
        per_core(s.physics_steps),
        100.0 * s.physics.checks as f64 / s.physics.total().max(1) as f64,
    );
    outln!(
        "{} {} (pose library), {}/summary.json, {}/pose-NN.png (pictures), {}/{} (learning curves), {}/pose-NN/ (networks, metrics)",
        super::wrote(),
        run.library_file.display(),
        out.display(),
        out.display(),
        out.display(),
        gait_runs::curves::FILE,
        out.display()
    );
}

fn verify(robot_path: &Path, a: &VerifyArgs) -> Result<()> {
    let robot = super::load_robot(robot_path)?;
    let (_, preset) = Preset::load(&a.preset)?;
    let hold = a.hold.unwrap_or(if a.trials.is_some() {
        5.0
    } else {
        poses::VERIFY_HOLD_S
    });
    poses::check_hold(hold)?;
    if !(0.0..=100.0).contains(&a.min_held_pct) {
        bail!(
            "--min-held-pct {}: give a share in [0, 100] percent",
            a.min_held_pct
        );
    }
    if a.after.is_some() && a.trials.is_none() {
        bail!("--after: give --trials too (it chooses the poses the randomised trials start from)");
    }
    let lib = PoseLibrary::load(&a.library, &robot)?;
    if let Some(trials) = a.trials {
        return verify_robust(&robot, &preset, &lib, trials, hold, a);
    }
    let rows = poses::verify(&robot, &preset, &lib, poses::VERIFY_RAMP_S, hold)?;
    let failed = rows.iter().filter(|r| !r.passes()).count();
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        outln!("pose  ZMP after {hold:.1} s (cm)     in region  stood");
        for r in &rows {
            let zmp = r.zmp_cm.map_or("no contact".to_owned(), |[x, y]| {
                format!("x {x:+.2}, y {y:+.2}")
            });
            outln!(
                "{:>4}  {zmp:<24} {:9}  {}",
                r.id,
                if r.in_region { "yes" } else { "NO" },
                if r.stood { "yes" } else { "NO" }
            );
        }
        outln!("{} of {} poses pass", rows.len() - failed, rows.len());
    }
    if failed > 0 {
        bail!(
            "{failed} of {} poses of {} fail",
            rows.len(),
            a.library.display()
        );
    }
    Ok(())
}

/// Simulated seconds of the greedy run `--after` reads a walker's transitions from.
const AFTER_RUN_S: f64 = 30.0;

fn verify_robust(
    robot: &gait_runs::prelude::RobotModel,
    preset: &Preset,
    lib: &PoseLibrary,
    trials: usize,
    hold_s: f64,
    a: &VerifyArgs,
) -> Result<()> {
    use gait_runs::robust_poses::{RobustCheck, verify_robust};
    let mut check = RobustCheck {
        hold_s,
        ..RobustCheck::new(trials, a.seed)
    };
    if let Some(walker) = &a.after {
        check.after = gait_runs::cycle::predecessors(walker, robot, &preset.sim, AFTER_RUN_S)?;
        check.after_walker = Some(walker.display().to_string());
    }
    let rows = verify_robust(robot, preset, lib, &check)?;
    let need = (a.min_held_pct / 100.0 * trials as f64).ceil() as usize;
    let short = rows.iter().filter(|r| r.held < need).count();
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        outln!(
            "{trials} trials a pose: a step command, a {} s hold, servos within +-{} %, sensor noise",
            check.hold_s,
            check.stiffness_pct
        );
        if let Some(w) = &check.after_walker {
            outln!(
                "odd trials from the poses each pose follows in {w} (poses it does not command after another: from every other found pose)"
            );
        }
        outln!("pose  held  from StandInit  falls");
        for r in &rows {
            let after = check
                .after
                .get(&r.id)
                .map_or(String::new(), |ids| format!("  after {ids:?}"));
            outln!(
                "{:>4}  {:>4}  {:>6}/{:<6}  {:>5}{}{after}",
                r.id,
                r.held,
                r.held_from_stand,
                r.from_stand,
                r.falls,
                if r.held < need { "  too few" } else { "" }
            );
        }
        outln!(
            "{} of {} poses hold in at least {need} of {trials} trials",
            rows.len() - short,
            rows.len()
        );
    }
    if short > 0 {
        bail!(
            "{short} of {} poses of {} hold in fewer than {need} of {trials} trials",
            rows.len(),
            a.library.display()
        );
    }
    Ok(())
}
