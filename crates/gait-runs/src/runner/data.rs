//! Where gaitlab's data lives: the robot descriptions (`robots/`), the shipped
//! presets (`presets/`) and terrains (`terrains/`).
//!
//! In this order:
//! 1. the folder named by the `GAITLAB_DATA` environment variable, when set;
//! 2. when it holds a `robots/` or a `presets/` folder, `share/gaitlab` beside the program's own folder, as `make install
//!    PREFIX=DIR` lays it out (`DIR/bin/gaitlab`, `DIR/share/gaitlab`);
//! 3. the source tree the program was built from.
//!
//! So a program built in the tree works from the tree, and an installed one
//! works from any directory after the tree is gone.

use std::path::{Path, PathBuf};

use gait_robot::RobotModel;

use crate::runner::error::{Result, ResultExt, RunError};

/// The environment variable that names a data folder ahead of the others.
pub const DATA_ENV: &str = "GAITLAB_DATA";

/// The robot a command uses when `--robot` is not given.
pub const DEFAULT_ROBOT: &str = "nao";

/// Where a data folder was found, for `gaitlab info`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DataSource {
    /// Named by `GAITLAB_DATA`.
    Env,
    /// `share/gaitlab` beside the installed program.
    Installed,
    /// The source tree of the build.
    SourceTree,
}

impl DataSource {
    /// A few words for `gaitlab info`.
    pub fn describe(&self) -> &'static str {
        match self {
            Self::Env => "named by GAITLAB_DATA",
            Self::Installed => "installed beside the program",
            Self::SourceTree => "the source tree of this build",
        }
    }
}

fn holds_data(dir: &Path) -> bool {
    dir.join("robots").is_dir() || dir.join("presets").is_dir() || dir.join("terrains").is_dir()
}

/// The data folder and where it came from. When no candidate holds data
/// the source tree is returned anyway, so that a missing file is reported
/// with a full path.
pub fn data_dir() -> (PathBuf, DataSource) {
    if let Some(dir) = std::env::var_os(DATA_ENV).filter(|v| !v.is_empty()) {
        return (PathBuf::from(dir), DataSource::Env);
    }
    if let Some(installed) = installed_dir()
        && holds_data(&installed)
    {
        return (installed, DataSource::Installed);
    }
    (source_tree(), DataSource::SourceTree)
}

/// `share/gaitlab` beside the folder of the running program (`bin/`).
fn installed_dir() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?.canonicalize().ok()?;
    Some(exe.parent()?.parent()?.join("share/gaitlab"))
}

fn source_tree() -> PathBuf {
    let tree = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    tree.canonicalize().unwrap_or(tree)
}

/// The folder of the shipped presets.
pub fn presets_dir() -> PathBuf {
    data_dir().0.join("presets")
}

/// The folder of the robot descriptions.
pub fn robots_dir() -> PathBuf {
    data_dir().0.join("robots")
}

/// A robot by name (`nao`: `robots/nao/nao.toml` of the data folder) or by
/// path (anything with a folder or an extension in it, or that exists).
pub fn resolve_robot(name_or_path: impl AsRef<Path>) -> PathBuf {
    let p = name_or_path.as_ref();
    if p.extension().is_some() || p.components().count() > 1 || p.exists() {
        p.to_owned()
    } else {
        robots_dir().join(p).join(p).with_extension("toml")
    }
}

/// Loads a robot by name or path ([`resolve_robot`]), the file named in the error:
/// the one loader of the binary, the Python extension and the runs.
pub fn load_robot(name_or_path: impl AsRef<Path>) -> Result<RobotModel> {
    let path = resolve_robot(name_or_path);
    RobotModel::load(&path)
        .map_err(RunError::from)
        .with_context(|| format!("loading robot {}", path.display()))
}

/// The folder of the shipped terrains.
pub fn terrains_dir() -> PathBuf {
    data_dir().0.join("terrains")
}

