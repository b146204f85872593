//! `gaitlab info`: where this program finds its robots, presets, terrains and MuJoCo
//! library, and which matrix kernel it runs.

use std::path::{Path, PathBuf};

use anyhow::Result;
use gait_runs::data::{self, DATA_ENV};
use gait_runs::prelude::Kernel;
use serde::Serialize;

/// Options of `gaitlab info`.
#[derive(clap::Args, Debug)]
pub struct InfoArgs {
    /// Print one JSON object instead of lines.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Info {
    version: &'static str,
    program: Option<PathBuf>,
    data_dir: PathBuf,
    data_source: &'static str,
    robot: PathBuf,
    robot_exists: bool,
    robots: Vec<String>,
    presets: Vec<String>,
    terrains: Vec<String>,
    mujoco_version: &'static str,
    mujoco_library: Option<PathBuf>,
    kernel: String,
    glibc_tunables: Option<String>,
}

/// The MuJoCo shared library this process mapped, from the kernel's list of
/// the process's mappings (Linux only).
fn mujoco_library() -> Option<PathBuf> {
    let maps = std::fs::read_to_string("/proc/self/maps").ok()?;
    maps.lines()
        .filter_map(|line| line.split_whitespace().nth(5))
        .find(|path| {
            Path::new(path)
                .file_name()
                .and_then(|f| f.to_str())
                .is_some_and(|f| f.starts_with("libmujoco"))
        })
        .map(PathBuf::from)
}

pub fn run(robot: &Path, args: &InfoArgs) -> Result<()> {
    let (data_dir, source) = data::data_dir();
    let (robots, presets) = data::shipped();
    let info = Info {
        version: env!("CARGO_PKG_VERSION"),
        program: std::env::current_exe().ok(),
        data_dir: data_dir.canonicalize().unwrap_or(data_dir),
        data_source: source.describe(),
        robot: robot.to_owned(),
        robot_exists: robot.is_file(),
        robots,
        presets,
        terrains: data::shipped_terrains(),
        mujoco_version: gait_runs::prelude::mujoco_version(),
        mujoco_library: mujoco_library(),
        kernel: Kernel::current().label(),
        glibc_tunables: std::env::var("GLIBC_TUNABLES").ok(),
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&info)?);
        return Ok(());
    }
    let shown = |p: &Option<PathBuf>| {
        p.as_ref()
            .map_or("unknown".into(), |p| p.display().to_string())
    };
    outln!("gaitlab {}", info.version);
    outln!("program:  {}", shown(&info.program));
    outln!(
        "data:     {} ({})",
        info.data_dir.display(),
        info.data_source
    );
    outln!("          (set {DATA_ENV} to use another folder)");
    outln!("robots:   {}", info.robots.join(", "));
    outln!("presets:  {}", info.presets.join(", "));
    outln!("terrains: {}", info.terrains.join(", "));
    let missing = if info.robot_exists { "" } else { " (missing)" };
    outln!("robot:    {}{missing}", info.robot.display());
    outln!(
        "MuJoCo:   {} from {}",
        info.mujoco_version,
        shown(&info.mujoco_library)
    );
    outln!("kernel:   {}", info.kernel);
    if let Some(t) = &info.glibc_tunables {
        outln!("glibc:    GLIBC_TUNABLES={t}");
    }
    Ok(())
}
