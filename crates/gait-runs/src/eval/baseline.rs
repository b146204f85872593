//! The ZMP preview-control baseline as a [`Gait`], and the paper's Table 4.
//!
//! The engine (`gait-walk`) is pure math; this module drives it in the simulator: one
//! engine tick per control tick, its 26 joint targets sent to the servos, and (when
//! its stabiliser is on) the inertial unit and the FSRs fed back in the engine's
//! frames.

use gait_robot::RobotModel;
use gait_sim::{Sensors, SimConfig, World};
use gait_walk::{FootPressure, Measured, WalkCommand, WalkEngine, WalkSettings};
use serde::{Deserialize, Serialize};

use crate::eval::replay::Replay;
use crate::eval::trials::{EvalReport, Gait, TrialConfig, TrialResult, evaluate_recorded};
use crate::runner::error::{Result, ResultExt, RunError};

pub mod load;

/// Sonar distance at which a walk by velocity ends at its next step, metres: one
/// step and the end double support (about 1 s, 0.16 m at `quick`'s pace) then
/// leave the chest about 0.2 m from the obstacle, the sonars' shortest range.
pub const STOP_AT_OBSTACLE_M: f64 = 0.4;

/// The walking modes of Table 4 (the paper's comparison: NAOqi's two walks).
pub const MODES: [&str; 2] = ["normal", "fast"];

/// Every walking mode: Table 4's, then the closed-loop walks by velocity
/// ([`WalkSettings::preset`] documents each).
pub const ALL_MODES: [&str; 7] = ["normal", "fast", "steady", "quick", "brisk", "side", "turn"];

/// The modes that walk a forward course, which a reproduction's robustness table
/// runs: Table 4's and the closed-loop `steady` and `quick`.
pub const COURSE_MODES: [&str; 4] = ["normal", "fast", "steady", "quick"];

/// A baseline gait by name: a mode of [`ALL_MODES`] or a settings file
/// (`FILE.toml`, [`settings_from_toml`]), for trials of `seconds`.
pub fn gait_named(name: &str, robot: &RobotModel, seconds: f64) -> Result<BaselineGait> {
    if !name.ends_with(".toml") {
        if !ALL_MODES.contains(&name) {
            return Err(RunError::UnknownMode {
                mode: name.to_owned(),
            });
        }
        return BaselineGait::preset(name, robot, seconds);
    }
    let path = std::path::Path::new(name);
    let text = std::fs::read_to_string(path)
        .map_err(|e| RunError::invalid(name, "(unreadable)", e.to_string()))?;
    let settings = settings_from_toml(&text, robot)
        .map_err(|e| RunError::invalid(name, "(invalid walk settings)", e))?;
    BaselineGait::for_seconds(name, settings, robot, seconds)
}

pub use crate::eval::paper::{PaperRow, table_4 as paper_row};

/// The walking engine as a gait: a fresh engine each trial, walking straight ahead
/// for `distance_m`.
#[derive(Debug, Clone)]
pub struct BaselineGait {
    mode: String,
    settings: WalkSettings,
    robot: RobotModel,
    walk: WalkCommand,
    engine: Option<WalkEngine>,
}

impl BaselineGait {
    /// A baseline walk with these settings that walks `distance_m` straight ahead
    /// (metres) and then stands.
    pub fn new(
        mode: &str,
        settings: WalkSettings,
        robot: &RobotModel,
        distance_m: f64,
    ) -> Result<BaselineGait> {
        // Build once here so that bad settings fail before any trial.
        WalkEngine::new(settings.clone(), robot)
            .with_context(|| format!("walk settings {mode}"))?;
        Ok(BaselineGait {
            mode: mode.to_owned(),
            settings,
            robot: robot.clone(),
            walk: WalkCommand::Distance(distance_m),
            engine: None,
        })
    }

    /// A baseline walk with these settings for trials of `seconds`: a walk by
    /// velocity (the settings' `velocity`) planned a little longer than the trial, or
    /// a straight walk of `seconds` times its planned speed.
    pub fn for_seconds(
        mode: &str,
        settings: WalkSettings,
        robot: &RobotModel,
        seconds: f64,
    ) -> Result<BaselineGait> {
        let velocity = settings.velocity;
        let plan_s = seconds + settings.start_double_support_s + settings.end_double_support_s;
        let period = settings.step_period_s;
        let mut gait = BaselineGait::new(mode, settings, robot, 0.0)?;
        gait.walk = match velocity {
            // One step more than the trial, so that the plan never ends before it.
            Some(v) => WalkCommand::Velocity(v, plan_s + period),
            None => WalkCommand::Distance(seconds * gait.settings.expected_speed()),
        };
        Ok(gait)
    }

