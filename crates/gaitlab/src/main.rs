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
    /// Robot description (TOML; it names its MJCF model).
    #[arg(long, global = true, default_value = default_robot())]
    robot: PathBuf,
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
    /// Everything: fall module, 12 poses, the action-time sweep, the baseline, the report.
    Reproduce(cmd::reproduce::ReproduceArgs),
    /// Regenerate the report (Tables 2, 3, 4) of a reproduce run directory.
    Report(cmd::reproduce::ReportArgs),
    /// Trials of any gait: time to 8 cm, speed, falls, yaw deviation.
    Eval(cmd::eval::EvalArgs),
    /// The ZMP walking engine's Table 4 beside the paper's.
    Baseline(cmd::baseline::BaselineArgs),
    /// A 3D replay of one trial of any gait, written as an HTML page for a browser.
    View(cmd::view::ViewArgs),
}

fn default_robot() -> &'static str {
    concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/nao/nao.toml")
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Stand(args) => cmd::stand::run(&cli.robot, args),
        Command::Poses(args) => cmd::poses::run(&cli.robot, args),
        Command::Fall(args) => cmd::fall::run(&cli.robot, args),
        Command::Walk(args) => cmd::walk::run(&cli.robot, args),
        Command::Reproduce(args) => cmd::reproduce::run(&cli.robot, args),
        Command::Report(args) => cmd::reproduce::report(args),
        Command::Eval(args) => cmd::eval::run(&cli.robot, args),
        Command::Baseline(args) => cmd::baseline::run(&cli.robot, args),
        Command::View(args) => cmd::view::run(&cli.robot, args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("gaitlab: error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
