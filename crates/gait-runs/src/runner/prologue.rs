//! A level run's prologue, written once for every level: its directory created and
//! claimed for its configuration (and for the pose library it learns on, by
//! content), then the fall detection it uses chosen.

use std::path::Path;

use gait_robot::RobotModel;
use gait_tasks::PoseLibrary;

use crate::runner::error::{Result, io};
use crate::runner::fall::{FallChoice, FallModule, fall_choice};
use crate::runner::preset::Preset;
use crate::runner::progress::Progress;
use crate::runner::rundir::{
    RunInput, RunLock, claim_run_dir, claim_run_dir_with_inputs, run_header, write_atomic,
};

/// The file in a walk or activity run directory that holds the poses it learns on.
pub const RUN_POSES_FILE: &str = "poses.toml";

/// A level's run as its prologue claims it.
pub struct RunStart<'a> {
    /// The run directory.
    pub out: &'a Path,
    /// What the run is (`walk`, `activity`, `poses`, `task`): its header's first line.
    pub kind: &'a str,
    /// The robot.
    pub robot: &'a RobotModel,
    /// The preset, written whole into the run's `config.toml`.
    pub preset: &'a Preset,
    /// The preset's name, in the header.
    pub preset_name: &'a str,
    /// The root seed, in the header.
    pub seed: u64,
    /// The header's lines beyond robot, preset and seed (TOML keys of the run).
    pub extra: &'a [String],
    /// The preset tables the run reads: a resume needs them unchanged.
    pub tables: &'a [&'a str],
    /// The pose library the run learns on and the file it was read from: recorded by
    /// content in the header and copied into the run's [`RUN_POSES_FILE`]. None: the
    /// run learns on no library.
    pub poses: Option<(&'a PoseLibrary, &'a Path)>,
}

impl RunStart<'_> {
    /// Creates the directory and claims it ([`claim_run_dir`], or
    /// [`claim_with_poses`] for a run that learns on a library). The lock is returned:
    /// keep it while the run writes.
    pub fn claim(&self) -> Result<RunLock> {
        std::fs::create_dir_all(self.out).map_err(io("creating", self.out))?;
        let header = run_header(
            self.kind,
            self.robot,
            self.preset_name,
            self.seed,
            self.extra,
        );
        match self.poses {
            None => claim_run_dir(self.out, &header, self.preset, self.tables),
            Some((library, path)) => {
                claim_with_poses(self.out, &header, self.preset, self.tables, library, path)
            }
        }
    }

    /// [`RunStart::claim`], then the fall detection the run uses ([`fall_choice`]:
    /// ground truth, `module`, or one built once into `out/fall`).
    pub fn claim_with_fall(
        &self,
        module: Option<FallModule>,
        progress: &dyn Progress,
    ) -> Result<(RunLock, FallChoice)> {
        let lock = self.claim()?;
        let fall = fall_choice(
            self.out,
            self.robot,
            self.preset,
            module,
            self.seed,
            progress,
        )?;
        Ok((lock, fall))
    }
}

/// Claims `out` ([`claim_run_dir_with_inputs`]) for a run that learns on `library`
/// (read from `path`), recorded by content, and writes the run's copy of it
/// ([`RUN_POSES_FILE`]). A directory that learned on other poses is refused, naming
/// `path` and the poses that differ from its copy; nothing is written.
pub fn claim_with_poses(
    out: &Path,
    header: &str,
    preset: &Preset,
    tables: &[&str],
    library: &PoseLibrary,
    path: &Path,
) -> Result<RunLock> {
    let copy = out.join(RUN_POSES_FILE);
    let text = library.to_toml(&copy)?;
    let explain = || {
        let old: PoseLibrary = toml::from_str(&std::fs::read_to_string(&copy).ok()?).ok()?;
        let what = old.difference(library)?;
        Some(format!("from its copy {} to now, {what}", copy.display()))
    };
    let poses = RunInput {
        key: "poses",
        path,
        content: text.as_bytes(),
        explain: Some(&explain),
    };
    let lock = claim_run_dir_with_inputs(out, header, preset, tables, &[poses])?;
    write_atomic(&copy, text.as_bytes())?;
    Ok(lock)
}
