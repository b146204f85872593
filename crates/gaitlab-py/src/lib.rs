//! `gaitlab._native`: gaitlab's environments for Python.
//!
//! The environments run here, in Rust; this layer only converts. Each step
//! runs with the GIL released, observations go to numpy without a copy (a
//! `Vec` handed over as the array's buffer), and `VecEnv` steps N
//! environments in parallel on rayon's threads. The walk by continuous
//! control, whose actions are a box, is its own class (`joint_walk.rs`). The
//! Gymnasium classes that wrap these are in `python/gaitlab/envs.py`.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use gait_runs::fall::{FallChoice, given_fall_module};
use gait_runs::goto::{GotoEnv, GotoInfo, goto_env};
use gait_runs::prelude::{
    Activity, BoxSpace, Discrete, Env, Mlp, Network, PoseEnv, PoseInfo, PoseLibrary, PoseTarget,
    RobotModel, Step, Tape, WalkEnv, WalkInfo, World, check_action_time, load_mlp,
};
use gait_runs::preset::Preset;
use gait_runs::replay::Replay;
use gait_runs::walk_run::walk_library;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

mod joint_walk;

/// A configuration error (bad preset, robot, pose, library): `ValueError`.
fn bad(what: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(what.to_string())
}

/// One of gaitlab's environments.
///
/// Python objects must be `Sync`; a learned fall detector is `Send` only, so
/// each environment sits in a mutex. Python's borrow rules already give a
/// step exclusive access (`get_mut`, no locking); only the read-only
/// getters lock.
enum Task {
    Pose(Box<PoseEnv>),
    Walk(Box<WalkEnv>),
    Goto(Box<GotoEnv>),
}

/// The typed information of a step.
enum Info {
    Pose(PoseInfo),
    Walk(WalkInfo),
    Goto(GotoInfo),
}

impl Info {
    /// Simulated seconds since the episode's reset.
    fn sim_time_s(&self) -> f64 {
        match self {
            Info::Pose(i) => i.sim_time_s,
            Info::Walk(i) => i.sim_time_s,
            Info::Goto(i) => i.time_s,
        }
    }
}

/// A step's results, gathered without the GIL.
struct Stepped {
    observation: Vec<f32>,
    reward: f32,
    terms: Vec<(&'static str, f32)>,
    terminated: bool,
    truncated: bool,
    info: Option<Info>,
    mask: Vec<bool>,
}

fn stepped<E: Env<Space = Discrete>>(
    env: &mut E,
    action: usize,
    info: fn(E::Info) -> Info,
) -> Result<Stepped, String> {
    let step = env.step(action).map_err(|e| e.to_string())?;
    Ok(gathered(env, step, info))
}

fn gathered<E: Env<Space = Discrete>>(
    env: &E,
    step: Step<E::Info>,
    info: fn(E::Info) -> Info,
) -> Stepped {
    Stepped {
        observation: step.observation,
        reward: step.reward.total(),
        terms: step
            .reward
            .terms()
            .iter()
            .map(|t| (t.name, t.value))
            .collect(),
        terminated: step.terminated,
        truncated: step.truncated,
        info: Some(info(step.info)),
        mask: env.action_mask().as_slice().to_vec(),
    }
}

impl Task {
    fn env(&self) -> &dyn EnvView {
        match self {
            Task::Pose(e) => e.as_ref(),
            Task::Walk(e) => e.as_ref(),
            Task::Goto(e) => e.as_ref(),
        }
    }