    /// The preset mode (`normal`, `fast`) on the robot's walking body (its file's
    /// `[walk]`), walking far enough for `seconds` of trial: the plan never ends before
    /// the trial does.
    pub fn preset(mode: &str, robot: &RobotModel, seconds: f64) -> Result<BaselineGait> {
        let settings = WalkSettings::preset(mode).ok_or_else(|| RunError::UnknownMode {
            mode: mode.to_owned(),
        })?;
        let settings = settings.with_body(walk_body(robot)?);
        if settings.velocity.is_some() {
            return BaselineGait::for_seconds(mode, settings, robot, seconds);
        }
        let distance = (seconds * settings.expected_speed()).max(settings.step_length_m);
        BaselineGait::new(mode, settings, robot, distance)
    }

    /// The engine settings.
    pub fn settings(&self) -> &WalkSettings {
        &self.settings
    }
}

/// The robot file's `[walk]` section, which the engine's walks need.
pub fn walk_body(robot: &RobotModel) -> Result<&gait_robot::WalkBody> {
    robot.walk.as_ref().ok_or_else(|| {
        RunError::invalid(
            format!("{}: walk", robot.toml_path.display()),
            "(missing)",
            "the walking engine needs the robot's [walk] section (foot_separation_m, \
             torso_height_m, com_offset_x_m, com_offset_z_m, zmp_offset_x_m)",
        )
    })
}

/// Walk settings from a TOML file on the robot's walking body: the file's fields
/// over [`WalkSettings::normal`] with the robot's `[walk]` (a field the file leaves
/// out takes the robot's `normal` value).
pub fn settings_from_toml(text: &str, robot: &RobotModel) -> Result<WalkSettings, String> {
    // First as written, for the parser's own message (line, field, value).
    toml::from_str::<WalkSettings>(text).map_err(|e| e.to_string())?;
    let file: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
    let mut base = WalkSettings::normal();
    if let Some(body) = &robot.walk {
        base = base.with_body(body);
    }
    let mut merged = toml::Table::try_from(&base).map_err(|e| e.to_string())?;
    for (key, value) in file {
        merged.insert(key, value);
    }
    merged
        .try_into()
        .map_err(|e: toml::de::Error| e.to_string())
}

/// The stabiliser's inputs from the robot's sensors, in the engine's frames: the
/// per-foot ZMP of eq. 1-2 (`[across, right +; along, front +]` from the FSR centre)
/// back to the ankle frame `[x forward, y left]`.
pub fn measured_from(sensors: &Sensors, robot: &RobotModel) -> Measured {
    let feet = [0, 1].map(|k| {
        sensors.zmp[k].map(|[across, along]| {
            let c = robot.fsr[k].centre();
            FootPressure {
                cop: [c[0] + along, c[1] - across],
                force_n: sensors.fsr[k].total(),
            }
        })
    });
    Measured {
        torso_angle_x: sensors.imu.angle_x,
        torso_angle_y: sensors.imu.angle_y,
        feet,
        yaw: sensors.imu.yaw,
        gyro: sensors.imu.gyro,
        joints: Some(sensors.joints),
    }
}

impl Gait for BaselineGait {
    fn name(&self) -> String {
        format!("baseline:{}", self.mode)
    }

    fn control_dt_s(&self) -> f64 {
        self.settings.dt_s
    }

    fn start(&mut self, world: &mut World) -> Result<()> {
        let mut engine = WalkEngine::new(self.settings.clone(), &self.robot)?;
        engine.command(self.walk)?;
        world.set_targets_clamped(&self.robot.stand_init);
        self.engine = Some(engine);
        Ok(())
    }

    fn tick(&mut self, world: &mut World, sensors: &Sensors) -> Result<()> {
        let engine = self.engine.as_mut().ok_or(RunError::Internal {
            what: "tick before start",
        })?;
        let measured = self
            .settings
            .needs_measured()
            .then(|| measured_from(sensors, &self.robot));
        // A walk by velocity stops before an obstacle its sonars see (the wall of
        // the trials); NAOqi's walk stops before obstacles too. Straight walks
        // (`normal`, `fast`) walk their plan as before.
        if self.settings.velocity.is_some() && sensors.sonar.iter().any(|d| *d < STOP_AT_OBSTACLE_M)
        {
            engine.stop();
        }
        let out = engine.tick(measured.as_ref());
        world.set_targets_clamped(&out.joints);
        Ok(())
    }
}

/// One mode of our Table 4, beside the paper's row: its summary, its settings and
/// every trial.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BaselineRow {
    /// What `summary.json` holds of the mode.
    pub summary: ModeSummary,
    /// The engine settings of the mode.
    pub settings: WalkSettings,
    /// Every trial.
    pub report: EvalReport,
}

