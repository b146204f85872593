//! `gaitlab fall`: collect labelled samples, train the fall module, test it.

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::{Args, Subcommand};
use gait_runs::fall::{self, FallModule};
use gait_runs::preset::Preset;
use gait_runs::rundir::{default_dir, write_atomic, write_json};

/// Options of `gaitlab fall`.
#[derive(Args, Debug)]
pub struct FallArgs {
    #[command(subcommand)]
    step: FallStep,
}

#[derive(Subcommand, Debug)]
enum FallStep {
    /// Simulate standing, random poses, pushes and falls; write labelled samples.
    Collect(Common),
    /// Train the MLP 10-12-8-1 on the samples of a directory.
    Train(Common),
    /// Test a trained module on its held-out episodes.
    Test(Common),
    /// Collect, train and test in one go.
    Build(Common),
}

#[derive(Args, Debug)]
struct Common {
    /// Preset (name in presets/ or a path).
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Root seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The fall-module directory (default runs/fall-<preset>-seed<seed>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `gaitlab fall ...`.
pub fn run(robot_path: &std::path::Path, args: &FallArgs) -> Result<()> {
    let robot = super::load_robot(robot_path)?;
    let (FallStep::Collect(c) | FallStep::Train(c) | FallStep::Test(c) | FallStep::Build(c)) =
        &args.step;
    let (name, preset) = Preset::load(&c.preset)?;
    let dir = c
        .out
        .clone()
        .unwrap_or_else(|| default_dir("fall", &name, c.seed));
    std::fs::create_dir_all(&dir)?;
    let cfg = &preset.fall;
    let samples = dir.join(fall::SAMPLES_FILE);
    let all_file = dir.join(fall::ALL_SAMPLES_FILE);
    let module_file = dir.join(fall::MODULE_FILE);
    match &args.step {
        FallStep::Collect(_) => {
            let all = fall::collect(&robot, &preset.sim, cfg, c.seed)?;
            let balanced = fall::balance(&all, c.seed);
            fall::write_csv(&all_file, &all)?;
            fall::write_csv(&samples, &balanced)?;
            let fallen = balanced.iter().filter(|s| s.fallen).count();
            outln!(
                "collected {} samples ({} balanced: {fallen} fallen, {} standing) from {} episodes",
                all.len(),
                balanced.len(),
                balanced.len() - fallen,
                cfg.episodes
            );
            outln!("wrote {} and {}", samples.display(), all_file.display());
        }
        FallStep::Train(_) => {
            if !samples.exists() {
                bail!(
                    "no samples in {} (run `gaitlab fall collect` first)",
                    dir.display()
                );
            }
            let balanced = fall::read_csv(&samples)?;
            let module = fall::train(&balanced, &robot, cfg, c.seed)?;
            module.save(&module_file)?;
            outln!(
                "trained on {} samples; wrote {}",
                balanced.len(),
                module_file.display()
            );
        }
        FallStep::Test(_) => {
            let module = FallModule::load(&module_file, &robot)?;
            let report = fall::test(
                &module,
                &fall::read_csv(&all_file)?,
                &fall::read_csv(&samples)?,
                cfg,
            );
            write_json(&dir.join(fall::REPORT_FILE), &report)?;
            print_report(&report, c.json)?;
        }
        FallStep::Build(_) => {
            let report = fall::build(&dir, &robot, &preset.sim, cfg, c.seed)?;
            write_atomic(&dir.join("config.toml"), preset.to_toml().as_bytes())?;
            print_report(&report, c.json)?;
            if !c.json {
                outln!("wrote {} (samples, module, report)", dir.display());
            }
        }
    }
    Ok(())
}

pub fn print_report(r: &fall::FallReport, json: bool) -> Result<()> {
    if json {
        outln!("{}", serde_json::to_string_pretty(r)?);
        return Ok(());
    }
    outln!("fall module, held-out episodes:");
    outln!(
        "  samples        {} ({} train, {} test)",
        r.samples,
        r.train_samples,
        r.test_samples
    );
    outln!("  accuracy       {:.2} %", 100.0 * r.accuracy);
    outln!(
        "  precision      {:.2} %  (of \"fallen\")",
        100.0 * r.precision
    );
    outln!("  recall         {:.2} %", 100.0 * r.recall);
    match (r.mean_lead_s, r.lead_range_s) {
        (Some(m), Some([lo, hi])) => outln!(
            "  warning time   {m:+.3} s before the ground truth on average over {} falls (from {lo:+.3} to {hi:+.3} s)",
            r.falls
        ),
        _ => outln!("  warning time   no held-out falls"),
    }
    outln!("  inference      {:.2} us", r.inference_us);
    Ok(())
}