    fn world(&self) -> &World {
        match self {
            Task::Pose(e) => e.world(),
            Task::Walk(e) => e.world(),
            Task::Goto(e) => e.world(),
        }
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f32>, String> {
        match self {
            Task::Pose(e) => e.reset(seed),
            Task::Walk(e) => e.reset(seed),
            Task::Goto(e) => e.reset(seed),
        }
        .map_err(|e| e.to_string())
    }

    fn step(&mut self, action: usize) -> Result<Stepped, String> {
        match self {
            Task::Pose(e) => stepped(e.as_mut(), action, Info::Pose),
            Task::Walk(e) => stepped(e.as_mut(), action, Info::Walk),
            Task::Goto(e) => stepped(e.as_mut(), action, Info::Goto),
        }
    }

    /// [`step`](Self::step), recording into `replay` as it goes: a level-3 step runs
    /// an activity for a second or more, which the replay shows frame by frame.
    fn step_recorded(&mut self, action: usize, replay: &mut Replay) -> Result<Stepped, String> {
        match self {
            Task::Goto(e) => {
                let step = e
                    .step_observed(action, &mut |w, t| replay.record(w, t))
                    .map_err(|e| e.to_string())?;
                Ok(gathered(e.as_ref(), step, Info::Goto))
            }
            Task::Pose(_) | Task::Walk(_) => self.step(action),
        }
    }

    /// Where a level-3 task's marker stands in the world and the heading to face
    /// there (None for the other levels).
    fn marker(&self) -> Option<([f64; 2], f64)> {
        match self {
            Task::Goto(e) => Some(e.marker_world()),
            Task::Pose(_) | Task::Walk(_) => None,
        }
    }
}

/// What the bindings read of any environment, object-safe.
trait EnvView {
    fn id(&self) -> String;
    fn space(&self) -> &BoxSpace;
    fn actions(&self) -> usize;
    fn mask(&self) -> Vec<bool>;
}

impl<E: Env<Space = Discrete>> EnvView for E {
    fn id(&self) -> String {
        Env::id(self).to_string()
    }
    fn space(&self) -> &BoxSpace {
        self.observation_space()
    }
    fn actions(&self) -> usize {
        self.action_space().n()
    }
    fn mask(&self) -> Vec<bool> {
        self.action_mask().as_slice().to_vec()
    }
}

/// The preset, the robot, and the fall detection: ground truth unless a
/// built fall module is named and the preset asks for a learned detector.
fn setting(
    preset: &str,
    robot: &str,
    fall_module: Option<&Path>,
) -> PyResult<(Preset, RobotModel, FallChoice)> {
    let (_, preset) = Preset::load(preset).map_err(|e| bad(e.chain()))?;
    let robot = load_robot(robot)?;
    let module = given_fall_module(fall_module, &robot).map_err(|e| bad(e.chain()))?;
    let fall = match module {
        Some(m) => FallChoice::Learned(m, preset.fall.threshold),
        None => FallChoice::GroundTruth,
    };
    Ok((preset, robot, fall))
}

/// The robot `robot`: a robot of the data folder by name (`nao`, `op3`) or a
/// robot TOML's path ([`gait_runs::load_robot`]).
fn load_robot(robot: &str) -> PyResult<RobotModel> {
    gait_runs::load_robot(robot).map_err(|e| bad(e.chain()))
}

/// The pose task of pose `pose`: taken as any Python integer, so that one past the
/// ids is refused by name (a `ValueError` naming the ids), not as an overflow.
fn pose_task(pose: i64, preset: &str, robot: &str, fall_module: Option<&Path>) -> PyResult<Task> {
    let (preset, robot, fall) = setting(preset, robot, fall_module)?;
    let target = u8::try_from(pose)
        .ok()
        .and_then(|id| PoseTarget::for_robot(id, &robot))
        .ok_or_else(|| {
            bad(format!(
                "pose {pose}: there are poses {}",
                PoseTarget::ID_RANGES
            ))
        })?;
    let task = preset.pose_task(&target).clone();
    task.validate(&robot, &preset.sim).map_err(bad)?;
    let world = World::new(&robot, preset.sim.clone()).map_err(bad)?;
    let env = PoseEnv::new(world, target, task, fall.detection()).map_err(bad)?;
    Ok(Task::Pose(Box::new(env)))
}

/// The walk task; with `training`, the one gaitlab's level 2 trains on (the
/// preset's `walk_learning.train_noise`, `train_start_perturbation_deg`,
/// `train_stiffness_spread_pct` and `train_terrains`),
/// else the nominal one of its greedy checks; on `terrain` (a shipped terrain's name
/// or a file) in place of the preset's `[sim] terrain`.
#[allow(clippy::too_many_arguments)]
fn walk_task(
    poses: &Path,
    action_time: Option<f64>,
    training: bool,
    preset: &str,
    robot: &str,
    fall_module: Option<&Path>,
    terrain: Option<&str>,
    activity: Option<&str>,
) -> PyResult<Task> {
    let (mut preset, robot, fall) = setting(preset, robot, fall_module)?;
    if let Some(t) = terrain {
        preset.sim.terrain = gait_runs::data::load_terrain(t).map_err(|e| bad(e.chain()))?;
    }
    if !poses.is_file() {
        return Err(PyFileNotFoundError::new_err(format!(
            "poses {:?}: no such file; give a pose library (poses.toml, as `gaitlab poses learn` writes it)",
            poses.display().to_string()
        )));
    }
    let library = PoseLibrary::load(poses, &robot).map_err(bad)?;
    let (library, _) = walk_library(library, &preset, poses).map_err(|e| bad(e.chain()))?;
    // An activity beyond walking forward is its preset's `[activity.NAME]`.
    let mut task = match activity {
        None => preset.walk.clone(),
        Some(name) => {
            let a = Activity::parse(name).ok_or_else(|| {
                bad(format!(
                    "activity {name:?}: unknown; the activities are {}",
                    Activity::names()
                ))
            })?;
            preset.activity_task(a).map_err(|e| bad(e.chain()))?
        }
    };
    if let Some(t) = action_time {
        if let Err(rule) = check_action_time(t) {
            return Err(bad(format!("action_time {t}: {rule}")));
        }
        task.action_time_s = t;
    }
    let (sim, task) = if training {
        preset
            .walk_learning
            .training(&preset.sim, &task)
            .map_err(bad)?
    } else {
        (preset.sim.clone(), task)
    };
    task.validate(&sim).map_err(bad)?;
    let world = World::new(&robot, sim).map_err(bad)?;
    let env = WalkEnv::new(world, &library, task, fall.detection()).map_err(bad)?;
    Ok(Task::Walk(Box::new(env)))
}

/// Level 3: `goto` over the activities learned in the folders of `activities`
/// (`DIR/NAME/`, as `gaitlab task learn goto --activities DIR` reads them), the
/// preset's `[goto]`; with `training`, episodes start perturbed as the task's
/// learning does (`goto.train_start_perturbation_deg`).
fn goto_task(
    activities: &Path,
    training: bool,
    preset: &str,
    robot: &str,
    fall_module: Option<&Path>,
) -> PyResult<Task> {
    let (preset, robot, fall) = setting(preset, robot, fall_module)?;
    let goto: gait_runs::goto::GotoConfig = preset.table().map_err(|e| bad(e.chain()))?;
    let perturb = if training {
        goto.train_start_perturbation_deg
    } else {
        0.0
    };
    let env = goto_env(
        &robot,
        &preset.sim,
        &goto,
        activities,
        fall.detection(),
        perturb,
    )
    .map_err(|e| bad(e.chain()))?;
    Ok(Task::Goto(Box::new(env)))
}

/// The step's information as Gymnasium's `info` dict: the environment's
/// readings, the reward terms and the action mask.
fn info_dict<'py>(py: Python<'py>, s: &Stepped) -> PyResult<Bound<'py, PyDict>> {
    let d = mask_dict(py, &s.mask)?;
    let terms = PyDict::new(py);
    for (name, value) in &s.terms {
        terms.set_item(*name, *value)?;
    }
    d.set_item("reward_terms", terms)?;
    match &s.info {
        Some(Info::Pose(i)) => {
            d.set_item("zmp_left_cm", i.zmp_cm[0])?;
            d.set_item("zmp_right_cm", i.zmp_cm[1])?;
            d.set_item("in_region", i.in_region)?;
            d.set_item("load_share", i.reading.load)?;
            d.set_item("foot_cm", i.reading.foot_cm)?;
            d.set_item("sim_time_s", i.sim_time_s)?;
            d.set_item("truth_fell", i.truth_fell)?;
        }
        Some(Info::Walk(i)) => {
            d.set_item("distance_m", i.distance_m)?;
            d.set_item("truth_distance_m", i.truth_distance_m)?;
            d.set_item("yaw_deg", i.yaw_deg)?;
            d.set_item("turned_deg", i.turned_deg)?;
            d.set_item("drift_m", i.drift_m)?;
            d.set_item("torso_height_m", i.torso_height_m)?;
            d.set_item("load_share", i.load)?;
            d.set_item("strokes", i.strokes)?;
            d.set_item("sim_time_s", i.sim_time_s)?;
            d.set_item("truth_fell", i.truth_fell)?;
            d.set_item("covered_at_s", i.covered_at_s)?;
        }
        Some(Info::Goto(i)) => {
            d.set_item("activity", i.activity.name())?;
            d.set_item("distance_m", i.distance_m)?;
            d.set_item("heading_error_deg", i.heading_error_deg)?;
            d.set_item("truth_distance_m", i.truth_distance_m)?;
            d.set_item("truth_heading_error_deg", i.truth_heading_error_deg)?;
            d.set_item("sim_time_s", i.time_s)?;
            d.set_item("fell", i.fell)?;
            d.set_item("reached", i.reached)?;
        }
        None => {}
    }
    Ok(d)
}

