//! `gaitlab eval GAIT`: trials of any gait, with the paper's measures.
//!
//! GAIT names: `baseline:normal`, `baseline:fast`, `baseline:FILE.toml` (walk
//! settings from a file), `poses:FILE:1,3,4,7` (a cyclic sequence of poses from a
//! pose library), or a learned walker (`walker:DIR`).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use gait_robot::{Joints, RobotModel};
use gait_sim::{SensorNoise, Sensors, World};
use gait_tasks::PoseLibrary;
use gait_walk::WalkSettings;
use gaitlab::baseline::BaselineGait;
use gaitlab::eval::{EvalReport, Gait, TrialConfig, evaluate};
use gaitlab::preset::Preset;
use gaitlab::progress;

/// The gait and trial options `gaitlab eval` and `gaitlab view` share.
#[derive(clap::Args, Debug)]
pub struct GaitArgs {
    /// The gait: baseline:normal, baseline:fast, baseline:FILE.toml, poses:FILE:1,3,4,7,
    /// walker:DIR.
    pub gait: String,
    /// Simulated seconds per trial.
    #[arg(long, default_value_t = 5.0)]
    pub seconds: f64,
    /// Seconds each pose of a `poses:` gait is held (the paper's action time).
    #[arg(long, default_value_t = 0.15)]
    pub action_time: f64,
    /// Root seed of the trials (a replay shows trial 0).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Largest random offset of each joint's target at the start, degrees: without
    /// it (or sensor noise) every trial of a deterministic gait is the same.
    #[arg(long, default_value_t = 2.0)]
    pub perturb_deg: f64,
    /// Distance from the torso to the wall ahead, metres, the sonars' obstacle
    /// (default: for a walker the wall it was trained with, otherwise 0.8).
    #[arg(long)]
    pub wall_distance: Option<f64>,
    /// Preset whose simulation settings to use.
    #[arg(long, default_value = "paper")]
    pub preset: String,
}

/// The wall of a gait that does not name its own, metres: inside the sonars' 0.2-0.8 m
/// range at the start and beyond a 5 s walk of the baseline.
const DEFAULT_WALL_DISTANCE_M: f64 = 0.8;

/// What trials of a gait run on, from [`GaitArgs`].
pub struct GaitSetup {
    /// The robot.
    pub robot: RobotModel,
    /// The preset's simulation settings with the wall of `--wall-distance` (or the
    /// gait's own, [`Gait::wall_distance_m`]).
    pub sim: gait_sim::SimConfig,
    /// The gait, built.
    pub gait: Box<dyn Gait>,
}

impl GaitArgs {
    /// Checks the options, loads the robot and preset, and builds the gait.
    pub fn set_up(&self, robot_path: &Path) -> Result<GaitSetup> {
        let spec = GaitSpec::parse(&self.gait)?;
        if !(self.action_time.is_finite() && self.action_time > 0.0) {
            bail!(
                "--action-time {}: must be a positive number of seconds",
                self.action_time
            );
        }
        let robot = super::load_robot(robot_path)?;
        let (_, preset) = Preset::load(&self.preset)?;
        if matches!(spec, GaitSpec::Poses { .. }) {
            preset.sim.steps_per(self.action_time, "--action-time")?;
        }
        let gait = build(&spec, &self.gait, &robot, self.seconds, self.action_time)?;
        let (wall_distance_m, source) = match (self.wall_distance, gait.wall_distance_m()) {
            (Some(d), _) => (d, "--wall-distance".to_owned()),
            (None, Some(d)) => (d, format!("the wall {} was trained with", self.gait)),
            (None, None) => (DEFAULT_WALL_DISTANCE_M, "the default wall".to_owned()),
        };
        let sim = gait_sim::SimConfig {
            wall_distance_m,
            ..preset.sim
        };
        sim.validate().context(source)?;
        Ok(GaitSetup { robot, sim, gait })
    }

