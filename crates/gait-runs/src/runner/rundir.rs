//! Run directories: atomic writes and the files every run leaves.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use gait_robot::RobotModel;
use serde::de::DeserializeOwned;

use crate::runner::error::{Result, RunError, io, parse};

/// Writes `bytes` to `path` atomically: a temporary file beside it, then a rename,
/// so that a reader (or an interrupted run) never sees half a file. The temporary
/// file's name holds the process id (two processes never write the same one), and it
/// is removed if the write fails.
///
/// On a read-only file system a file that exists is kept as it is (a finished run
/// read back there writes nothing new; [`kept_read_only`] says it happened); a file
/// that does not exist yet is an error.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io("creating", dir))?;
    }
    let tmp = path.with_extension(format!(
        "{}.{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or(""),
        std::process::id()
    ));
    if let Err(e) = std::fs::write(&tmp, bytes) {
        let _ = std::fs::remove_file(&tmp);
        if e.kind() == std::io::ErrorKind::ReadOnlyFilesystem && path.is_file() {
            KEPT_READ_ONLY.store(true, Ordering::Relaxed);
            return Ok(());
        }
        return Err(io("writing", &tmp)(e));
    }
    std::fs::rename(&tmp, path).map_err(|source| {
        let _ = std::fs::remove_file(&tmp);
        RunError::Rename {
            from: tmp,
            to: path.to_owned(),
            source,
        }
    })
}

static KEPT_READ_ONLY: AtomicBool = AtomicBool::new(false);

/// Whether [`write_atomic`] kept an existing file because its file system is
/// read-only (so a command can say that it wrote nothing).
pub fn kept_read_only() -> bool {
    KEPT_READ_ONLY.load(Ordering::Relaxed)
}

/// The lock file of a run directory.
pub const LOCK_FILE: &str = ".gaitlab.lock";

/// An exclusive hold on a run directory, released when dropped and by the operating
/// system when the process ends in any way (`kill -9` included). On a read-only
/// file system there is nothing to hold: no process can write there.
#[derive(Debug)]
pub struct RunLock {
    _file: Option<std::fs::File>,
}

/// Takes the run directory `dir` for this process (creating it): a second process
/// that asks for it while the first runs is refused, naming the holder's process id.
pub fn lock_run_dir(dir: &Path) -> Result<RunLock> {
    use std::io::{Read, Seek, Write};
    std::fs::create_dir_all(dir).map_err(io("creating", dir))?;
    let path = dir.join(LOCK_FILE);
    let opened = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path);
    let mut file = match opened {
        Err(e) if e.kind() == std::io::ErrorKind::ReadOnlyFilesystem => {
            return Ok(RunLock { _file: None });
        }
        other => other.map_err(io("opening", &path))?,
    };
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            let mut holder = String::new();
            let _ = file.read_to_string(&mut holder);
            return Err(RunError::Locked {
                dir: dir.to_owned(),
                holder: holder.trim().to_owned(),
            });
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(io("locking", &path)(e)),
    }
    let pid = std::process::id().to_string();
    file.set_len(0)
        .and_then(|()| file.rewind())
        .and_then(|()| file.write_all(pid.as_bytes()))
        .map_err(io("writing", &path))?;
    Ok(RunLock { _file: Some(file) })
}

/// Writes a value as pretty JSON, atomically.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    let text = serde_json::to_string_pretty(value)?;
    write_atomic(path, (text + "\n").as_bytes())
}

/// The summary every run directory's step writes.
pub const SUMMARY_FILE: &str = "summary.json";

/// The default run directory of a command: `runs/<kind>-<preset>-seed<seed>`.
pub fn default_dir(kind: &str, preset: &str, seed: u64) -> PathBuf {
    PathBuf::from("runs").join(format!("{kind}-{preset}-seed{seed}"))
}