fn mask_dict<'py>(py: Python<'py>, mask: &[bool]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("action_mask", PyArray1::from_slice(py, mask))?;
    Ok(d)
}

/// An environment's id, observation bounds and number of actions.
type Spec<'py> = (
    String,
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<f32>>,
    usize,
);

fn spec<'py>(py: Python<'py>, task: &Task) -> Spec<'py> {
    let env = task.env();
    let space = env.space();
    (
        env.id(),
        PyArray1::from_slice(py, &space.low),
        PyArray1::from_slice(py, &space.high),
        env.actions(),
    )
}

/// One environment: `Env.pose(...)`, `Env.walk(...)` or `Env.goto(...)`.
#[pyclass(name = "Env", module = "gaitlab._native")]
struct PyEnv {
    task: Mutex<Task>,
    /// The episode so far, recorded after each step when a replay is asked for.
    replay: Option<Replay>,
}

impl PyEnv {
    fn new(task: Task) -> Self {
        Self {
            task: Mutex::new(task),
            replay: None,
        }
    }

    /// An empty recording of the environment's world as it is now.
    fn fresh_replay(&mut self) -> Replay {
        let task = self.task();
        Replay::new(&format!("gymnasium {}", task.env().id()), task.world())
    }

    /// Starts a recording of the current episode (after a reset), from its
    /// first frame.
    fn restart_replay(&mut self) {
        if self.replay.is_some() {
            let mut r = self.fresh_replay();
            if let Some((at, heading)) = self.task().marker() {
                r.set_marker(at, heading);
            }
            r.record(self.task().world(), 0.0);
            self.replay = Some(r);
        }
    }