    /// The trial settings: `trials` trials with sensor `noise`.
    pub fn trials(&self, trials: usize, goal_distance_m: f64, noise: SensorNoise) -> TrialConfig {
        TrialConfig {
            trials,
            seconds: self.seconds,
            goal_distance_m,
            seed: self.seed,
            start_perturbation_deg: self.perturb_deg,
            noise,
            ..TrialConfig::default()
        }
    }
}

/// Options of `gaitlab eval`.
#[derive(clap::Args, Debug)]
pub struct EvalArgs {
    #[command(flatten)]
    gait: GaitArgs,
    /// Number of trials.
    #[arg(long, default_value_t = 10)]
    trials: usize,
    /// Distance whose covering time is measured, metres.
    #[arg(long, default_value_t = 0.08)]
    goal: f64,
    /// Print the whole report as JSON.
    #[arg(long)]
    json: bool,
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
}

impl GaitSpec {
    /// Parses `kind:rest`; errors list the forms that exist.
    pub fn parse(text: &str) -> Result<GaitSpec> {
        const FORMS: &str =
            "baseline:normal, baseline:fast, baseline:FILE.toml, poses:FILE:1,3,4,7, walker:DIR";
        let (kind, rest) = text
            .split_once(':')
            .with_context(|| format!("gait {text:?}: expected one of {FORMS}"))?;
        match kind {
            "baseline" if rest == "normal" || rest == "fast" || rest.ends_with(".toml") => {
                Ok(GaitSpec::Baseline(rest.to_owned()))
            }
            "baseline" => bail!(
                "gait {text:?}: baseline modes are normal, fast, or a FILE.toml of walk settings"
            ),
            "poses" => {
                let (file, list) = rest
                    .rsplit_once(':')
                    .with_context(|| format!("gait {text:?}: expected poses:FILE:ID,ID,..."))?;
                let ids = list
                    .split(',')
                    .map(|s| {
                        s.trim().parse::<u8>().with_context(|| {
                            format!("gait {text:?}: pose id {s:?} is not a number")
                        })
                    })
                    .collect::<Result<Vec<u8>>>()?;
                if file.is_empty() {
                    bail!("gait {text:?}: no pose library file");
                }
                Ok(GaitSpec::Poses {
                    library: PathBuf::from(file),
                    ids,
                })
            }
            "walker" if !rest.is_empty() => Ok(GaitSpec::Walker(PathBuf::from(rest))),
            "walker" => bail!("gait {text:?}: give the walker's directory, walker:DIR"),
            _ => bail!("gait {text:?}: unknown kind {kind:?}; expected one of {FORMS}"),
        }
    }
}

/// Holds each pose of a list for one action time, in a cycle.
struct PoseSequence {
    name: String,
    poses: Vec<Joints<f64>>,
    dt_s: f64,
    next: usize,
}

impl Gait for PoseSequence {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn control_dt_s(&self) -> f64 {
        self.dt_s
    }
    fn start(&mut self, _world: &mut World) -> Result<()> {
        self.next = 0;
        Ok(())
    }
    fn tick(&mut self, world: &mut World, _sensors: &Sensors) -> Result<()> {
        world.set_targets_clamped(&self.poses[self.next % self.poses.len()]);
        self.next += 1;
        Ok(())
    }
}