/// The preset tables a level-1 run reads.
pub const POSE_TABLES: &[&str] = &[
    "sim",
    "pose",
    "stepping_pose",
    "turning_pose",
    "crouch_pose",
    "hello_pose",
    "side_pose",
    "pose_learning",
    "fall",
    "dqn",
];
/// The preset tables a level-2 run reads.
pub const WALK_TABLES: &[&str] = &["sim", "fall", "walk", "walk_learning", "walk_dqn"];

/// Claims `out` for a run, whose `config.toml` is `header` (TOML keys of the run: robot,
/// preset name, seed, ...) followed by the whole preset. A new directory takes it. An
/// existing one resumes only if its header keys and the preset tables in `relevant`
/// (the ones this step reads) are the same, the old preset read with today's defaults:
/// a field added to gaitlab since, or a table this step does not read, does not block
/// a resume; a changed value does, and is refused without touching anything.
///
/// The directory is locked for the run ([`lock_run_dir`]; the lock is returned, keep
/// it while the run writes), and a non-empty directory without a `config.toml` (one
/// gaitlab did not create) is refused.
pub fn claim_run_dir(
    out: &Path,
    header: &str,
    preset: &crate::runner::preset::Preset,
    relevant: &[&str],
) -> Result<RunLock> {
    claim_run_dir_with_inputs(out, header, preset, relevant, &[])
}

/// A file a run reads and learns on (a pose library), recorded in its `config.toml` by
/// content: `KEY = "PATH"` (where it was read from, made absolute: for the reader, not
/// compared) and `KEY_sha256 = "..."`, the SHA-256 of the content as the run uses it.
/// A run resumed over another content is refused, naming the file; the same content
/// read from another path or spelling of it resumes.
pub struct RunInput<'a> {
    /// Its key in the run's header (`poses`).
    pub key: &'static str,
    /// Where it was read from.
    pub path: &'a Path,
    /// Its content as the run uses it.
    pub content: &'a [u8],
    /// What differs between the run's copy of it (a file in the run directory) and
    /// this content, for the message; None: the copy's name and nothing more.
    pub explain: Option<&'a dyn Fn() -> Option<String>>,
}

impl RunInput<'_> {
    /// Its two header lines.
    fn header_lines(&self) -> String {
        format!(
            "{} = {:?}\n{}{HASH_SUFFIX} = {:?}\n",
            self.key,
            absolute(self.path).display().to_string(),
            self.key,
            sha256_hex(self.content)
        )
    }
}

/// The suffix of a header key that records an input by content.
const HASH_SUFFIX: &str = "_sha256";

/// The SHA-256 of `bytes`, as 64 lowercase hex digits.
///
/// ```
/// assert_eq!(
///     gait_runs::rundir::sha256_hex(b"abc"),
///     "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
/// );
/// ```
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// `path` made absolute against the working directory (`.` components dropped,
/// symbolic links kept), so that a run directory records the same path whatever
/// directory it was started from; `path` itself if that fails.
pub fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_owned())
}