    fn with<T>(&self, f: impl FnOnce(&Task) -> T) -> T {
        f(&self.task.lock().unwrap_or_else(|e| e.into_inner()))
    }

    fn task(&mut self) -> &mut Task {
        self.task.get_mut().unwrap_or_else(|e| e.into_inner())
    }
}

#[pymethods]
impl PyEnv {
    /// Level 1: learn pose `pose` (1-20) of the preset's task.
    #[staticmethod]
    #[pyo3(signature = (pose, preset = "paper", robot = "nao", fall_module = None))]
    fn pose(pose: i64, preset: &str, robot: &str, fall_module: Option<PathBuf>) -> PyResult<Self> {
        pose_task(pose, preset, robot, fall_module.as_deref()).map(Self::new)
    }

    /// Level 2: walk with the poses of the library `poses` (a `poses.toml`); with
    /// `activity` (`turn_left`, ...), that activity of the preset instead.
    #[staticmethod]
    #[pyo3(signature = (poses, action_time = None, training = true, preset = "tuned", robot = "nao", fall_module = None, terrain = None, activity = None))]
    // The Python keyword arguments, one each.
    #[allow(clippy::too_many_arguments)]
    fn walk(
        poses: PathBuf,
        action_time: Option<f64>,
        training: bool,
        preset: &str,
        robot: &str,
        fall_module: Option<PathBuf>,
        terrain: Option<&str>,
        activity: Option<&str>,
    ) -> PyResult<Self> {
        walk_task(
            &poses,
            action_time,
            training,
            preset,
            robot,
            fall_module.as_deref(),
            terrain,
            activity,
        )
        .map(Self::new)
    }

