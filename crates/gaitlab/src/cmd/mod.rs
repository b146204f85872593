//! The subcommands: each parses its flags into a validated config and calls the library.

pub mod baseline;
pub mod eval;
pub mod fall;
pub mod poses;
pub mod reproduce;
pub mod stand;
pub mod view;
pub mod walk;

use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result};
use gait_robot::RobotModel;

/// The preset tables a level-1 run reads.
pub const POSE_TABLES: &[&str] = &["sim", "pose", "pose_learning", "fall", "dqn"];
/// The preset tables a level-2 run reads.
pub const WALK_TABLES: &[&str] = &["sim", "fall", "walk", "walk_learning", "walk_dqn"];

/// Loads the robot description, with the file in the error.
pub fn load_robot(path: &Path) -> Result<RobotModel> {
    RobotModel::load(path).with_context(|| format!("loading robot {}", path.display()))
}

/// Claims `out` for a run, whose `config.toml` is `header` (TOML keys of the run: robot,
/// preset name, seed, ...) followed by the whole preset. A new directory takes it. An
/// existing one resumes only if its header keys and the preset tables in `relevant`
/// (the ones this step reads) are the same, the old preset read with today's defaults:
/// a field added to gaitlab since, or a table this step does not read, does not block
/// a resume; a changed value does, and is refused without touching anything.
pub fn claim_run_dir(
    out: &Path,
    header: &str,
    preset: &gaitlab::preset::Preset,
    relevant: &[&str],
) -> Result<()> {
    let config_file = out.join("config.toml");
    let text = format!("{header}\n{}", preset.to_toml());
    if config_file.exists() {
        let old = std::fs::read_to_string(&config_file)
            .with_context(|| format!("reading {}", config_file.display()))?;
        if let Some(why) = config_difference(&old, header, preset, relevant) {
            anyhow::bail!(
                "{} holds a run with another configuration ({why}); give another --out or remove it",
                out.display()
            );
        }
    }
    gaitlab::rundir::write_atomic(&config_file, text.as_bytes())
}

/// What differs between a stored `config.toml` and a new run's header and preset, in
/// the tables of `relevant`; None when the run may resume.
fn config_difference(
    old: &str,
    header: &str,
    preset: &gaitlab::preset::Preset,
    relevant: &[&str],
) -> Option<String> {
    // The header is every line before the first table.
    let split = old
        .lines()
        .position(|l| l.trim_start().starts_with('['))
        .unwrap_or(old.lines().count());
    let old_header = old.lines().take(split).collect::<Vec<_>>().join("\n");
    let old_preset = old.lines().skip(split).collect::<Vec<_>>().join("\n");
    let keys = |text: &str| text.parse::<toml::Table>().map_err(|e| e.to_string());
    match (keys(&old_header), keys(header)) {
        (Ok(a), Ok(b)) if a == b => {}
        (Ok(a), Ok(b)) => {
            let key = b
                .iter()
                .find(|(k, v)| a.get(*k) != Some(*v))
                .map(|(k, _)| k.clone())
                .or_else(|| a.keys().find(|k| !b.contains_key(*k)).cloned());
            return Some(format!("{} differs", key.unwrap_or_default()));
        }
        (Err(e), _) | (_, Err(e)) => return Some(format!("unreadable header: {e}")),
    }
    let old_preset = match gaitlab::preset::Preset::parse(&old_preset) {
        Ok(p) => p,
        Err(e) => return Some(format!("its preset no longer reads: {e:#}")),
    };
    let tables = |p: &gaitlab::preset::Preset| toml::Table::try_from(p).ok();
    let (a, b) = (tables(&old_preset)?, tables(preset)?);
    relevant
        .iter()
        .find(|t| a.get(**t) != b.get(**t))
        .map(|t| match (a.get(*t), b.get(*t)) {
            (Some(toml::Value::Table(old)), Some(toml::Value::Table(new))) => {
                format!("[{t}] differs: {}", differing_keys(old, new).join(", "))
            }
            _ => format!("[{t}] differs"),
        })
}

/// The keys whose values differ between two tables (present in one only included),
/// sorted.
fn differing_keys(a: &toml::Table, b: &toml::Table) -> Vec<String> {
    let mut keys: Vec<String> = a
        .keys()
        .chain(b.keys())
        .filter(|k| a.get(*k) != b.get(*k))
        .cloned()
        .collect();
    keys.sort();
    keys.dedup();
    keys
}

/// Loads the fall module a user named with `--fall-module`: its weights file, or a
/// directory holding `fall_module.safetensors` (the `fall` folder of a run). Called
/// before a run directory is touched, so a bad path writes nothing.
pub fn given_fall_module(
    path: Option<&Path>,
    robot: &RobotModel,
) -> Result<Option<gaitlab::fall::FallModule>> {
    use gaitlab::fall::{FallModule, MODULE_FILE};
    let Some(path) = path else { return Ok(None) };
    let file = if path.is_dir() {
        path.join(MODULE_FILE)
    } else {
        path.to_owned()
    };
    FallModule::load(&file, robot)
        .with_context(|| format!("--fall-module {}", path.display()))
        .map(Some)
}

