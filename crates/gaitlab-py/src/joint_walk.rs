//! `JointWalkEnv`: `NaoJointWalk-v2`, the walk by continuous control, for Python.
//!
//! The environment is the one `gaitlab walk continuous` learns: the preset's
//! `[joint_walk]` settings resolved by `JointWalkSettings::resolved_task` (the
//! teacher's cycle fitted, the training terrains read, everything checked) and
//! `joint_walk_v2` (inside its time limit). Its actions are a box:
//! one that does not fit it (wrong length, NaN, outside [-1, 1]) is refused with
//! the Rust environment's own message as a `ValueError`, never clipped.

use std::sync::Mutex;

use gait_runs::prelude::{
    BoxSpace, Env, EnvError, JointWalkEnv, JointWalkInfo, Step, TimeLimit, TimeLimitInfo,
    joint_walk_v2,
};
use gait_runs::preset::Preset;
use gait_runs::replay::Replay;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::{bad, load_robot};

type Walk = TimeLimit<JointWalkEnv>;
type Stepped = Step<TimeLimitInfo<JointWalkInfo>>;

/// What the Gymnasium spaces are built from: the id, the observation's bounds and
/// the action's.
type BoxSpec<'py> = (
    String,
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<f32>>,
);

/// A step's error as Python's: an action the box refuses is the caller's
/// mistake (`ValueError`), anything else the environment's (`RuntimeError`).
fn env_error(e: EnvError) -> PyErr {
    match e {
        EnvError::ActionShape { .. }
        | EnvError::ActionNotFinite { .. }
        | EnvError::ActionOutsideBox { .. } => PyValueError::new_err(e.to_string()),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

/// The joint walk of the preset `preset` (its `[joint_walk]` table) for `robot`;
/// with `training`, the episodes randomised as `walk continuous` trains them, else
/// the nominal task of its greedy checks.
fn joint_walk(preset: &str, robot: &str, training: bool) -> PyResult<Walk> {
    let (name, preset) = Preset::load(preset).map_err(|e| bad(e.chain()))?;
    let settings = preset
        .table_if::<gait_runs::joint_walk::JointWalkSettings>()
        .map_err(|e| bad(e.chain()))?;
    let Some(settings) = &settings else {
        return Err(bad(format!(
            "preset {name} has no [joint_walk] table: NaoJointWalk-v2 needs one (the preset joint_walk has it)"
        )));
    };
    let robot = load_robot(robot)?;
    let mut task = (settings.resolved_task(&robot, &preset.sim)).map_err(|e| bad(e.chain()))?;
    if !training {
        // As the level's greedy checks: no randomised physics.
        task.randomise = Default::default();
    }
    joint_walk_v2(&robot, preset.sim.clone(), task).map_err(bad)
}

/// The step's information as Gymnasium's `info` dict: the reward terms and what
/// the step measured by ground truth.
fn info_dict<'py>(py: Python<'py>, s: &Stepped, dt_s: f64) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let terms = PyDict::new(py);
    for t in s.reward.terms() {
        terms.set_item(t.name, t.value)?;
    }
    d.set_item("reward_terms", terms)?;
    let i = &s.info.inner;
    let m = &i.motion;
    d.set_item("forward_m", i.forward_m)?;
    d.set_item("forward_m_s", m.forward_m_s)?;
    d.set_item("lateral_m_s", m.lateral_m_s)?;
    d.set_item("torso_height_m", i.torso_height_m)?;
    d.set_item("tilt_deg", m.tilt_rad.to_degrees())?;
    d.set_item("heading_error_deg", m.heading_error_rad.to_degrees())?;
    d.set_item("load_share", m.load)?;
    d.set_item("phase", i.phase)?;
    d.set_item("fell", m.fell)?;
    d.set_item("elapsed_steps", s.info.elapsed_steps)?;
    d.set_item("episode_s", f64::from(s.info.elapsed_steps) * dt_s)?;
    d.set_item("sim_time_s", i.sim_time_s)?;
    if let Some(c) = i.command {
        // The command walker's command in force: [forward m/s, leftward m/s, rad/s].
        d.set_item("command", c.parts())?;
    }
    Ok(d)
}