    /// Level 3: `goto` with the activities learned in the folders of `activities`.
    #[staticmethod]
    #[pyo3(signature = (activities, training = true, preset = "gait", robot = "nao", fall_module = None))]
    fn goto(
        activities: PathBuf,
        training: bool,
        preset: &str,
        robot: &str,
        fall_module: Option<PathBuf>,
    ) -> PyResult<Self> {
        goto_task(&activities, training, preset, robot, fall_module.as_deref()).map(Self::new)
    }

    /// What the Gymnasium spaces are built from: `(id, low, high,
    /// n_actions)`, the Rust environment's versioned id (`NaoPose1-v1`), its
    /// observation bounds and its number of actions.
    #[getter]
    fn spec<'py>(&self, py: Python<'py>) -> Spec<'py> {
        self.with(|t| spec(py, t))
    }

    /// The actions allowed now.
    fn action_mask<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_vec(py, self.with(|t| t.env().mask()))
    }

    /// Starts an episode; a seed re-seeds the environment's random stream.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let task = self.task();
        let obs = py
            .detach(|| task.reset(seed))
            .map_err(PyRuntimeError::new_err)?;
        let info = mask_dict(py, &task.env().mask())?;
        self.restart_replay();
        Ok((PyArray1::from_vec(py, obs), info))
    }

    /// One control step: `(observation, reward, terminated, truncated, info)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: i64,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let task = self.task();
        let n = task.env().actions();
        let action = usize::try_from(action)
            .ok()
            .filter(|a| *a < n)
            .ok_or_else(|| bad(format!("action {action}: the actions are 0 to {}", n - 1)))?;
        let replay = &mut self.replay;
        let task = self.task.get_mut().unwrap_or_else(|e| e.into_inner());
        let mut s = py
            .detach(|| match replay.as_mut() {
                Some(r) => task.step_recorded(action, r),
                None => task.step(action),
            })
            .map_err(PyRuntimeError::new_err)?;
        let info = info_dict(py, &s)?;
        if let (Some(r), Some(i)) = (&mut self.replay, &s.info) {
            let task = self.task.get_mut().unwrap_or_else(|e| e.into_inner());
            r.record(task.world(), i.sim_time_s());
        }
        let obs = std::mem::take(&mut s.observation);
        Ok((
            PyArray1::from_vec(py, obs),
            f64::from(s.reward),
            s.terminated,
            s.truncated,
            info,
        ))
    }

    /// Records each episode from its next reset, for [`html`](Self::html).
    fn record_replay(&mut self) {
        if self.replay.is_none() {
            self.replay = Some(self.fresh_replay());
        }
    }

    /// The episode recorded so far as gaitlab's 3D replay page (one
    /// self-contained HTML file); `None` unless recording.
    fn html(&self) -> Option<String> {
        self.replay.as_ref().map(Replay::to_html)
    }

    /// Frames recorded in the current episode.
    #[getter]
    fn replay_frames(&self) -> usize {
        self.replay.as_ref().map_or(0, |r| r.frames.len())
    }

    /// Steps `actions` in turn inside Rust, without returning to Python
    /// between them, until they run out or the episode ends; returns the
    /// summed reward and the steps taken. An open-loop rollout, and the
    /// measure of what a step costs without the Python layer
    /// (`python/bench/step_overhead.py`).
    fn rollout(&mut self, py: Python<'_>, actions: Vec<i64>) -> PyResult<(f64, usize)> {
        let task = self.task();
        let n = task.env().actions() as i64;
        if let Some(a) = actions.iter().find(|a| !(0..n).contains(a)) {
            return Err(bad(format!("action {a}: the actions are 0 to {}", n - 1)));
        }
        py.detach(|| -> Result<(f64, usize), String> {
            let mut total = 0.0f64;
            for (i, &a) in actions.iter().enumerate() {
                let s = task.step(a as usize)?;
                total += f64::from(s.reward);
                if s.terminated || s.truncated {
                    return Ok((total, i + 1));
                }
            }
            Ok((total, actions.len()))
        })
        .map_err(PyRuntimeError::new_err)
    }
}