/// Runs the trials of one mode and makes its Table 4 row, with trial 0 recorded.
pub fn table_row(
    mode: &str,
    robot: &RobotModel,
    sim: &SimConfig,
    config: &TrialConfig,
    progress: &mut dyn FnMut(&TrialResult),
) -> Result<(BaselineRow, Replay)> {
    let paper = paper_row(mode).ok_or_else(|| RunError::UnknownMode {
        mode: mode.to_owned(),
    })?;
    let mut gait = BaselineGait::preset(mode, robot, config.seconds)?;
    let (report, replay) = evaluate_recorded(&mut gait, robot, sim, config, progress)?;
    let s = &report.summary;
    let row = BaselineRow {
        summary: ModeSummary {
            mode: mode.to_owned(),
            goal_distance_m: config.goal_distance_m,
            time_to_goal_s: s.mean_time_to_goal_s,
            speed_cm_s: s.goal_speed_cm_s,
            sustained_speed_cm_s: s.mean_speed_cm_s,
            falls: s.falls,
            trials: s.trials,
            trial_seconds: config.seconds,
            deviations: s.deviations,
            planned_speed_cm_s: 100.0 * gait.settings().expected_speed(),
            cost_of_transport: s.cost_of_transport,
            paper,
        },
        settings: gait.settings().clone(),
        report,
    };
    Ok((row, replay))
}

/// What `summary.json` of a baseline run holds per mode (Table 4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeSummary {
    /// `normal` or `fast`.
    pub mode: String,
    /// The distance of the time measure, metres (absent before it was recorded: 0.08).
    #[serde(default = "paper_goal_m")]
    pub goal_distance_m: f64,
    /// Mean time to cover it, seconds (`time_to_8cm_s` in runs written before).
    #[serde(alias = "time_to_8cm_s")]
    pub time_to_goal_s: Option<f64>,
    /// The goal distance over that time, cm/s.
    pub speed_cm_s: Option<f64>,
    /// Mean speed over the whole trials, cm/s.
    pub sustained_speed_cm_s: f64,
    /// Falls.
    pub falls: usize,
    /// Trials.
    pub trials: usize,
    /// Length of a trial, seconds.
    pub trial_seconds: f64,
    /// Trials whose yaw left the deviation limit.
    pub deviations: usize,
    /// The engine's planned steady speed, cm/s.
    pub planned_speed_cm_s: f64,
    /// The trials' mean cost of transport (absent in runs written before it was
    /// recorded).
    #[serde(default)]
    pub cost_of_transport: Option<f64>,
    /// The paper's row.
    pub paper: PaperRow,
}

fn paper_goal_m() -> f64 {
    0.08
}

/// A `baseline` run: which modes, how many trials, where the wall stands.
pub struct BaselineJob<'a> {
    /// The robot.
    pub robot: &'a RobotModel,
    /// The preset's name.
    pub preset_name: &'a str,
    /// The simulation settings (the wall included).
    pub sim: &'a SimConfig,
    /// The trials (the preset's sensor noise in them).
    pub trials: TrialConfig,
    /// The modes, in order.
    pub modes: Vec<String>,
    /// The run directory.
    pub out: &'a std::path::Path,
}

/// What a baseline run produced.
pub struct BaselineRun {
    /// Table 4, a row per mode.
    pub rows: Vec<BaselineRow>,
    /// The replay page written of each mode's trial 0.
    pub replays: Vec<std::path::PathBuf>,
}

/// Runs `baseline`: each mode's trials, then `summary.json` (Table 4), `trials.json`,
/// `config.json` and a replay of each mode's trial 0 (`replay-MODE.html`).
pub fn run_baseline(
    job: &BaselineJob<'_>,
    progress: &dyn crate::runner::progress::Progress,
) -> Result<BaselineRun> {
    job.trials.validate()?;
    job.sim.validate()?;
    progress.stage(
        "baseline",
        (job.modes.len() * job.trials.trials) as u64,
        "trials",
    );
    let mut rows = Vec::new();
    let mut replays = Vec::new();
    for mode in &job.modes {
        let (row, replay) = table_row(mode, job.robot, job.sim, &job.trials, &mut |_| {
            progress.inc(1)
        })?;
        let page = job.out.join(format!("replay-{mode}.html"));
        crate::runner::rundir::write_atomic(&page, replay.to_html().as_bytes())?;
        replays.push(page);
        rows.push(row);
    }
    progress.finish();
    let summary: Vec<&ModeSummary> = rows.iter().map(|r| &r.summary).collect();
    let settings: std::collections::BTreeMap<&str, &WalkSettings> = rows
        .iter()
        .map(|r| (r.summary.mode.as_str(), &r.settings))
        .collect();
    let record = serde_json::json!({
        "gaitlab": env!("CARGO_PKG_VERSION"),
        "engine": World::engine_version(),
        "robot": job.robot.name,
        "preset": job.preset_name,
        "sim": job.sim,
        "trials": job.trials,
        "walk": settings,
    });
    use crate::runner::rundir::write_json;
    write_json(&job.out.join("config.json"), &record)?;
    write_json(&job.out.join(crate::runner::rundir::SUMMARY_FILE), &summary)?;
    write_json(
        &job.out.join("trials.json"),
        &rows.iter().map(|r| &r.report).collect::<Vec<_>>(),
    )?;
    Ok(BaselineRun { rows, replays })
}
