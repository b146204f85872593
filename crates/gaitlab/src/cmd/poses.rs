//! `gaitlab poses`: learn the 12 poses of level 1, verify a pose library.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use gait_learn::derive_seed_indexed;
use gait_tasks::{PoseLibrary, PoseTarget};
use gaitlab::poses::{self, PoseResult};
use gaitlab::preset::Preset;
use gaitlab::progress;
use gaitlab::rundir::{default_dir, write_json};
use rayon::prelude::*;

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
    /// Learn only this pose (1-12); repeat for several.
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
    /// Seconds each pose must stand.
    #[arg(long, default_value_t = poses::VERIFY_HOLD_S)]
    hold: f64,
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
    let (name, mut preset) = Preset::load(&a.preset)?;
    if let Some(steps) = a.steps {
        if steps == 0 {
            bail!("--steps 0: give at least one environment step");
        }
        preset.dqn.total_steps = steps;
    }
    let ids: Vec<u8> = if a.poses.is_empty() {
        (1..=12).collect()
    } else {
        a.poses.clone()
    };
    let targets: Vec<PoseTarget> = ids
        .iter()
        .map(|&id| {
            PoseTarget::paper(id)
                .with_context(|| format!("--pose {id}: the paper's poses are 1-12"))
        })
        .collect::<Result<_>>()?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| default_dir("poses", &name, a.seed));
    let given_module = super::given_fall_module(a.fall_module.as_deref(), &robot)?;
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    // A run directory belongs to one configuration: refuse to resume another.
    let header = format!(
        "# gaitlab {} poses run\nrobot = {:?}\npreset = {name:?}\nseed = {}\n",
        env!("CARGO_PKG_VERSION"),
        robot.name,
        a.seed,
    );
    super::claim_run_dir(&out, &header, &preset, super::POSE_TABLES)?;

    let fall = super::fall_choice(&out, &robot, &preset, given_module, a.seed, a.json)?;

    let stop = super::stop_flag();
    let bar = progress::bar(
        preset.dqn.total_steps * targets.len() as u64,
        "poses",
        "steps",
        a.json,
    );
    // Poses finished by an earlier invocation are read back, not learned again.
    let read_back = targets
        .iter()
        .filter(|t| {
            poses::pose_dir(&out, t.id)
                .join(poses::RESULT_FILE)
                .exists()
        })
        .count();
    let start = std::time::Instant::now();
    let job = poses::PoseJob {
        robot: &robot,
        preset: &preset,
        fall: &fall,
        stop: Some(&stop),
        bar: &bar,
    };
    let results: Vec<Result<PoseResult>> = targets
        .par_iter()
        .map(|t| {
            let seed = derive_seed_indexed(a.seed, "pose", u64::from(t.id));
            poses::learn_pose(&job, *t, seed, &poses::pose_dir(&out, t.id))
                .with_context(|| format!("pose {}", t.id))
        })
        .collect();
    bar.finish_and_clear();
    let results: Vec<PoseResult> = results.into_iter().collect::<Result<_>>()?;
    let wall = start.elapsed().as_secs_f64();
    // Each pose run's own time, summed: stays true when a resumed run reads finished poses back.
    let run_seconds: f64 = results.iter().map(|r| r.wall_s).sum();
    let library = poses::library(&robot, &name, &results);
    let library_file = out.join("poses.toml");
    library.save(&library_file)?;
    let steps: u64 = results.iter().map(|r| r.iterations).sum();
    let summary = serde_json::json!({
        "preset": name,
        "seed": a.seed,
        "wall_seconds": wall,
        "poses_read_back": read_back,
        "pose_run_seconds": run_seconds,
        "env_steps": steps,
        "poses": results.iter().map(|r| serde_json::json!({
            "id": r.id, "found": r.found, "iterations": r.iterations,
            "zmp_cm": r.zmp_cm, "joint_deg": r.joint_deg,
        })).collect::<Vec<_>>(),
    });
    write_json(&out.join("summary.json"), &summary)?;
    poses::pictures(&robot, &preset, &library, &out)?;
    let curves = results
        .iter()
        .map(|r| {
            let files = poses::metrics_files(&poses::pose_dir(&out, r.id));
            gaitlab::curves::success_curve(&files, &format!("pose {}", r.id))
        })
        .collect::<Result<Vec<_>>>()?;
    gaitlab::curves::write_svg(
        &out.join(gaitlab::curves::FILE),
        "Level 1: training episodes that reached their pose region",
        &curves,
    )?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
        return Ok(());
    }
    print_results(&results);
    if let Some(p1) = results.iter().find(|r| r.id == 1) {
        print_table_2(p1);
    }
    let found = results.iter().filter(|r| r.found).count();
    let earlier = super::read_back_note(read_back);
    println!(
        "\n{found} of {} poses found in {wall:.1} s of wall time ({run_seconds:.1} s of pose runs, {steps} environment steps, {:.0} steps/s a core{earlier})",
        results.len(),
        steps as f64 / run_seconds.max(1e-9)
    );
    println!(
        "wrote {} (pose library), {}/summary.json, {}/pose-NN.png (pictures), {}/{} (learning curves), {}/pose-NN/ (networks, metrics)",
        library_file.display(),
        out.display(),
        out.display(),
        out.display(),
        gaitlab::curves::FILE,
        out.display()
    );
    Ok(())
}