/// N environments of one kind stepped in parallel, with Gymnasium's
/// next-step autoreset: an environment that ended on one step is reset on
/// the next, whose action it ignores (reward 0, neither flag set).
#[pyclass(name = "VecEnv", module = "gaitlab._native")]
struct PyVecEnv {
    tasks: Mutex<Vec<Task>>,
    ended: Vec<bool>,
}

impl PyVecEnv {
    fn first<T>(&self, f: impl FnOnce(&Task) -> T) -> T {
        f(&self.tasks.lock().unwrap_or_else(|e| e.into_inner())[0])
    }
}

fn many(n: usize, make: impl Fn() -> PyResult<Task>) -> PyResult<PyVecEnv> {
    if n == 0 || n > 1024 {
        return Err(bad(format!("num_envs {n}: from 1 to 1024")));
    }
    let tasks = (0..n).map(|_| make()).collect::<PyResult<Vec<_>>>()?;
    Ok(PyVecEnv {
        tasks: Mutex::new(tasks),
        ended: vec![false; n],
    })
}

#[pymethods]
impl PyVecEnv {
    /// `num_envs` pose environments (see `Env.pose`).
    #[staticmethod]
    #[pyo3(signature = (num_envs, pose, preset = "paper", robot = "nao", fall_module = None))]
    fn pose(
        num_envs: usize,
        pose: i64,
        preset: &str,
        robot: &str,
        fall_module: Option<PathBuf>,
    ) -> PyResult<Self> {
        many(num_envs, || {
            pose_task(pose, preset, robot, fall_module.as_deref())
        })
    }

    /// `num_envs` walk environments (see `Env.walk`).
    #[staticmethod]
    #[pyo3(signature = (num_envs, poses, action_time = None, training = true, preset = "tuned", robot = "nao", fall_module = None, terrain = None, activity = None))]
    #[allow(clippy::too_many_arguments)]
    fn walk(
        num_envs: usize,
        poses: PathBuf,
        action_time: Option<f64>,
        training: bool,
        preset: &str,
        robot: &str,
        fall_module: Option<PathBuf>,
        terrain: Option<&str>,
        activity: Option<&str>,
    ) -> PyResult<Self> {
        many(num_envs, || {
            walk_task(
                &poses,
                action_time,
                training,
                preset,
                robot,
                fall_module.as_deref(),
                terrain,
                activity,
            )
        })
    }

    /// `num_envs` goto environments (see `Env.goto`).
    #[staticmethod]
    #[pyo3(signature = (num_envs, activities, training = true, preset = "gait", robot = "nao", fall_module = None))]
    fn goto(
        num_envs: usize,
        activities: PathBuf,
        training: bool,
        preset: &str,
        robot: &str,
        fall_module: Option<PathBuf>,
    ) -> PyResult<Self> {
        many(num_envs, || {
            goto_task(&activities, training, preset, robot, fall_module.as_deref())
        })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.ended.len()
    }

