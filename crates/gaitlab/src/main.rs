//! The `gaitlab` command: parses the command line once into a validated config, runs
//! it, and maps errors to a message and a non-zero exit code.

#[macro_use]
mod out;
mod cmd;
mod progress;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// A simulated NAO H25 that learns to walk (Calvo et al., Appl. Sci. 2019, in MuJoCo).
#[derive(Parser, Debug)]
#[command(name = "gaitlab", version, about)]
struct Cli {
    /// Robot: a name in the data folder's robots/ (`nao`), or the path of a
    /// robot description (TOML; it names its MJCF model). See `gaitlab info`.
    #[arg(long, global = true, default_value = gait_runs::data::DEFAULT_ROBOT)]
    robot: String,
    /// Use the portable matrix kernel: results identical on every x86-64 CPU
    /// (the default kernel is faster, and identical only on the same kind of CPU).
    #[arg(long, global = true)]
    deterministic: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate the robot standing in StandInit and print its sensors.
    Stand(cmd::stand::StandArgs),
    /// Level 1: learn the 12 ZMP poses, or verify a pose library.
    Poses(cmd::poses::PosesArgs),
    /// The fall module: collect samples, train, test.
    Fall(cmd::fall::FallArgs),
    /// Level 2: learn to walk as a sequence of poses, for one or more action times.
    Walk(cmd::walk::WalkArgs),
    /// Level 2 beyond walking forward: learn to walk backward, step sideways, turn, sit
    /// down, stand up or wave hello, or mirror a learned activity.
    Activity(cmd::activity::ActivityArgs),
    /// Level 3: learn a task whose actions are learned activities (goto a marker).
    Task(cmd::task::TaskArgs),
    /// Everything: fall module, 12 poses, the action-time sweep, the baseline, the report.
    Reproduce(cmd::reproduce::ReproduceArgs),
    /// Regenerate the report (Tables 2, 3, 4) of a reproduce run directory.
    Report(cmd::reproduce::ReportArgs),
    /// Trials of any gait: time to 8 cm, speed, falls, yaw deviation.
    Eval(cmd::eval::EvalArgs),
    /// Every gait on every terrain and push level: falls, courses, speed, heading drift.
    Robustness(cmd::robustness::RobustnessArgs),
    /// The ZMP walking engine's Table 4 beside the paper's.
    Baseline(cmd::baseline::BaselineArgs),
    /// A 3D replay of one trial of any gait, written as an HTML page for a browser.
    View(cmd::view::ViewArgs),
    /// A learned network (pose, walker, fall module) as ONNX, or poses as NAOqi keyframes.
    Export(cmd::export::ExportArgs),
    /// Where this gaitlab finds its robots, presets, terrains and MuJoCo, and its kernel.
    Info(cmd::info::InfoArgs),
}

/// What `--deterministic` hides from glibc's choice of routines.
const LIBM_MASK: &str = "glibc.cpu.hwcaps=-AVX,-AVX2,-FMA,-FMA4";

/// glibc picks its libm routines (sin, exp, atan2, ... used by MuJoCo and by
/// gaitlab) by the CPU when a program starts: variants with fused
/// multiply-adds where the CPU has FMA, and those round differently. On this
/// project's machine a `--deterministic` pose run came out different with the
/// FMA variants hidden. The choice can only be steered by `GLIBC_TUNABLES` at
/// start-up, so a `--deterministic` process starts itself again, once, in
/// place (exec, no child), with the vector variants hidden: every x86-64 CPU
/// then runs the same baseline routines. MuJoCo itself has no such dispatch
/// (its library is built for AVX without FMA).
#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
fn pin_libm() -> std::io::Result<()> {
    use std::os::unix::process::CommandExt;
    let current = std::env::var("GLIBC_TUNABLES").unwrap_or_default();
    if current.split(':').any(|t| t == LIBM_MASK) {
        return Ok(());
    }
    let tunables = if current.is_empty() {
        LIBM_MASK.to_owned()
    } else {
        format!("{current}:{LIBM_MASK}")
    };
    let mut args = std::env::args_os();
    let arg0 = args.next().unwrap_or_else(|| "gaitlab".into());
    Err(std::process::Command::new(std::env::current_exe()?)
        .arg0(arg0)
        .args(args)
        .env("GLIBC_TUNABLES", tunables)
        .exec())
}

#[cfg(not(all(target_os = "linux", target_arch = "x86_64")))]
fn pin_libm() -> std::io::Result<()> {
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if cli.deterministic {
        if let Err(err) = pin_libm() {
            eprintln!("gaitlab: error: --deterministic: cannot restart with a fixed libm: {err}");
            return ExitCode::FAILURE;
        }
        gait_runs::prelude::Kernel::Portable.select();
    }
    let robot: PathBuf = gait_runs::data::resolve_robot(&cli.robot);
    let result = match &cli.command {
        Command::Stand(args) => cmd::stand::run(&robot, args),
        Command::Poses(args) => cmd::poses::run(&robot, args),
        Command::Fall(args) => cmd::fall::run(&robot, args),
        Command::Walk(args) => cmd::walk::run(&robot, args),
        Command::Activity(args) => cmd::activity::run(&robot, args),
        Command::Task(args) => cmd::task::run(&robot, args),
        Command::Reproduce(args) => cmd::reproduce::run(&robot, args),
        Command::Report(args) => cmd::reproduce::report(args),
        Command::Eval(args) => cmd::eval::run(&robot, args),
        Command::Robustness(args) => cmd::robustness::run(&robot, args),
        Command::Baseline(args) => cmd::baseline::run(&robot, args),
        Command::View(args) => cmd::view::run(&robot, args),
        Command::Export(args) => cmd::export::run(&robot, args),
        Command::Info(args) => cmd::info::run(&robot, args),
    };
    if result.is_ok() && gait_runs::rundir::kept_read_only() {
        eprintln!(
            "gaitlab: note: the run directory is on a read-only file system: \
             its files were read and kept as they were, nothing was written"
        );
    }
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("gaitlab: error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
