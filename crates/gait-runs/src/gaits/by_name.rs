//! The gaits `eval` and `view` run, by name: `baseline:normal`, `baseline:fast`,
//! `baseline:FILE.toml` (walk settings from a file), `poses:FILE:1,3,4,7` (a cyclic
//! sequence of poses from a pose library), `walker:DIR` (a learned walker), `pose:DIR`
//! (a learned pose, held), `cycle:FILE` (a walker's extracted cycle, open-loop),
//! `activity:DIR` (a learned activity: a walk backward, a side step, a turn).

use std::path::{Path, PathBuf};

use gait_robot::RobotModel;
use gait_sim::SimConfig;
use gait_tasks::PoseLibrary;

use crate::eval::baseline::BaselineGait;
pub use crate::eval::pose_sequence::PoseSequence;
use crate::eval::trials::Gait;
use crate::runner::error::{Result, ResultExt, RunError, io, parse};
use crate::runner::level::Level;
use crate::runner::preset::Preset;

/// The wall of a gait that does not name its own, metres: inside the sonars' 0.2-0.8 m
/// range at the start and beyond a 5 s walk of the baseline.
pub const DEFAULT_WALL_DISTANCE_M: f64 = 0.8;

/// What trials of a gait run on.
pub struct GaitSetup {
    /// The preset's simulation settings with the wall asked for (or the gait's own,
    /// [`Gait::wall_distance_m`]).
    pub sim: SimConfig,
    /// The gait, built.
    pub gait: Box<dyn Gait>,
}

/// How a gait is set up for trials.
#[derive(Debug, Clone)]
pub struct GaitOptions {
    /// Simulated seconds a trial lasts (a baseline plans a walk that long).
    pub seconds: f64,
    /// Seconds each pose of a `poses:` gait is held.
    pub action_time_s: f64,
    /// The wall's distance, metres; None: the gait's own, else the default.
    pub wall_distance_m: Option<f64>,
    /// The command a command walker holds (`--command VX,VY,WZ`: m/s forward, m/s
    /// to the left, rad/s turning left); refused for any other gait. None: the
    /// walker's own.
    pub command: Option<[f64; 3]>,
    /// The activity a command walker does (`--activity NAME`): its command (unless
    /// `command` gives one) and its trials' goal ([`crate::levels::command_walker::MOVES`]);
    /// refused for any other gait. None: the walker's own walk.
    pub activity: Option<gait_tasks::Activity>,
}

/// Parses `text`, builds its gait for `robot` and the simulation it runs in. The
/// errors name the flag: `--action-time`, `--wall-distance`.
pub fn set_up_gait(
    text: &str,
    robot: &RobotModel,
    preset: &Preset,
    options: &GaitOptions,
) -> Result<GaitSetup> {
    let spec = GaitSpec::parse(text)?;
    let action_time = options.action_time_s;
    // A trial runs whole ticks of a gait; a tick longer than the trial would run on
    // past `--seconds` (an action time of 1e9 s would never end).
    if let Err(rule) = gait_tasks::check_action_time(action_time) {
        return Err(RunError::argument("--action-time", action_time, rule));
    }
    if matches!(spec, GaitSpec::Poses { .. }) {
        preset.sim.steps_per(action_time, "--action-time")?;
    }
    let gait = match (options.command, options.activity, &spec) {
        (None, None, _) => build(&spec, text, robot, options.seconds, action_time)?,
        (command, Some(activity), GaitSpec::Walker(dir))
            if crate::levels::joint_walker::joint_walker_dir(dir).is_some() =>
        {
            let goal = crate::levels::command_walker::move_goal(activity)?;
            let (own, _) = crate::levels::command_walker::move_of(activity).expect("a move");
            let walker = crate::levels::joint_walker::JointWalkerGait::load(dir, robot)?;
            Box::new(walker.with_activity(goal, command.unwrap_or(own))?)
        }
        (Some(command), None, GaitSpec::Walker(dir))
            if crate::levels::joint_walker::joint_walker_dir(dir).is_some() =>
        {
            let walker = crate::levels::joint_walker::JointWalkerGait::load(dir, robot)?;
            Box::new(walker.with_command(command)?)
        }
        (None, Some(activity), _) => {
            return Err(RunError::argument(
                "--activity",
                activity.name(),
                format!(
                    "{text} is no command walker: --activity measures walker:DIR of `gaitlab walk continuous` with [joint_walk.task.commands] (a DQN activity is activity:DIR)"
                ),
            ));
        }
        (Some(command), _, _) => {
            return Err(RunError::argument(
                "--command",
                format!("{command:?}"),
                format!(
                    "{text} follows no command: give a command walker, walker:DIR of `gaitlab walk continuous` with [joint_walk.task.commands]"
                ),
            ));
        }
    };
    let (wall_distance_m, source) = match (options.wall_distance_m, gait.wall_distance_m()) {
        (Some(d), _) => (d, "--wall-distance".to_owned()),
        (None, Some(d)) => (d, format!("the wall {text} was trained with")),
        (None, None) => (DEFAULT_WALL_DISTANCE_M, "the default wall".to_owned()),
    };
    let sim = SimConfig {
        wall_distance_m,
        ..preset.sim.clone()
    };
    sim.validate().context(source)?;
    Ok(GaitSetup { sim, gait })
}