    /// `(id, low, high, n_actions)` of each environment (see `Env.spec`).
    #[getter]
    fn spec<'py>(&self, py: Python<'py>) -> Spec<'py> {
        self.first(|t| spec(py, t))
    }

    /// Resets every environment, the i-th with `seed + i` when a seed is given.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray2<f32>>, Bound<'py, PyDict>)> {
        let tasks = self.tasks.get_mut().unwrap_or_else(|e| e.into_inner());
        let obs = py
            .detach(|| {
                tasks
                    .par_iter_mut()
                    .enumerate()
                    .map(|(i, t)| t.reset(seed.map(|s| s.wrapping_add(i as u64))))
                    .collect::<Result<Vec<_>, _>>()
            })
            .map_err(PyRuntimeError::new_err)?;
        let masks: Vec<Vec<bool>> = tasks.iter().map(|t| t.env().mask()).collect();
        self.ended.fill(false);
        let info = PyDict::new(py);
        info.set_item("action_mask", PyArray2::from_vec2(py, &masks).map_err(bad)?)?;
        Ok((PyArray2::from_vec2(py, &obs).map_err(bad)?, info))
    }

    /// Steps every environment with its action: `(observations, rewards,
    /// terminations, truncations, info)`, arrays of `num_envs` rows.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, i64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyDict>,
    )> {
        let actions = actions.as_slice()?;
        let tasks = self.tasks.get_mut().unwrap_or_else(|e| e.into_inner());
        let n_actions = tasks[0].env().actions();
        if actions.len() != tasks.len() {
            return Err(bad(format!(
                "{} actions for {} environments",
                actions.len(),
                tasks.len()
            )));
        }
        if let Some(a) = actions.iter().find(|a| !(0..n_actions as i64).contains(a)) {
            return Err(bad(format!(
                "action {a}: the actions are 0 to {}",
                n_actions - 1
            )));
        }
        let ended = &self.ended;
        let results = py
            .detach(|| {
                tasks
                    .par_iter_mut()
                    .zip(ended.par_iter())
                    .zip(actions.par_iter())
                    .map(|((t, &ended), &a)| {
                        if ended {
                            let observation = t.reset(None)?;
                            Ok(Stepped {
                                observation,
                                reward: 0.0,
                                terms: Vec::new(),
                                terminated: false,
                                truncated: false,
                                info: None,
                                mask: t.env().mask(),
                            })
                        } else {
                            t.step(a as usize)
                        }
                    })
                    .collect::<Result<Vec<_>, String>>()
            })
            .map_err(PyRuntimeError::new_err)?;
        let obs: Vec<Vec<f32>> = results.iter().map(|s| s.observation.clone()).collect();
        let rewards: Vec<f64> = results.iter().map(|s| f64::from(s.reward)).collect();
        let terminated: Vec<bool> = results.iter().map(|s| s.terminated).collect();
        let truncated: Vec<bool> = results.iter().map(|s| s.truncated).collect();
        let masks: Vec<Vec<bool>> = results.iter().map(|s| s.mask.clone()).collect();
        for (e, s) in self.ended.iter_mut().zip(&results) {
            *e = s.terminated || s.truncated;
        }
        let info = PyDict::new(py);
        info.set_item("action_mask", PyArray2::from_vec2(py, &masks).map_err(bad)?)?;
        Ok((
            PyArray2::from_vec2(py, &obs).map_err(bad)?,
            PyArray1::from_vec(py, rewards),
            PyArray1::from_vec(py, terminated),
            PyArray1::from_vec(py, truncated),
            info,
        ))
    }
}

/// A network gaitlab learned (a pose's or a walker's Q-network, the fall
/// module), evaluated by gaitlab's own code: what an exported ONNX model is
/// checked against.
#[pyclass(name = "Network", module = "gaitlab._native")]
struct PyNetwork {
    mlp: Mutex<Mlp>,
    inputs: usize,
}

#[pymethods]
impl PyNetwork {
    /// Loads `path` (`.safetensors` with its `.json` config beside it).
    #[new]
    fn new(path: PathBuf) -> PyResult<Self> {
        let mlp = load_mlp(&path, None).map_err(bad)?;
        Ok(Self {
            inputs: mlp.n_inputs(),
            mlp: Mutex::new(mlp),
        })
    }

    /// The outputs of a batch of inputs (`[N, inputs]`, float32).
    fn predict<'py>(
        &self,
        py: Python<'py>,
        states: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let shape = states.shape();
        if shape.len() != 2 || shape[1] != self.inputs {
            return Err(bad(format!(
                "states of shape {shape:?}: [N, {}] expected",
                self.inputs
            )));
        }
        let batch = shape[0];
        let x = states
            .as_slice()
            .map_err(|_| bad("states must be a contiguous array"))?
            .to_vec();
        let mlp = self.mlp.lock().unwrap_or_else(|e| e.into_inner());
        let mut tape = Tape::new();
        let y = mlp.forward(&x, batch, &mut tape).to_vec();
        let outputs = mlp.n_outputs();
        let rows: Vec<Vec<f32>> = y.chunks(outputs).map(<[f32]>::to_vec).collect();
        PyArray2::from_vec2(py, &rows).map_err(bad)
    }
}

/// The version of gaitlab and the data folder the bindings read.
#[pyfunction]
fn data_dir() -> PathBuf {
    gait_runs::data::data_dir().0
}

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyEnv>()?;
    m.add_class::<PyVecEnv>()?;
    m.add_class::<PyNetwork>()?;
    m.add_class::<joint_walk::PyJointWalkEnv>()?;
    m.add_function(wrap_pyfunction!(data_dir, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