/// [`claim_run_dir`] for a run that learns on `inputs`: their paths and hashes are
/// added to `header`, and a directory that recorded another content for one of them
/// is refused, naming the file, the run's copy and what differs.
pub fn claim_run_dir_with_inputs(
    out: &Path,
    header: &str,
    preset: &crate::runner::preset::Preset,
    relevant: &[&str],
    inputs: &[RunInput<'_>],
) -> Result<RunLock> {
    let mut header = header.to_owned();
    for input in inputs {
        header.push_str(&input.header_lines());
    }
    let header = header.as_str();
    let lock = lock_run_dir(out)?;
    let config_file = out.join("config.toml");
    let text = format!("{header}\n{}", preset.to_toml());
    if !config_file.exists() {
        let listing = std::fs::read_dir(out).map_err(io("listing", out))?;
        let foreign = listing
            .filter_map(|e| e.ok())
            .map(|e| e.file_name())
            .find(|name| name != LOCK_FILE);
        if let Some(name) = foreign {
            return Err(RunError::ForeignDir {
                dir: out.to_owned(),
                first: name.to_string_lossy().into_owned(),
            });
        }
    }
    if config_file.exists() {
        let old = std::fs::read_to_string(&config_file).map_err(io("reading", &config_file))?;
        if let Some(why) = config_difference(&old, header, preset, relevant) {
            let why = match inputs
                .iter()
                .find(|i| why.starts_with(&input_differs(i.key)))
            {
                Some(RunInput {
                    explain: Some(explain),
                    ..
                }) => match explain() {
                    Some(what) => format!("{why}: {what}"),
                    None => why,
                },
                _ => why,
            };
            return Err(RunError::RunDir {
                dir: out.to_owned(),
                why,
            });
        }
        if old == text {
            // Nothing to write: a resumed run leaves its file (and its time) alone.
            return Ok(lock);
        }
    }
    write_atomic(&config_file, text.as_bytes())?;
    Ok(lock)
}

/// Whether a stored configuration (a preset's TOML, without a header) holds the same
/// `tables` as `preset`, read with today's defaults.
pub fn same_tables(old: &str, preset: &crate::runner::preset::Preset, tables: &[&str]) -> bool {
    config_difference(old, "", preset, tables).is_none()
}

/// What differs between a stored `config.toml` and a new run's header and preset, in
/// the tables of `relevant`; None when the run may resume.
fn config_difference(
    old: &str,
    header: &str,
    preset: &crate::runner::preset::Preset,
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
        (Ok(mut a), Ok(mut b)) => {
            if let Some(why) = inputs_difference(&mut a, &mut b) {
                return Some(why);
            }
            if a == b {
                return preset_difference(&old_preset, preset, relevant);
            }
            let key = b
                .iter()
                .find(|(k, v)| a.get(*k) != Some(*v))
                .map(|(k, _)| k.clone())
                .or_else(|| a.keys().find(|k| !b.contains_key(*k)).cloned());
            Some(format!("{} differs", key.unwrap_or_default()))
        }
        (Err(e), _) | (_, Err(e)) => Some(format!("unreadable header: {e}")),
    }
}

/// The start of the message of an input whose content differs.
fn input_differs(key: &str) -> String {
    format!("{key} differs: ")
}

/// Compares the inputs a new header records by content (`KEY_sha256`) with an old
/// header's, and takes them out of both (the path beside a hash is not compared): what
/// differs, if an input does. An old header without the hash (a run written before
/// inputs were hashed) compares the path, as it did then.
fn inputs_difference(old: &mut toml::Table, new: &mut toml::Table) -> Option<String> {
    let hashed: Vec<String> = new
        .keys()
        .filter_map(|k| k.strip_suffix(HASH_SUFFIX).map(str::to_owned))
        .collect();
    for key in hashed {
        let hash_key = format!("{key}{HASH_SUFFIX}");
        let (Some(new_hash), new_path) = (new.remove(&hash_key), new.remove(&key)) else {
            continue;
        };
        let (old_hash, old_path) = (old.remove(&hash_key), old.remove(&key));
        let shown = |v: &Option<toml::Value>| {
            v.as_ref()
                .and_then(|v| v.as_str().map(str::to_owned))
                .unwrap_or_else(|| "(none)".into())
        };
        let short = |v: &toml::Value| {
            v.as_str()
                .map_or(String::new(), |h| h.chars().take(12).collect())
        };
        match old_hash {
            Some(old_hash) if old_hash != new_hash => {
                return Some(format!(
                    "{}{} (sha256 {}…) is not the {key} this run learned on (sha256 {}…, read from {})",
                    input_differs(&key),
                    shown(&new_path),
                    short(&new_hash),
                    short(&old_hash),
                    shown(&old_path),
                ));
            }
            Some(_) => {}
            None if old_path
                .as_ref()
                .and_then(|p| p.as_str())
                .map(|p| absolute(Path::new(p)))
                != new_path
                    .as_ref()
                    .and_then(|p| p.as_str())
                    .map(PathBuf::from) =>
            {
                return Some(format!(
                    "{}{} is not the file this run learned on ({})",
                    input_differs(&key),
                    shown(&new_path),
                    shown(&old_path),
                ));
            }
            None => {}
        }
    }
    None
}

