//! The ZMP preview-control baseline as a [`Gait`], and the paper's Table 4.
//!
//! The engine (`gait-walk`) is pure math; this module drives it in the simulator: one
//! engine tick per control tick, its 26 joint targets sent to the servos, and (when
//! its stabiliser is on) the inertial unit and the FSRs fed back in the engine's
//! frames.

use anyhow::{Context, Result};
use gait_robot::RobotModel;
use gait_sim::{Sensors, SimConfig, World};
use gait_walk::{FootPressure, Measured, WalkCommand, WalkEngine, WalkSettings};
use serde::{Deserialize, Serialize};

use crate::eval::{EvalReport, Gait, TrialConfig, TrialResult, evaluate};

/// The walking modes of Table 4.
pub const MODES: [&str; 2] = ["normal", "fast"];

/// One row of the paper's Table 4 (NAOqi's built-in walk on the real NAO).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PaperRow {
    /// Distance covered, cm.
    pub distance_cm: f64,
    /// Time to cover it, seconds.
    pub time_s: f64,
    /// Speed, cm/s.
    pub speed_cm_s: f64,
    /// Falls in 10 trials of 5 s, where the paper gives them.
    pub falls_in_10: Option<u32>,
}

/// The paper's Table 4 for a mode (`normal`, `fast`).
pub fn paper_row(mode: &str) -> Option<PaperRow> {
    match mode {
        "normal" => Some(PaperRow {
            distance_cm: 8.0,
            time_s: 2.04,
            speed_cm_s: 3.92,
            falls_in_10: None,
        }),
        "fast" => Some(PaperRow {
            distance_cm: 8.0,
            time_s: 1.30,
            speed_cm_s: 6.153,
            falls_in_10: Some(3),
        }),
        _ => None,
    }
}

/// The walking engine as a gait: a fresh engine each trial, walking straight ahead
/// for `distance_m`.
#[derive(Debug, Clone)]
pub struct BaselineGait {
    mode: String,
    settings: WalkSettings,
    robot: RobotModel,
    distance_m: f64,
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
            distance_m,
            engine: None,
        })
    }

    /// The preset mode (`normal`, `fast`), walking far enough for `seconds` of trial:
    /// the plan never ends before the trial does.
    pub fn preset(mode: &str, robot: &RobotModel, seconds: f64) -> Result<BaselineGait> {
        let settings = WalkSettings::preset(mode).with_context(|| {
            format!("unknown baseline mode {mode:?}: the modes are normal, fast")
        })?;
        let distance = (seconds * settings.expected_speed()).max(settings.step_length_m);
        BaselineGait::new(mode, settings, robot, distance)
    }

    /// The engine settings.
    pub fn settings(&self) -> &WalkSettings {
        &self.settings
    }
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
        engine.command(WalkCommand::Distance(self.distance_m))?;
        world.set_targets_clamped(&self.robot.stand_init);
        self.engine = Some(engine);
        Ok(())
    }

    fn tick(&mut self, world: &mut World, sensors: &Sensors) -> Result<()> {
        let engine = self.engine.as_mut().context("tick before start")?;
        let measured = self
            .settings
            .stabilizer
            .enabled
            .then(|| measured_from(sensors, &self.robot));
        let out = engine.tick(measured.as_ref());
        world.set_targets_clamped(&out.joints);
        Ok(())
    }
}

/// One mode of our Table 4, beside the paper's row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaselineRow {
    /// `normal` or `fast`.
    pub mode: String,
    /// Distance of the time measure, cm (8, the paper's).
    pub distance_cm: f64,
    /// Mean time to cover it over the trials that did, seconds.
    pub time_to_8cm_s: Option<f64>,
    /// `distance_cm` over that time, cm/s.
    pub speed_cm_s: Option<f64>,
    /// Mean speed over the whole trials, cm/s.
    pub sustained_speed_cm_s: f64,
    /// Falls in `trials` trials.
    pub falls: usize,
    /// Number of trials.
    pub trials: usize,
    /// Length of each trial, seconds.
    pub trial_seconds: f64,
    /// Trials whose yaw left the deviation limit.
    pub deviations: usize,
    /// The engine's planned steady speed, cm/s.
    pub planned_speed_cm_s: f64,
    /// The paper's row.
    pub paper: PaperRow,
    /// The engine settings of the mode.
    pub settings: WalkSettings,
    /// Every trial.
    pub report: EvalReport,
}

/// Runs the trials of one mode and makes its Table 4 row.
pub fn table_row(
    mode: &str,
    robot: &RobotModel,
    sim: &SimConfig,
    config: &TrialConfig,
    progress: &mut dyn FnMut(&TrialResult),
) -> Result<BaselineRow> {
    let paper = paper_row(mode)
        .with_context(|| format!("unknown baseline mode {mode:?}: the modes are normal, fast"))?;
    let mut gait = BaselineGait::preset(mode, robot, config.seconds)?;
    let report = evaluate(&mut gait, robot, sim, config, progress)?;
    let s = &report.summary;
    Ok(BaselineRow {
        mode: mode.to_owned(),
        distance_cm: 100.0 * config.goal_distance_m,
        time_to_8cm_s: s.mean_time_to_goal_s,
        speed_cm_s: s.goal_speed_cm_s,
        sustained_speed_cm_s: s.mean_speed_cm_s,
        falls: s.falls,
        trials: s.trials,
        trial_seconds: config.seconds,
        deviations: s.deviations,
        planned_speed_cm_s: 100.0 * gait.settings().expected_speed(),
        paper,
        settings: gait.settings().clone(),
        report,
    })
}