/// Builds the gait a spec names, for trials of `seconds`; `action_time` is the hold of
/// each pose of a `poses:` gait.
fn build(
    spec: &GaitSpec,
    text: &str,
    robot: &RobotModel,
    seconds: f64,
    action_time: f64,
) -> Result<Box<dyn Gait>> {
    match spec {
        GaitSpec::Baseline(mode) if mode.ends_with(".toml") => {
            let body = std::fs::read_to_string(mode)
                .with_context(|| format!("reading walk settings {mode}"))?;
            let settings: WalkSettings =
                toml::from_str(&body).with_context(|| format!("invalid walk settings {mode}"))?;
            let distance = seconds * settings.expected_speed();
            Ok(Box::new(BaselineGait::new(
                mode, settings, robot, distance,
            )?))
        }
        GaitSpec::Baseline(mode) => Ok(Box::new(BaselineGait::preset(mode, robot, seconds)?)),
        GaitSpec::Walker(dir) => Ok(Box::new(gaitlab::walk::WalkerGait::load(dir)?)),
        GaitSpec::Poses { library, ids } => {
            let lib = PoseLibrary::load(library, robot)?;
            let poses = ids
                .iter()
                .map(|id| {
                    let pose = lib.pose.iter().find(|p| p.id == *id).with_context(|| {
                        let have: Vec<u8> = lib.pose.iter().map(|p| p.id).collect();
                        format!(
                            "gait {text:?}: pose {id} is not in {} (it has {have:?})",
                            library.display()
                        )
                    })?;
                    pose.targets().map_err(anyhow::Error::msg)
                })
                .collect::<Result<Vec<_>>>()?;
            Ok(Box::new(PoseSequence {
                name: text.to_owned(),
                poses,
                dt_s: action_time,
                next: 0,
            }))
        }
    }
}

/// Runs `gaitlab eval`.
pub fn run(robot_path: &Path, args: &EvalArgs) -> Result<()> {
    // The trial settings are checked before anything is loaded.
    args.gait
        .trials(args.trials, args.goal, SensorNoise::default())
        .validate()
        .context("--trials/--seconds/--goal/--perturb-deg")?;
    let GaitSetup {
        robot,
        sim,
        mut gait,
    } = args.gait.set_up(robot_path)?;
    // The preset's sensor noise, if any, applies to the trials too.
    let config = args.gait.trials(args.trials, args.goal, sim.noise);
    let bar = progress::bar(config.trials as u64, "eval", "trials", args.json);
    let report = evaluate(gait.as_mut(), &robot, &sim, &config, &mut |_| bar.inc(1))?;
    bar.finish_and_clear();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_report(&report);
    }
    Ok(())
}

fn print_report(r: &EvalReport) {
    let opt = |v: Option<f64>, unit: &str| v.map_or("-".to_owned(), |v| format!("{v:.3} {unit}"));
    let wall = r
        .wall_distance_m
        .map_or(String::new(), |d| format!(", the wall {d:.2} m ahead"));
    println!(
        "{}: {} trials of {} s (ground truth; sonar beside it{wall})",
        r.gait, r.config.trials, r.config.seconds
    );
    println!(
        "  trial  time to {:.0} cm  distance  speed cm/s  fell    max yaw  sonar",
        100.0 * r.config.goal_distance_m
    );
    for t in &r.rows {
        let fell = t
            .fall_time_s
            .map_or("no".to_owned(), |s| format!("{s:.2} s"));
        println!(
            "  {:5}  {:>12}  {:6.3} m  {:10.2}  {:6}  {:5.1} deg{}  {}",
            t.trial,
            opt(t.time_to_goal_s, "s"),
            t.distance_m,
            t.mean_speed_cm_s,
            fell,
            t.max_yaw_deg,
            if t.left_deviation_limit { "!" } else { " " },
            opt(t.sonar_distance_m, "m"),
        );
    }
    let s = &r.summary;
    println!(
        "  reached {:.0} cm in {}/{} trials: mean {} median {} speed {}; mean speed {:.2} cm/s over {:.3} m; falls {}, deviations {}",
        100.0 * r.config.goal_distance_m,
        s.reached_goal,
        s.trials,
        opt(s.mean_time_to_goal_s, "s"),
        opt(s.median_time_to_goal_s, "s"),
        opt(s.goal_speed_cm_s, "cm/s"),
        s.mean_speed_cm_s,
        s.mean_distance_m,
        s.falls,
        s.deviations
    );
}
