//! The `gaitlab` command: parses the command line once into a validated config, runs
//! it, and maps errors to a message and a non-zero exit code.

mod stand;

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
    Stand(stand::StandArgs),
}

fn default_robot() -> &'static str {
    concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/nao/nao.toml")
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Stand(args) => stand::run(&cli.robot, &args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("gaitlab: error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