/// A parsed GAIT name.
#[derive(Debug, Clone, PartialEq)]
pub enum GaitSpec {
    /// The ZMP walking engine: a preset mode, or settings read from a TOML file.
    Baseline(String),
    /// A fixed cyclic sequence of poses (ids) from a pose library.
    Poses {
        /// The pose library.
        library: PathBuf,
        /// Pose ids, in order.
        ids: Vec<u8>,
    },
    /// A learned level-2 walker (a directory `gaitlab walk learn` wrote, `at-T/`).
    Walker(PathBuf),
    /// A learned level-1 pose, held (a directory `gaitlab poses learn` wrote,
    /// `pose-NN/`).
    Pose(PathBuf),
    /// A walker's extracted cycle, open-loop (a `cycle.json` of `gaitlab walk cycle`).
    Cycle(PathBuf),
    /// A learned activity (a directory `gaitlab activity learn` wrote).
    Activity(PathBuf),
}

impl GaitSpec {
    /// Parses `kind:rest`; errors list the forms that exist.
    pub fn parse(text: &str) -> Result<GaitSpec> {
        const FORMS: &str = "baseline:normal, baseline:fast, baseline:FILE.toml, poses:FILE:1,3,4,7, walker:DIR, pose:DIR, cycle:FILE, activity:DIR";
        // The refusals name the argument and quote it: `gait "walk:x": ...`.
        let refused = |rule: String| RunError::argument("gait", format!("{text:?}"), rule);
        let (kind, rest) = text
            .split_once(':')
            .ok_or_else(|| refused(format!("expected one of {FORMS}")))?;
        match kind {
            "baseline"
                if crate::eval::baseline::ALL_MODES.contains(&rest) || rest.ends_with(".toml") =>
            {
                Ok(GaitSpec::Baseline(rest.to_owned()))
            }
            "baseline" => Err(refused(format!(
                "baseline modes are {}, or a FILE.toml of walk settings",
                crate::eval::baseline::ALL_MODES.join(", ")
            ))),
            "poses" => {
                let (file, list) = rest
                    .rsplit_once(':')
                    .ok_or_else(|| refused("expected poses:FILE:ID,ID,...".to_owned()))?;
                let ids = list
                    .split(',')
                    .map(|s| {
                        s.trim()
                            .parse::<u8>()
                            .map_err(|e| refused(format!("pose id {s:?} is not a number: {e}")))
                    })
                    .collect::<Result<Vec<u8>>>()?;
                if file.is_empty() {
                    return Err(refused("no pose library file".to_owned()));
                }
                Ok(GaitSpec::Poses {
                    library: PathBuf::from(file),
                    ids,
                })
            }
            "walker" if !rest.is_empty() => Ok(GaitSpec::Walker(PathBuf::from(rest))),
            "pose" if !rest.is_empty() => Ok(GaitSpec::Pose(PathBuf::from(rest))),
            "cycle" if !rest.is_empty() => Ok(GaitSpec::Cycle(PathBuf::from(rest))),
            "activity" if !rest.is_empty() => Ok(GaitSpec::Activity(PathBuf::from(rest))),
            "walker" => Err(refused(
                "give the walker's directory, walker:DIR".to_owned(),
            )),
            _ => Err(refused(format!(
                "unknown kind {kind:?}; expected one of {FORMS}"
            ))),
        }
    }
}

/// Builds the gait a spec names, for trials of `seconds`; `action_time` is the hold of
/// each pose of a `poses:` gait.
pub fn build(
    spec: &GaitSpec,
    text: &str,
    robot: &RobotModel,
    seconds: f64,
    action_time: f64,
) -> Result<Box<dyn Gait>> {
    match spec {
        GaitSpec::Baseline(mode) if mode.ends_with(".toml") => {
            let path = Path::new(mode);
            let body = std::fs::read_to_string(path).map_err(io("reading walk settings", path))?;
            let settings = crate::eval::baseline::settings_from_toml(&body, robot)
                .map_err(parse("invalid walk settings", path))?;
            Ok(Box::new(BaselineGait::for_seconds(
                mode, settings, robot, seconds,
            )?))
        }
        GaitSpec::Baseline(mode) => Ok(Box::new(BaselineGait::preset(mode, robot, seconds)?)),
        GaitSpec::Walker(dir) if crate::levels::joint_walker::joint_walker_dir(dir).is_some() => {
            <crate::levels::joint_walk::JointWalkLevel as Level>::gait(dir, robot)
        }
        GaitSpec::Walker(dir) => <crate::levels::walk::WalkLevel as Level>::gait(dir, robot),
        GaitSpec::Pose(dir) => <crate::levels::poses::PoseLevel as Level>::gait(dir, robot),
        GaitSpec::Cycle(file) => crate::gaits::cycle::Cycle::load(file, robot)?.gait(text, robot),
        GaitSpec::Activity(dir) => Ok(Box::new(crate::levels::activity::load_activity(
            dir, robot,
        )?)),
        GaitSpec::Poses { library, ids } => {
            let lib = PoseLibrary::load(library, robot)?;
            let poses = ids
                .iter()
                .map(|id| {
                    let pose = lib.pose.iter().find(|p| p.id == *id).ok_or_else(|| {
                        let have: Vec<u8> = lib.pose.iter().map(|p| p.id).collect();
                        RunError::argument(
                            "gait",
                            format!("{text:?}"),
                            format!(
                                "pose {id} is not in {} (it has {have:?})",
                                library.display()
                            ),
                        )
                    })?;
                    Ok(pose.targets(robot)?)
                })
                .collect::<Result<Vec<_>>>()?;
            Ok(Box::new(PoseSequence::new(
                text.to_owned(),
                poses,
                action_time,
            )))
        }
    }
}
