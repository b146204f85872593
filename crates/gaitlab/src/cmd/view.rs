//! `gaitlab view GAIT`: a 3D replay of one trial of any gait, as an HTML page.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use gait_runs::eval::record_trial;

use super::eval::{GaitArgs, GaitSetup};

/// Options of `gaitlab view`.
#[derive(clap::Args, Debug)]
pub struct ViewArgs {
    #[command(flatten)]
    gait: GaitArgs,
    /// The page to write.
    #[arg(long, default_value = "replay.html")]
    out: PathBuf,
}

/// Runs `gaitlab view`.
pub fn run(robot_path: &Path, args: &ViewArgs) -> Result<()> {
    let seconds = args.gait.seconds;
    if !(seconds > 0.0 && seconds <= 120.0) {
        bail!("--seconds {seconds}: replay between 0 and 120 s");
    }
    if args.out.extension().is_none_or(|e| e != "html") {
        bail!("--out {}: the replay is an .html page", args.out.display());
    }
    if let Some(dir) = args.gait.task_dir() {
        let robot = super::load_robot(robot_path)?;
        let (_, replay) = gait_runs::goto::evaluate_task(
            &dir,
            &robot,
            &args.gait.task_sim(&dir)?,
            gait_runs::prelude::FallDetection::GroundTruth,
            1,
            args.gait.seed,
            args.gait.perturb_deg,
            true,
            &mut |_| {},
        )?;
        return write(&replay.expect("trial 0 is recorded"), &args.out);
    }
    let GaitSetup {
        robot,
        sim,
        mut gait,
    } = args.gait.set_up(robot_path)?;
    let config = args.gait.trials_of(gait.as_ref(), 1, None, sim.noise);
    config.validate().context("--seconds/--perturb-deg")?;
    let (_, replay) = record_trial(gait.as_mut(), &robot, &sim, &config)?;
    write(&replay, &args.out)
}

/// Writes `replay`'s page to `out` and says what it holds.
fn write(replay: &gait_runs::replay::Replay, out: &Path) -> Result<()> {
    gait_runs::rundir::write_atomic(out, replay.to_html().as_bytes())?;
    outln!(
        "{}: {}; wrote {} ({} frames; open it in a browser)",
        replay.gait,
        replay.summary,
        out.display(),
        replay.frames.len()
    );
    Ok(())
}