/// What differs between the old preset's text and `preset` in the tables of
/// `relevant`, the old one read with today's defaults.
fn preset_difference(
    old_preset: &str,
    preset: &crate::runner::preset::Preset,
    relevant: &[&str],
) -> Option<String> {
    let old_preset = match crate::runner::preset::Preset::parse(old_preset)
        .and_then(|mut p| p.read_tables_as(preset).map(|()| p))
    {
        Ok(p) => p,
        Err(e) => return Some(format!("its preset no longer reads: {}", e.chain())),
    };
    let tables = |p: &crate::runner::preset::Preset| toml::Table::try_from(p).ok();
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

/// The header of a run directory's `config.toml`: what kind of run, the robot, the
/// preset, the seed, and `extra` lines (`key = value`).
pub fn run_header(
    kind: &str,
    robot: &RobotModel,
    preset: &str,
    seed: u64,
    extra: &[String],
) -> String {
    let mut h = format!(
        "# gaitlab {} {kind} run\nrobot = {:?}\npreset = {preset:?}\nseed = {seed}\n",
        env!("CARGO_PKG_VERSION"),
        robot.name,
    );
    for line in extra {
        h.push_str(line);
        h.push('\n');
    }
    h
}

/// Reads a typed summary file.
pub fn read_summary<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(io("reading", path))?;
    serde_json::from_str(&text).map_err(parse("invalid JSON in", path))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runner::preset::Preset;

    /// A fresh folder, removed when dropped.
    fn fresh_dir(name: &str) -> tempfile::TempDir {
        tempfile::Builder::new()
            .prefix(&format!("gaitlab-unit-{name}-"))
            .tempdir()
            .unwrap()
    }

    /// The pose library `path` of `content`, as a run's input.
    fn input<'a>(path: &'a Path, content: &'a [u8]) -> RunInput<'a> {
        RunInput {
            key: "poses",
            path,
            content,
            explain: None,
        }
    }

    const HEADER: &str = "# gaitlab poses run\nrobot = \"NAO\"\npreset = \"paper\"\nseed = 0\n";

    #[test]
    fn a_run_directory_resumes_only_its_own_configuration() {
        let root = fresh_dir("claim");
        let dir = root.path();
        let (_, paper) = Preset::load("paper").unwrap();
        claim_run_dir(dir, HEADER, &paper, POSE_TABLES).unwrap();
        let stored = std::fs::read_to_string(dir.join("config.toml")).unwrap();
        // The same configuration again leaves the file as it is (not even
        // replaced by an equal one: a finished run's directory may be read-only).
        let inode = || {
            use std::os::unix::fs::MetadataExt;
            std::fs::metadata(dir.join("config.toml")).unwrap().ino()
        };
        let before = inode();
        claim_run_dir(dir, HEADER, &paper, POSE_TABLES).unwrap();
        assert_eq!(inode(), before, "config.toml was rewritten");

        // A table a level-1 run does not read may change.
        let mut other_walk = paper.clone();
        other_walk.walk_dqn.total_steps += 1;
        claim_run_dir(dir, HEADER, &other_walk, POSE_TABLES).unwrap();

        // One it reads may not, nor the header; the file stays as it was.
        std::fs::write(dir.join("config.toml"), &stored).unwrap();
        let mut other_pose = paper.clone();
        other_pose.dqn.total_steps += 1;
        let err = claim_run_dir(dir, HEADER, &other_pose, POSE_TABLES).unwrap_err();
        assert!(
            err.chain()
                .to_string()
                .contains("[dqn] differs: total_steps"),
            "{}",
            err.chain()
        );
        let err = claim_run_dir(
            dir,
            &HEADER.replace("seed = 0", "seed = 1"),
            &paper,
            POSE_TABLES,
        )
        .unwrap_err();
        assert!(
            err.chain().to_string().contains("seed differs"),
            "{}",
            err.chain()
        );
        assert_eq!(
            std::fs::read_to_string(dir.join("config.toml")).unwrap(),
            stored
        );
    }

    #[test]
    fn a_run_resumes_only_over_the_inputs_it_learned_on_wherever_they_are_read_from() {
        let root = fresh_dir("inputs");
        let out = root.path().join("run");
        let (_, paper) = Preset::load("paper").unwrap();
        let lib = root.path().join("lib.toml");
        claim_run_dir_with_inputs(&out, HEADER, &paper, WALK_TABLES, &[input(&lib, b"one")])
            .unwrap();
        let stored = std::fs::read_to_string(out.join("config.toml")).unwrap();
        assert!(
            stored.contains(&format!("poses_sha256 = {:?}", sha256_hex(b"one"))),
            "{stored}"
        );
        // The same content read from another spelling of the path, or another file.
        let respelled = root.path().join(".").join("lib.toml");
        claim_run_dir_with_inputs(
            &out,
            HEADER,
            &paper,
            WALK_TABLES,
            &[input(&respelled, b"one")],
        )
        .unwrap();
        let moved = root.path().join("elsewhere.toml");
        claim_run_dir_with_inputs(&out, HEADER, &paper, WALK_TABLES, &[input(&moved, b"one")])
            .unwrap();
        // Another content is refused, naming the file, and told what differs.
        let before = std::fs::read_to_string(out.join("config.toml")).unwrap();
        let explain = || Some("pose 3 moved".to_owned());
        let edited = RunInput {
            explain: Some(&explain),
            ..input(&lib, b"two")
        };
        let err = claim_run_dir_with_inputs(&out, HEADER, &paper, WALK_TABLES, &[edited])
            .unwrap_err()
            .chain()
            .to_string();
        assert!(
            err.contains("poses differs")
                && err.contains(&lib.display().to_string())
                && err.contains(&sha256_hex(b"two")[..12])
                && err.contains(&sha256_hex(b"one")[..12])
                && err.ends_with("pose 3 moved); give another --out or remove it"),
            "{err}"
        );
        assert_eq!(
            std::fs::read_to_string(out.join("config.toml")).unwrap(),
            before
        );
    }

    #[test]
    fn a_run_that_recorded_its_poses_by_path_only_resumes_from_that_path() {
        let root = fresh_dir("inputs-old");
        let out = root.path().join("run");
        let (_, paper) = Preset::load("paper").unwrap();
        let lib = root.path().join("lib.toml");
        // As written before inputs were hashed: the path alone.
        let old_header = format!("{HEADER}poses = {:?}\n", lib.display().to_string());
        claim_run_dir(&out, &old_header, &paper, WALK_TABLES).unwrap();
        claim_run_dir_with_inputs(&out, HEADER, &paper, WALK_TABLES, &[input(&lib, b"one")])
            .unwrap();
        std::fs::write(
            out.join("config.toml"),
            format!("{old_header}\n{}", paper.to_toml()),
        )
        .unwrap();
        let other = root.path().join("other.toml");
        let err =
            claim_run_dir_with_inputs(&out, HEADER, &paper, WALK_TABLES, &[input(&other, b"one")])
                .unwrap_err()
                .chain()
                .to_string();
        assert!(
            err.contains("poses differs") && err.contains("other.toml"),
            "{err}"
        );
    }

    #[test]
    fn a_run_written_before_a_field_existed_resumes() {
        let root = fresh_dir("claim-old");
        let dir = root.path();
        let (_, paper) = Preset::load("paper").unwrap();
        claim_run_dir(dir, HEADER, &paper, WALK_TABLES).unwrap();
        // As written by a gaitlab without `walk_learning.use_unfound_poses`.
        let stored = std::fs::read_to_string(dir.join("config.toml")).unwrap();
        let older: String = stored
            .lines()
            .filter(|l| !l.starts_with("use_unfound_poses"))
            .map(|l| format!("{l}\n"))
            .collect();
        assert_ne!(older, stored);
        std::fs::write(dir.join("config.toml"), older).unwrap();
        claim_run_dir(dir, HEADER, &paper, WALK_TABLES).unwrap();
    }
}