/// `NaoJointWalk-v2`: `JointWalkEnv(preset="joint_walk", robot="nao", training=True)`.
#[pyclass(name = "JointWalkEnv", module = "gaitlab._native")]
pub struct PyJointWalkEnv {
    // Python objects must be `Sync`; a step has exclusive access (`get_mut`), only
    // the getters lock.
    env: Mutex<Walk>,
    /// The episode so far, recorded after each step when a replay is asked for.
    replay: Option<Replay>,
}

impl PyJointWalkEnv {
    fn with<T>(&self, f: impl FnOnce(&Walk) -> T) -> T {
        f(&self.env.lock().unwrap_or_else(|e| e.into_inner()))
    }

    fn env(&mut self) -> &mut Walk {
        self.env.get_mut().unwrap_or_else(|e| e.into_inner())
    }
}

#[pymethods]
impl PyJointWalkEnv {
    /// The walk of `preset` (a shipped preset's name or a file with a
    /// `[joint_walk]` table) for `robot` (a robot's name or its TOML).
    #[new]
    #[pyo3(signature = (preset = "joint_walk", robot = "nao", training = true))]
    fn new(preset: &str, robot: &str, training: bool) -> PyResult<Self> {
        Ok(Self {
            env: Mutex::new(joint_walk(preset, robot, training)?),
            replay: None,
        })
    }

    /// `(id, observation low, observation high, action low, action high)`: the
    /// Rust environment's versioned id (`NaoJointWalk-v2`) and its two boxes.
    #[getter]
    fn spec<'py>(&self, py: Python<'py>) -> BoxSpec<'py> {
        self.with(|e| {
            let (o, a): (&BoxSpace, &BoxSpace) = (e.observation_space(), e.action_space());
            (
                e.id().to_string(),
                PyArray1::from_slice(py, &o.low),
                PyArray1::from_slice(py, &o.high),
                PyArray1::from_slice(py, &a.low),
                PyArray1::from_slice(py, &a.high),
            )
        })
    }

    /// Control steps of an episode before the time limit truncates it.
    #[getter]
    fn max_episode_steps(&self) -> u32 {
        self.with(|e| e.max_episode_steps())
    }

    /// Starts an episode; a seed re-seeds the environment's random stream.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let env = self.env();
        let obs = py.detach(|| env.reset(seed)).map_err(env_error)?;
        if self.replay.is_some() {
            let world = self.env().inner().world();
            let mut r = Replay::new("gymnasium NaoJointWalk-v2", world);
            r.record(world, 0.0);
            self.replay = Some(r);
        }
        Ok((PyArray1::from_vec(py, obs), PyDict::new(py)))
    }

    /// One control step with `action` (float32, one value in [-1, 1] per
    /// motorised leg joint): `(observation, reward, terminated, truncated, info)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f32>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let action = action.as_array().to_vec();
        let env = self.env();
        let mut s = py.detach(|| env.step(action)).map_err(env_error)?;
        let dt_s = self.env().inner().config().control_dt_s;
        let info = info_dict(py, &s, dt_s)?;
        if let Some(r) = &mut self.replay {
            let env = self.env.get_mut().unwrap_or_else(|e| e.into_inner());
            r.record(env.inner().world(), f64::from(s.info.elapsed_steps) * dt_s);
        }
        let obs = std::mem::take(&mut s.observation);
        Ok((
            PyArray1::from_vec(py, obs),
            f64::from(s.reward.total()),
            s.terminated,
            s.truncated,
            info,
        ))
    }

    /// Records each episode from its next reset, for [`html`](Self::html).
    fn record_replay(&mut self) {
        if self.replay.is_none() {
            let world = self.env().inner().world();
            self.replay = Some(Replay::new("gymnasium NaoJointWalk-v2", world));
        }
    }

    /// The episode recorded so far as gaitlab's 3D replay page; `None` unless
    /// recording.
    fn html(&self) -> Option<String> {
        self.replay.as_ref().map(Replay::to_html)
    }
}