/// A terrain by name (`ramp-up-4`, `friction-0.3`: `terrains/NAME.toml` of the data
/// folder) or by path (a `.toml` file, anything with a folder in it, or that exists),
/// read and validated; the error names the file and the field.
pub fn load_terrain(name_or_path: &str) -> crate::Result<gait_sim::Terrain> {
    let p = Path::new(name_or_path);
    let toml = p.extension().is_some_and(|e| e == "toml");
    let path = if toml || p.components().count() > 1 || p.exists() {
        p.to_owned()
    } else {
        terrains_dir().join(format!("{name_or_path}.toml"))
    };
    if !path.is_file() {
        let shipped = shipped_terrains().join(", ");
        return Err(crate::RunError::Argument {
            arg: "--terrain".into(),
            value: name_or_path.to_owned(),
            rule: format!(
                "no terrain file {}; the shipped terrains are {shipped}",
                path.display()
            ),
        });
    }
    let text = std::fs::read_to_string(&path)
        .map_err(crate::runner::error::io("reading terrain", &path))?;
    let terrain: gait_sim::Terrain = toml::from_str(&text).map_err(|e| crate::RunError::Parse {
        what: "invalid terrain file",
        path: path.clone(),
        message: e.to_string(),
    })?;
    terrain.validate().map_err(|e| crate::RunError::Parse {
        what: "invalid terrain file",
        path: path.clone(),
        message: e.to_string(),
    })?;
    Ok(terrain)
}

/// The names of the terrains the data folder holds, sorted.
pub fn shipped_terrains() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(terrains_dir())
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let path = e.path();
            (path.extension()? == "toml").then(|| path.file_stem()?.to_str().map(str::to_owned))?
        })
        .collect();
    names.sort();
    names
}

/// The names of the robots and presets the data folder holds, sorted.
pub fn shipped() -> (Vec<String>, Vec<String>) {
    let names = |dir: PathBuf, want_dir: bool| -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .flatten()
            .filter_map(|e| {
                let path = e.path();
                if want_dir {
                    let name = e.file_name().to_str()?.to_owned();
                    path.join(format!("{name}.toml")).is_file().then_some(name)
                } else {
                    (path.extension()? == "toml")
                        .then(|| path.file_stem()?.to_str().map(str::to_owned))?
                }
            })
            .collect();
        names.sort();
        names
    };
    (names(robots_dir(), true), names(presets_dir(), false))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_robot_is_named_or_given_by_path() {
        assert!(resolve_robot("nao").ends_with("robots/nao/nao.toml"));
        assert_eq!(resolve_robot("my/robot.toml"), Path::new("my/robot.toml"));
        assert_eq!(resolve_robot("robot.toml"), Path::new("robot.toml"));
    }

    #[test]
    fn the_source_tree_holds_the_shipped_robot_and_presets() {
        // Test binaries live in target/, not beside share/gaitlab.
        if std::env::var_os(DATA_ENV).is_none() {
            assert_eq!(data_dir().1, DataSource::SourceTree);
        }
        let (robots, presets) = shipped();
        assert!(robots.contains(&"nao".to_owned()), "{robots:?}");
        for p in ["paper", "tuned", "gait"] {
            assert!(presets.contains(&p.to_owned()), "{presets:?}");
        }
    }

    #[test]
    fn every_shipped_terrain_loads_by_name() {
        let names = shipped_terrains();
        assert!(names.len() >= 13, "{names:?}");
        for name in &names {
            assert_eq!(&load_terrain(name).unwrap().name, name);
        }
    }

    #[test]
    fn a_missing_or_bad_terrain_is_named() {
        let e = load_terrain("moon").unwrap_err().to_string();
        assert!(
            e.contains("--terrain moon") && e.contains("ramp-up-4"),
            "{e}"
        );
        let dir = std::env::temp_dir().join(format!("gaitlab-terrain-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("steep.toml");
        std::fs::write(
            &file,
            "[surface]\nkind = \"ramp\"\nslope_deg = 45.0\nstart_m = 0.3\n",
        )
        .unwrap();
        let e = load_terrain(file.to_str().unwrap())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("steep.toml") && e.contains("slope_deg = 45"),
            "{e}"
        );
        std::fs::write(&file, "[surface]\nkind = \"ramp\"\nslope = 4.0\n").unwrap();
        let e = load_terrain(file.to_str().unwrap())
            .unwrap_err()
            .to_string();
        assert!(e.contains("steep.toml") && e.contains("slope"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