/// The fall detection a run uses: ground truth, the module the user gave (see
/// [`given_fall_module`]), or one built (once) into `out/fall`.
pub fn fall_choice(
    out: &Path,
    robot: &RobotModel,
    preset: &gaitlab::preset::Preset,
    module: Option<gaitlab::fall::FallModule>,
    seed: u64,
    quiet: bool,
) -> Result<gaitlab::poses::FallChoice> {
    use gaitlab::fall::{self, FallDetectorKind, FallModule};
    use gaitlab::poses::FallChoice;
    let threshold = preset.fall.threshold;
    Ok(match (preset.fall.detector, module) {
        (FallDetectorKind::GroundTruth, _) => FallChoice::GroundTruth,
        (FallDetectorKind::Learned, Some(module)) => FallChoice::Learned(module, threshold),
        (FallDetectorKind::Learned, None) => {
            let dir = out.join("fall");
            let file = dir.join(fall::MODULE_FILE);
            if !file.exists() {
                if !quiet {
                    eprintln!("building the fall module in {}", dir.display());
                }
                let seed = gait_learn::derive_seed_indexed(seed, "fall", 0);
                let r = fall::build(&dir, robot, &preset.sim, &preset.fall, seed)?;
                if !quiet {
                    eprintln!(
                        "  held-out accuracy {:.2} %, precision {:.2} %, recall {:.2} %",
                        100.0 * r.accuracy,
                        100.0 * r.precision,
                        100.0 * r.recall
                    );
                }
            }
            FallChoice::Learned(FallModule::load(&file, robot)?, threshold)
        }
    })
}

/// A flag that Ctrl-C sets; long runs checkpoint and stop when they see it.
pub fn stop_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    // A second handler cannot be installed (tests call this more than once): ignore that.
    let _ = ctrlc::set_handler(move || {
        eprintln!(
            "\ngaitlab: interrupted; writing checkpoints (run the same command again to resume)"
        );
        f.store(true, Ordering::SeqCst);
    });
    flag
}

/// The clause a summary line adds for results read back from an earlier invocation
/// ("" when there are none).
pub fn read_back_note(read_back: usize) -> String {
    if read_back > 0 {
        format!("; {read_back} read back from an earlier invocation")
    } else {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gaitlab::preset::Preset;

    fn fresh_dir(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("gaitlab-unit-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    const HEADER: &str = "# gaitlab poses run\nrobot = \"NAO\"\npreset = \"paper\"\nseed = 0\n";

    #[test]
    fn a_run_directory_resumes_only_its_own_configuration() {
        let dir = fresh_dir("claim");
        let (_, paper) = Preset::load("paper").unwrap();
        claim_run_dir(&dir, HEADER, &paper, POSE_TABLES).unwrap();
        let stored = std::fs::read_to_string(dir.join("config.toml")).unwrap();
        claim_run_dir(&dir, HEADER, &paper, POSE_TABLES).unwrap();

        // A table a level-1 run does not read may change.
        let mut other_walk = paper.clone();
        other_walk.walk_dqn.total_steps += 1;
        claim_run_dir(&dir, HEADER, &other_walk, POSE_TABLES).unwrap();

        // One it reads may not, nor the header; the file stays as it was.
        std::fs::write(dir.join("config.toml"), &stored).unwrap();
        let mut other_pose = paper.clone();
        other_pose.dqn.total_steps += 1;
        let err = claim_run_dir(&dir, HEADER, &other_pose, POSE_TABLES).unwrap_err();
        assert!(
            format!("{err:#}").contains("[dqn] differs: total_steps"),
            "{err:#}"
        );
        let err = claim_run_dir(
            &dir,
            &HEADER.replace("seed = 0", "seed = 1"),
            &paper,
            POSE_TABLES,
        )
        .unwrap_err();
        assert!(format!("{err:#}").contains("seed differs"), "{err:#}");
        assert_eq!(
            std::fs::read_to_string(dir.join("config.toml")).unwrap(),
            stored
        );
    }

    #[test]
    fn a_run_written_before_a_field_existed_resumes() {
        let dir = fresh_dir("claim-old");
        let (_, paper) = Preset::load("paper").unwrap();
        claim_run_dir(&dir, HEADER, &paper, WALK_TABLES).unwrap();
        // As written by a gaitlab without `walk_learning.use_unfound_poses`.
        let stored = std::fs::read_to_string(dir.join("config.toml")).unwrap();
        let older: String = stored
            .lines()
            .filter(|l| !l.starts_with("use_unfound_poses"))
            .map(|l| format!("{l}\n"))
            .collect();
        assert_ne!(older, stored);
        std::fs::write(dir.join("config.toml"), older).unwrap();
        claim_run_dir(&dir, HEADER, &paper, WALK_TABLES).unwrap();
    }
}