fn print_results(results: &[PoseResult]) {
    println!(
        "pose  foot   region x (cm)      region y (cm)      found  iterations  ZMP reached (cm)"
    );
    for r in results {
        let t = PoseTarget::paper(r.id).expect("paper ids");
        let zmp = r.zmp_cm.map_or("no contact".to_owned(), |[x, y]| {
            format!("x {x:+.2}, y {y:+.2}")
        });
        println!(
            "{:>4}  {:5}  [{:+.2}, {:+.2}]     [{:+.2}, {:+.2}]     {:5}  {:>10}  {zmp}",
            r.id,
            format!("{:?}", t.foot).to_lowercase(),
            t.region.x_cm[0],
            t.region.x_cm[1],
            t.region.y_cm[0],
            t.region.y_cm[1],
            if r.found { "yes" } else { "no" },
            r.iterations
        );
    }
}

fn print_table_2(p: &PoseResult) {
    println!("\nTable 2, angles of pose 1 (deg): ours | paper");
    let ours = |n: &str| p.joint_deg.get(n).copied().unwrap_or(f64::NAN);
    for (l, lp, r, rp) in gaitlab::report::TABLE_2 {
        println!(
            "  {l:<16} {:>8.2} | {lp:>7.2}    {r:<16} {:>8.2} | {rp:>7.2}",
            ours(l),
            ours(r)
        );
    }
}

fn verify(robot_path: &Path, a: &VerifyArgs) -> Result<()> {
    let robot = super::load_robot(robot_path)?;
    let (_, preset) = Preset::load(&a.preset)?;
    if !(a.hold.is_finite() && a.hold > 0.0) {
        bail!("--hold {} must be a positive number of seconds", a.hold);
    }
    let lib = PoseLibrary::load(&a.library, &robot)?;
    let rows = poses::verify(&robot, &preset, &lib, poses::VERIFY_RAMP_S, a.hold)?;
    let failed = rows.iter().filter(|r| !r.passes()).count();
    if a.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        println!("pose  ZMP after {:.1} s (cm)     in region  stood", a.hold);
        for r in &rows {
            let zmp = r.zmp_cm.map_or("no contact".to_owned(), |[x, y]| {
                format!("x {x:+.2}, y {y:+.2}")
            });
            println!(
                "{:>4}  {zmp:<24} {:9}  {}",
                r.id,
                if r.in_region { "yes" } else { "NO" },
                if r.stood { "yes" } else { "NO" }
            );
        }
        println!("{} of {} poses pass", rows.len() - failed, rows.len());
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
