//! Presets: every setting of a run in one TOML file (`presets/paper.toml`,
//! `presets/tuned.toml`), read and validated once.
//!
//! Layering: defaults (the paper's values) < the preset file < a few command-line
//! flags. Unknown tables and fields are errors that name the file, the field and
//! the line.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use gait_learn::dqn::DqnConfig;
use gait_sim::SimConfig;
use gait_tasks::{Activity, PoseTaskConfig, WalkTaskConfig};
use serde::{Deserialize, Serialize};

use gait_sim::SensorNoise;

use crate::runner::error::{Result, ResultExt, RunError, io};

/// How level 1 decides that a pose has been learned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PoseLearning {
    /// The learning algorithm. Default `dqn` (configured by `[dqn]`).
    pub learner: gait_learn::LearnerKind,
    /// Environment steps between greedy checks of the policy (steps). Default 200.
    pub eval_every_steps: u64,
    /// A greedy success counts only if its pose, commanded from StandInit, also
    /// passes the check of `gaitlab poses verify` (its ZMP inside the region and the
    /// robot standing after the hold); otherwise training goes on. Default true: in
    /// double support a foot's ZMP depends on the path to a posture as well as on
    /// the posture, and a pose of the library is commanded directly.
    pub verify_found: bool,
    /// Steps after which a network that has not found its pose is set aside and a
    /// fresh one (its own seed, a new replay and epsilon schedule) takes the next
    /// share of `dqn.total_steps`; 0 = never (the default). The epsilon schedule
    /// then counts the steps of each attempt.
    pub restart_every_steps: u64,
    /// Module calls after which a greedy check's episode is cut, if fewer than
    /// `pose.max_episode_steps` (a greedy check that has not reached the region by
    /// then rarely does later, and checks cost more simulation than training). None
    /// (the default): the training episodes' limit.
    pub greedy_max_steps: Option<u32>,
    /// The poses `poses learn` learns when no `--pose` is given: ids 1-12 (the
    /// paper's) and 13-20 (stepping poses, [`gait_tasks::PoseTarget::stepping`]).
    /// Default the paper's 12.
    pub poses: Vec<u8>,
    /// If above 0, a greedy success counts only if its pose also holds in this many
    /// randomised trials of `poses verify --trials` from StandInit (a step command, a
    /// 5 s hold, servo stiffness within ±10 %, the robust trials' sensor noise): every
    /// one of them (beyond the paper; `gait`: 8). 0 (the default): no such check.
    pub robust_trials: usize,
    /// Poses whose episodes begin from another pose's posture instead of StandInit
    /// (beyond the paper; `activities`: the lifted, turned feet from the lifted feet).
    /// The other pose comes from the same run directory, learned first, or from the
    /// library of `poses learn --start-poses`. Default none.
    pub start_from: Vec<PoseStartFrom>,
}

/// One row of `pose_learning.start_from`: pose `pose` is learned from the posture of
/// pose `from`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseStartFrom {
    /// The pose learned.
    pub pose: u8,
    /// The found pose whose posture its episodes begin from.
    pub from: u8,
}

impl PoseLearning {
    /// The pose whose posture pose `id`'s episodes begin from, if any.
    pub fn start_of(&self, id: u8) -> Option<u8> {
        self.start_from
            .iter()
            .find(|s| s.pose == id)
            .map(|s| s.from)
    }

    /// Checks `start_from`: known ids, no pose from itself or twice, no chains.
    fn validate_starts(&self) -> Result<()> {
        for (k, s) in self.start_from.iter().enumerate() {
            let field = format!("pose_learning.start_from[{k}]");
            for (name, id) in [("pose", s.pose), ("from", s.from)] {
                if gait_tasks::PoseTarget::by_id(id).is_none() {
                    return Err(RunError::invalid(
                        format!("{field}.{name}"),
                        id,
                        format!(
                            "is no pose: poses are {}",
                            gait_tasks::PoseTarget::ID_RANGES
                        ),
                    ));
                }
            }
            if s.pose == s.from {
                return Err(RunError::invalid(
                    format!("{field}.from"),
                    s.from,
                    "is the pose itself: a pose starts from another, found pose",
                ));
            }
            if self.start_from[..k].iter().any(|o| o.pose == s.pose) {
                return Err(RunError::invalid(
                    format!("{field}.pose"),
                    s.pose,
                    "is given twice: a pose starts from one posture",
                ));
            }
            if self.start_of(s.from).is_some() {
                return Err(RunError::invalid(
                    format!("{field}.from"),
                    s.from,
                    "itself starts from another pose: a start pose is learned from StandInit",
                ));
            }
        }
        Ok(())
    }
}

impl Default for PoseLearning {
    fn default() -> Self {
        PoseLearning {
            learner: gait_learn::LearnerKind::Dqn,
            eval_every_steps: 200,
            verify_found: true,
            restart_every_steps: 0,
            greedy_max_steps: None,
            poses: (1..=12).collect(),
            robust_trials: 0,
            start_from: Vec::new(),
        }
    }
}

/// Which detector the levels use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FallDetectorKind {
    /// The learned fall module.
    Learned,
    /// The simulator's ground truth (for comparison).
    GroundTruth,
}

/// Settings of the fall module.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FallConfig {
    /// Detector the levels use. Default `learned`.
    pub detector: FallDetectorKind,
    /// Fallen when the module's output is below this. Default 0.5.
    pub threshold: f32,
    /// Simulated episodes of data collection. Default 160.
    pub episodes: usize,
    /// Length of one collection episode, seconds. Default 3.0.
    pub episode_s: f64,
    /// Time between two samples of an episode, seconds. Default 0.05.
    pub sample_every_s: f64,
    /// Fewest balanced samples to keep (the paper had 790). Default 790.
    pub min_samples: usize,
    /// Training passes over the data. Default 300.
    pub epochs: usize,
    /// Samples per minibatch. Default 32.
    pub batch_size: usize,
    /// Adam learning rate. Default 0.01.
    pub learning_rate: f32,
    /// Every `held_out_every`-th episode is kept out of training for the test. Default 5.
    pub held_out_every: usize,
}

impl Default for FallConfig {
    fn default() -> Self {
        FallConfig {
            detector: FallDetectorKind::Learned,
            threshold: 0.5,
            episodes: 160,
            episode_s: 3.0,
            sample_every_s: 0.05,
            min_samples: 790,
            epochs: 300,
            batch_size: 32,
            learning_rate: 0.01,
            held_out_every: 5,
        }
    }
}

impl FallConfig {
    /// Checks every value once.
    pub fn validate(&self) -> Result<()> {
        if !(self.threshold > 0.0 && self.threshold < 1.0) {
            return Err(RunError::invalid(
                "fall.threshold",
                self.threshold,
                "must be in (0, 1)",
            ));
        }
        if self.episodes < 4 {
            return Err(RunError::invalid(
                "fall.episodes",
                self.episodes,
                "must be at least 4",
            ));
        }
        if !(self.episode_s > 0.2 && self.episode_s <= 60.0) {
            return Err(RunError::invalid(
                "fall.episode_s",
                self.episode_s,
                "must be in (0.2, 60] s",
            ));
        }
        if !(self.sample_every_s > 0.0 && self.sample_every_s < self.episode_s) {
            return Err(RunError::invalid(
                "fall.sample_every_s",
                self.sample_every_s,
                "must be in (0, episode_s)",
            ));
        }
        if self.epochs == 0 {
            return Err(RunError::invalid(
                "fall.epochs",
                self.epochs,
                "must be positive",
            ));
        }
        if self.batch_size == 0 {
            return Err(RunError::invalid(
                "fall.batch_size",
                self.batch_size,
                "must be positive",
            ));
        }
        if self.held_out_every < 2 {
            return Err(RunError::invalid(
                "fall.held_out_every",
                self.held_out_every,
                "must be at least 2",
            ));
        }
        Ok(())
    }
}

/// How level 2 is run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WalkLearning {
    /// The learning algorithm. Default `dqn` (configured by `[walk_dqn]`).
    pub learner: gait_learn::LearnerKind,
    /// The action times of the sweep, seconds. Paper: 0.10, 0.15, 0.20, 0.25.
    pub action_times_s: Vec<f64>,
    /// Environment steps between greedy checks (steps). Default 100.
    pub eval_every_steps: u64,
    /// Also offer the poses level 1 did not find (`found = false` in the library: the
    /// configuration a pose run ended in) as actions. Default false: level 2 acts on
    /// learned poses only.
    pub use_unfound_poses: bool,
    /// The discount of the `progress` shaping (`walk.progress_per_cm`). None (the
    /// default): the learner's `walk_dqn.gamma`, which makes it potential-based. 1: the
    /// undiscounted difference, which also pays the learner about (1 - γ) Φ a step for
    /// standing ahead (see `gait_tasks::WalkTaskConfig::progress_discount`).
    pub progress_discount: Option<f32>,
    /// Training episodes (not the greedy checks, not the trials) start from StandInit
    /// plus a random offset of up to this many degrees on every joint (domain
    /// randomisation, beyond the paper). Default 0.
    pub train_start_perturbation_deg: f64,
    /// Training episodes draw their servos' stiffness within ±this many percent of
    /// `[sim] servo_stiffness_scale` (domain randomisation, beyond the paper; the
    /// robust trials' `--stiffness-pct`). Default 0.
    pub train_stiffness_spread_pct: f64,
    /// Sensor noise of the training episodes, in place of `[sim] noise` (not of the
    /// greedy checks or the trials; beyond the paper). None (the default): the
    /// simulation's, off in both presets.
    pub train_noise: Option<SensorNoise>,
    /// Training episodes walk on one of these terrains (names of `terrains/` or
    /// files), drawn per episode, bumps drawn anew (domain randomisation, beyond the
    /// paper). Empty (the default): `[sim] terrain`.
    pub train_terrains: Vec<String>,
    /// A greedy check that reaches the goal also runs this many episodes from
    /// StandInit perturbed by `train_start_perturbation_deg` (the same starts at every
    /// check), and of the checks that reach the goal the one that reached it from the
    /// most of these is kept, the faster first among equals: a walker chosen for how
    /// surely it walks, not for one lucky run from the exact start. 0 (the default):
    /// the one nominal episode, the fastest success kept.
    #[serde(skip_serializing_if = "is_zero_u32")]
    pub check_perturbed_episodes: u32,
    /// Learned activities (their directories) whose end states training episodes may
    /// start from: each is run from StandInit perturbed by 2° for 0.6-2.4 s (a level-3
    /// task runs one for 1.2 s before the next), and a share
    /// `train_start_from_share` of the training episodes starts from one of those
    /// states, so that an activity learns to begin where another left the robot
    /// (`crate::levels::walk::start_bank`). Empty (the default): every training episode starts
    /// from StandInit.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub train_start_from: Vec<PathBuf>,
    /// The share of training episodes that start from `train_start_from`'s states.
    /// Default 0.5.
    #[serde(skip_serializing_if = "is_half")]
    pub train_start_from_share: f64,
}

fn is_half(v: &f64) -> bool {
    *v == 0.5
}

fn is_zero_u32(v: &u32) -> bool {
    *v == 0
}

impl WalkLearning {
    /// The simulation and walk task that training episodes run: `sim` and `task`
    /// with this table's randomisation (noise, start perturbation, servo spread,
    /// terrains, read here: the error names a terrain that cannot be read).
    /// The greedy checks and the trials run `sim` and `task` as they are.
    pub fn training(
        &self,
        sim: &SimConfig,
        task: &WalkTaskConfig,
    ) -> Result<(SimConfig, WalkTaskConfig)> {
        let terrains = (self.train_terrains.iter())
            .map(|t| crate::runner::data::load_terrain(t).context("walk_learning.train_terrains"))
            .collect::<Result<Vec<_>>>()?;
        Ok((
            SimConfig {
                noise: self.train_noise.unwrap_or(sim.noise),
                ..sim.clone()
            },
            WalkTaskConfig {
                start_perturbation_deg: self.train_start_perturbation_deg,
                stiffness_spread_pct: self.train_stiffness_spread_pct,
                terrains,
                ..task.clone()
            },
        ))
    }
}

impl Default for WalkLearning {
    fn default() -> Self {
        WalkLearning {
            learner: gait_learn::LearnerKind::Dqn,
            action_times_s: vec![0.10, 0.15, 0.20, 0.25],
            eval_every_steps: 100,
            use_unfound_poses: false,
            progress_discount: None,
            train_start_perturbation_deg: 0.0,
            train_stiffness_spread_pct: 0.0,
            train_noise: None,
            train_terrains: Vec::new(),
            check_perturbed_episodes: 0,
            train_start_from: Vec::new(),
            train_start_from_share: 0.5,
        }
    }
}

/// The level-2 DQN of the paper: figure 15 with the 11-150(tanh)-120(tanh)-12(ReLU) net.
pub fn paper_walk_dqn() -> DqnConfig {
    let mut c = DqnConfig::paper();
    c.q_network.hidden_units = vec![150, 120];
    c.q_network.output_activation = gait_learn::nn::Activation::Relu;
    c.total_steps = 4000;
    // Exploration ends halfway through the shorter level-2 run.
    c.epsilon.decay_steps = 2000;
    c
}

/// The robustness table a reproduction adds to its report
/// ([`crate::gaits::robustness`]): the baseline's modes, every walker and every cycle on
/// every terrain and push level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobustnessSettings {
    /// Trials per gait and condition. Default 0: no table.
    pub trials: usize,
    /// Simulated seconds per trial. Default 30.
    pub seconds: f64,
    /// The course whose covering counts, metres. Default 2.
    pub goal_distance_m: f64,
    /// The terrains (names of `terrains/` or files). Default empty: every shipped one.
    pub terrains: Vec<String>,
    /// Push impulses, newton-seconds, each a condition on the flat floor. Default: `[1]`.
    pub pushes_n_s: Vec<f64>,
    /// Largest random offset of each joint's target at a trial's start, degrees.
    /// Default 2.
    pub start_perturbation_deg: f64,
}

impl Default for RobustnessSettings {
    fn default() -> Self {
        RobustnessSettings {
            trials: 0,
            seconds: 30.0,
            goal_distance_m: 2.0,
            terrains: Vec::new(),
            pushes_n_s: vec![1.0],
            start_perturbation_deg: 2.0,
        }
    }
}

/// What a reproduction runs beyond its preset's levels 1 and 2 (the preset's
/// `[reproduce]`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReproduceSettings {
    /// Learn every `[activity.NAME]` of the preset on the reproduction's library, then
    /// the level-3 task `goto` over them. Default false.
    pub activities: bool,
    /// Activities the reproduction does not learn but mirrors from their twins once
    /// those are learned (`turn_right` from `turn_left`, `side_right` from
    /// `side_left`: [`crate::levels::activity::mirror_activity`]). Each and its twin need
    /// their `[activity.NAME]`; a twin is not mirrored itself. Empty (the default):
    /// every activity is learned.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub mirrored: Vec<Activity>,
    /// Learned activities that start before the others of their kind, in this
    /// order: of those the task acts with, or of the rest (the postures and the
    /// gesture), each then in the preset's order. Runs go two at a time on two
    /// cores, so the longest started first keeps the last from running alone. It
    /// changes when each run starts, not what it learns. Empty (the default): the
    /// preset's order.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub first: Vec<Activity>,
}

/// Every setting of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Preset {
    /// The physics world.
    #[serde(default)]
    pub sim: SimConfig,
    /// The level-1 pose task.
    #[serde(default)]
    pub pose: PoseTaskConfig,
    /// The level-1 task of the stepping poses (13-20), if it differs from `pose`:
    /// the file's `[stepping_pose]` laid over `[pose]` field by field. None: `pose`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stepping_pose: Option<PoseTaskConfig>,
    /// The level-1 task of the turning poses (21-23), if it differs from the stepping
    /// poses': the file's `[turning_pose]` laid over the stepping poses' task (or
    /// `[pose]`) field by field. None: the stepping poses' task.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub turning_pose: Option<PoseTaskConfig>,
    /// The level-1 task of the crouch (24), if it differs from the stepping poses':
    /// the file's `[crouch_pose]` laid over the stepping poses' task (or `[pose]`)
    /// field by field. None: the stepping poses' task.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub crouch_pose: Option<PoseTaskConfig>,
    /// The level-1 task of the hello poses (25-27), if it differs from the stepping
    /// poses': the file's `[hello_pose]` laid over the stepping poses' task (or
    /// `[pose]`) field by field. None: the stepping poses' task.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hello_pose: Option<PoseTaskConfig>,
    /// The level-1 task of the side-step poses (29-31), if it differs from the
    /// stepping poses': the file's `[side_pose]` laid over the stepping poses' task (or
    /// `[pose]`) field by field. None: the stepping poses' task.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub side_pose: Option<PoseTaskConfig>,
    /// When a pose counts as learned.
    #[serde(default)]
    pub pose_learning: PoseLearning,
    /// The fall module.
    #[serde(default)]
    pub fall: FallConfig,
    /// The level-1 Q-learning (figure 15 under `paper`).
    #[serde(default)]
    pub dqn: DqnConfig,
    /// The level-2 walk task.
    pub walk: WalkTaskConfig,
    /// The level-2 sweep.
    pub walk_learning: WalkLearning,
    /// The level-2 Q-learning: fields not given take the values of
    /// [`paper_walk_dqn`] (the 11-150-120-12 ReLU-output network).
    pub walk_dqn: DqnConfig,
    /// The robustness table of a reproduction (off unless `trials` is set).
    #[serde(default)]
    pub robustness: RobustnessSettings,
    /// The level-2 activities beyond walking forward, by name (`turn_left`): each the
    /// file's `[activity.NAME]` laid over `[walk]` field by field, its `activity` the
    /// name. `gaitlab activity learn NAME` learns one.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub activity: BTreeMap<String, WalkTaskConfig>,
    /// The level-3 task `goto` (`gaitlab task learn goto`), as the file writes it:
    /// the level reads it ([`Preset::table`], `GotoConfig`).
    #[serde(skip_serializing_if = "Option::is_none")]
    goto: Option<toml::Table>,
    /// What a reproduction adds.
    #[serde(default)]
    pub reproduce: ReproduceSettings,
    /// The walk by continuous control (`gaitlab walk continuous`), if the preset
    /// has one, as the file writes it: the level reads it ([`Preset::table_if`],
    /// `JointWalkSettings`).
    #[serde(skip_serializing_if = "Option::is_none")]
    joint_walk: Option<toml::Table>,
    /// The level tables read whole ([`Preset::with_table_defaults`]), to read an old
    /// run's preset the same way when a resume compares them.
    #[serde(skip)]
    readers: Readers,
    /// The file the preset was read from, named in a level table's error.
    #[serde(skip)]
    origin: Origin,
}

/// The file a preset was read from; two presets are the same wherever they were
/// read from.
#[derive(Debug, Clone, Default)]
struct Origin(Option<PathBuf>);

impl PartialEq for Origin {
    fn eq(&self, _: &Origin) -> bool {
        true
    }
}

/// How a level's table is read whole: with its type's defaults, written back.
type Reader = fn(&mut Preset) -> Result<()>;

/// The readers a preset's level tables were read with; two presets are the same
/// whatever their readers.
#[derive(Clone, Default)]
struct Readers(Vec<Reader>);

impl PartialEq for Readers {
    fn eq(&self, _: &Readers) -> bool {
        true
    }
}

impl std::fmt::Debug for Readers {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} level tables read whole", self.0.len())
    }
}

/// Reads the level's table `T` whole into `preset` ([`Preset::with_table_defaults`]).
fn read_whole<T: LevelTable>(preset: &mut Preset) -> Result<()> {
    if T::OPTIONAL && !preset.has_table::<T>() {
        return Ok(());
    }
    let table: T = preset.table()?;
    preset.set_table(&table);
    Ok(())
}

/// A table of a preset that a level owns (`[goto]`, `[joint_walk]`; the names are
/// [`LEVEL_TABLES`]): the preset keeps it as its file writes it, laid over the preset
/// it extends, and the level reads it with its own type, defaults and checks
/// ([`Preset::table`]). The preset's core so names no level's settings.
pub trait LevelTable: Serialize + serde::de::DeserializeOwned + Default {
    /// Its name in a preset file (`goto`), one of [`LEVEL_TABLES`].
    const NAME: &'static str;
    /// Whether a preset may go without the table (`[joint_walk]`: a run records
    /// none), or has it at its defaults when its file does not write it (`[goto]`).
    const OPTIONAL: bool;
    /// Checks the table as read from `preset` (its budget against the preset's
    /// learner, its task against the physics, ...), naming the offending field.
    fn check(&self, preset: &Preset) -> Result<()>;
}

/// The tables of a preset that levels own and read ([`LevelTable`]).
pub const LEVEL_TABLES: [&str; 2] = ["goto", "joint_walk"];

/// The file as written: `walk_dqn` is merged onto its own defaults, not the
/// level-1 ones.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPreset {
    #[serde(default)]
    sim: SimConfig,
    #[serde(default)]
    pose: PoseTaskConfig,
    #[serde(default)]
    stepping_pose: Option<toml::Table>,
    #[serde(default)]
    turning_pose: Option<toml::Table>,
    #[serde(default)]
    crouch_pose: Option<toml::Table>,
    #[serde(default)]
    hello_pose: Option<toml::Table>,
    #[serde(default)]
    side_pose: Option<toml::Table>,
    #[serde(default)]
    pose_learning: PoseLearning,
    #[serde(default)]
    fall: FallConfig,
    #[serde(default)]
    dqn: DqnConfig,
    #[serde(default)]
    walk: WalkTaskConfig,
    #[serde(default)]
    walk_learning: WalkLearning,
    #[serde(default)]
    walk_dqn: toml::Table,
    #[serde(default)]
    robustness: RobustnessSettings,
    #[serde(default)]
    activity: BTreeMap<String, toml::Table>,
    #[serde(default)]
    goto: Option<toml::Table>,
    #[serde(default)]
    reproduce: ReproduceSettings,
    #[serde(default)]
    joint_walk: Option<toml::Table>,
}

/// Overlays `over` onto `base`, table by table. A table with a `kind` tag (the
/// optimiser) replaces the default whole: the fields of another kind do not apply.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) if !o.contains_key("kind") => {
                merge(b, o)
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// `over` laid field by field onto `base` ([`merge`]) and read as a `T`; a field that
/// does not read is named under `[what]`.
fn laid_over<T: serde::de::DeserializeOwned>(
    base: &impl Serialize,
    over: toml::Table,
    what: &str,
) -> Result<T> {
    let mut table = toml::Table::try_from(base)?;
    merge(&mut table, over);
    toml::Value::Table(table)
        .try_into()
        .context(format!("[{what}]"))
}

/// How deep `extends` may chain (a preset extending one that extends another ...).
const MAX_EXTENDS: usize = 4;

/// The preset file at `path` as a table, with what it `extends` merged under it.
fn preset_table(path: &Path, name: &str, depth: usize) -> Result<toml::Table> {
    if !path.exists() {
        return Err(RunError::PresetNotFound {
            name: name.to_owned(),
            path: path.to_owned(),
            shipped: crate::runner::data::shipped().1.join(", "),
        });
    }
    let text = std::fs::read_to_string(path).map_err(io("reading preset", path))?;
    let mut table: toml::Table = toml::from_str(&text)
        .map_err(RunError::from)
        .with_context(|| format!("invalid preset {}", path.display()))?;
    let Some(base) = table.remove("extends") else {
        return Ok(table);
    };
    let invalid = |value: String, why: &str| {
        RunError::invalid("extends", value, why.to_owned())
            .context(format!("invalid preset {}", path.display()))
    };
    let toml::Value::String(base) = base else {
        return Err(invalid(base.to_string(), "must be a preset's name or path"));
    };
    if depth >= MAX_EXTENDS {
        return Err(invalid(
            format!("{base:?}"),
            "extends too deep (a cycle?): at most 4 presets in a chain",
        ));
    }
    let base_path = if Path::new(&base).extension().is_some() {
        path.parent().unwrap_or(Path::new(".")).join(&base)
    } else {
        resolve(&base)
    };
    let mut merged = preset_table(&base_path, &base, depth + 1)?;
    merge(&mut merged, table);
    Ok(merged)
}

pub use crate::runner::data::presets_dir;

/// A preset by name (`paper`, `tuned`: files in `presets/`) or by path.
pub fn resolve(name_or_path: &str) -> PathBuf {
    let p = Path::new(name_or_path);
    if p.extension().is_some() || p.components().count() > 1 {
        p.to_owned()
    } else {
        presets_dir().join(format!("{name_or_path}.toml"))
    }
}

impl Preset {
    /// The activities of the preset's `[activity.NAME]` tables, in the preset's order
    /// (the tables' names, sorted).
    pub fn activities(&self) -> Vec<Activity> {
        self.activity
            .keys()
            .filter_map(|n| Activity::parse(n))
            .collect()
    }

    /// The task of `activity`: the preset's `[activity.NAME]`, or an error that names
    /// the table and the activities the preset has.
    pub fn activity_task(&self, activity: Activity) -> Result<WalkTaskConfig> {
        self.activity.get(activity.name()).cloned().ok_or_else(|| {
            let have: Vec<&str> = self.activity.keys().map(String::as_str).collect();
            RunError::invalid(
                "activity",
                activity.name(),
                format!(
                    "has no [activity.{}] table in this preset (it has {have:?}; presets/gait.toml has them all)",
                    activity.name()
                ),
            )
        })
    }

    /// Reads and validates a preset by name or path. A preset that says
    /// `extends = "NAME"` (a shipped preset, or a path relative to its own folder) is
    /// that preset with its own tables laid over it, field by field.
    pub fn load(name_or_path: &str) -> Result<(String, Preset)> {
        let path = resolve(name_or_path);
        let table = preset_table(&path, name_or_path, 0)?;
        let mut preset = Preset::from_table(table)
            .with_context(|| format!("invalid preset {}", path.display()))?;
        preset.origin = Origin(Some(path.clone()));
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or(name_or_path)
            .to_owned();
        Ok((name, preset))
    }

    /// Parses and validates preset text (without `extends`).
    pub fn parse(text: &str) -> Result<Preset> {
        Preset::from_table(toml::from_str(text)?)
    }

    fn from_table(table: toml::Table) -> Result<Preset> {
        let raw: RawPreset = toml::Value::Table(table).try_into()?;
        let walk_dqn: DqnConfig = laid_over(&paper_walk_dqn(), raw.walk_dqn, "walk_dqn")?;
        walk_dqn.validate()?;
        let stepping_pose: Option<PoseTaskConfig> = raw
            .stepping_pose
            .map(|over| laid_over(&raw.pose, over, "stepping_pose"))
            .transpose()?;
        let over_stepping = |over: Option<toml::Table>, field: &str| {
            over.map(|over| laid_over(stepping_pose.as_ref().unwrap_or(&raw.pose), over, field))
                .transpose()
        };
        let turning_pose = over_stepping(raw.turning_pose, "turning_pose")?;
        let crouch_pose = over_stepping(raw.crouch_pose, "crouch_pose")?;
        let hello_pose = over_stepping(raw.hello_pose, "hello_pose")?;
        let side_pose = over_stepping(raw.side_pose, "side_pose")?;
        let mut activity = BTreeMap::new();
        for (name, mut over) in raw.activity {
            let field = format!("activity.{name}");
            let Some(kind) = Activity::parse(&name) else {
                return Err(RunError::invalid(
                    field,
                    format!("{name:?}"),
                    format!("is not an activity; they are {}", Activity::names()),
                ));
            };
            over.insert("activity".to_owned(), toml::Value::String(name.clone()));
            let task: WalkTaskConfig = laid_over(&raw.walk, over, &field)?;
            task.validate(&raw.sim)
                .map_err(RunError::from)
                .with_context(|| format!("[{field}]"))?;
            debug_assert_eq!(task.activity, kind);
            activity.insert(name, task);
        }
        let preset = Preset {
            sim: raw.sim,
            pose: raw.pose,
            stepping_pose,
            turning_pose,
            crouch_pose,
            hello_pose,
            side_pose,
            pose_learning: raw.pose_learning,
            fall: raw.fall,
            dqn: raw.dqn,
            walk: raw.walk,
            walk_learning: raw.walk_learning,
            walk_dqn,
            robustness: raw.robustness,
            activity,
            goto: raw.goto,
            reproduce: raw.reproduce,
            joint_walk: raw.joint_walk,
            readers: Readers::default(),
            origin: Origin::default(),
        };
        for (i, a) in preset.reproduce.mirrored.iter().enumerate() {
            let twin = a.mirrored();
            let field = format!("reproduce.mirrored[{i}]");
            let table = |b: Activity| preset.activity.contains_key(b.name());
            let refuse =
                |rule: String| Err(RunError::invalid(&field, format!("{:?}", a.name()), rule));
            if twin == *a {
                return refuse("is its own mirror image; only a left or right turn or side step is mirrored from its twin".to_owned());
            }
            if !table(*a) || !table(twin) {
                return refuse(format!(
                    "needs [activity.{a}] and its twin's [activity.{twin}]"
                ));
            }
            if preset.reproduce.mirrored.contains(&twin) {
                return refuse(format!(
                    "and its twin {twin} are both mirrored: one of them must be learned"
                ));
            }
            if preset.reproduce.mirrored[..i].contains(a) {
                return refuse("appears twice".to_owned());
            }
        }
        for (i, a) in preset.reproduce.first.iter().enumerate() {
            let field = format!("reproduce.first[{i}]");
            let refuse =
                |rule: String| Err(RunError::invalid(&field, format!("{:?}", a.name()), rule));
            if !preset.activity.contains_key(a.name()) {
                return refuse(format!("needs [activity.{a}]"));
            }
            if preset.reproduce.mirrored.contains(a) {
                return refuse(
                    "is mirrored, not learned: it starts when its twin is done".to_owned(),
                );
            }
            if preset.reproduce.first[..i].contains(a) {
                return refuse("appears twice".to_owned());
            }
        }
        let r = &preset.robustness;
        if r.trials > 10_000 {
            return Err(RunError::invalid(
                "robustness.trials",
                r.trials,
                "give 0 to 10000 trials",
            ));
        }
        if let Some(j) =
            (r.pushes_n_s.iter()).find(|j| !(j.is_finite() && (0.0..=50.0).contains(*j)))
        {
            return Err(RunError::invalid(
                "robustness.pushes_n_s",
                j,
                "each impulse in [0, 50] N·s",
            ));
        }
        let (pushes, terrains) = (&r.pushes_n_s, &r.terrains);
        if (1..pushes.len()).any(|k| pushes[..k].contains(&pushes[k]))
            || (1..terrains.len()).any(|k| terrains[..k].contains(&terrains[k]))
        {
            return Err(RunError::invalid(
                "robustness.pushes_n_s/terrains",
                format!("{pushes:?}/{terrains:?}"),
                "name each impulse and terrain once: each is one row of the table",
            ));
        }
        if preset.walk_learning.action_times_s.is_empty() {
            return Err(RunError::invalid(
                "walk_learning.action_times_s",
                "[]",
                "must not be empty",
            ));
        }
        let w = &preset.walk_learning;
        if w.check_perturbed_episodes > 100
            || (w.check_perturbed_episodes > 0 && w.train_start_perturbation_deg <= 0.0)
        {
            return Err(RunError::invalid(
                "walk_learning.check_perturbed_episodes",
                w.check_perturbed_episodes,
                "must be at most 100, and needs walk_learning.train_start_perturbation_deg > 0 \
                 (the perturbation its episodes start from)",
            ));
        }
        if !w.train_start_from.is_empty() && !w.train_terrains.is_empty() {
            // A banked state is of the world it was taken in, and a terrain is
            // compiled into the model.
            return Err(RunError::invalid(
                "walk_learning.train_start_from",
                format!("{:?}", w.train_start_from),
                "cannot be combined with walk_learning.train_terrains",
            ));
        }
        if !(0.0..=1.0).contains(&w.train_start_from_share) {
            return Err(RunError::invalid(
                "walk_learning.train_start_from_share",
                w.train_start_from_share,
                "must be in [0, 1]",
            ));
        }
        if preset.walk_learning.eval_every_steps == 0 {
            return Err(RunError::invalid(
                "walk_learning.eval_every_steps",
                0,
                "must be at least 1",
            ));
        }
        if let Some(d) = preset.walk_learning.progress_discount
            && !(d > 0.0 && d <= 1.0)
        {
            return Err(RunError::invalid(
                "walk_learning.progress_discount",
                d,
                "must be in (0, 1]",
            ));
        }
        let d = preset.walk_learning.train_start_perturbation_deg;
        if !(0.0..=20.0).contains(&d) {
            return Err(RunError::invalid(
                "walk_learning.train_start_perturbation_deg",
                d,
                "must be in [0, 20] degrees",
            ));
        }
        let d = preset.walk_learning.train_stiffness_spread_pct;
        if !(0.0..=50.0).contains(&d) {
            return Err(RunError::invalid(
                "walk_learning.train_stiffness_spread_pct",
                d,
                "must be in [0, 50] %",
            ));
        }
        if let Some((field, v)) = preset
            .walk_learning
            .train_noise
            .and_then(|n| n.invalid_field())
        {
            return Err(RunError::invalid(
                format!("walk_learning.train_noise.{field}"),
                v,
                "must be a non-negative standard deviation",
            ));
        }
        preset.sim.validate()?;
        preset.dqn.validate()?;
        preset.fall.validate()?;
        if preset.pose_learning.greedy_max_steps == Some(0) {
            return Err(RunError::invalid(
                "pose_learning.greedy_max_steps",
                0,
                "must be at least 1",
            ));
        }
        if preset.pose_learning.eval_every_steps == 0 {
            return Err(RunError::invalid(
                "pose_learning.eval_every_steps",
                0,
                "must be at least 1",
            ));
        }
        preset.pose_learning.validate_starts()?;
        for (field, kind) in [
            ("pose_learning.learner", preset.pose_learning.learner),
            ("walk_learning.learner", preset.walk_learning.learner),
        ] {
            if kind != gait_learn::LearnerKind::Dqn {
                return Err(RunError::invalid(
                    field,
                    kind.name(),
                    "learns box actions: the poses', activities' and goto's actions are \
                     discrete, learned by dqn",
                ));
            }
        }
        Ok(preset)
    }

    /// The learner of level 1 (the poses) with its table (`[dqn]`).
    pub fn pose_learner(&self) -> gait_learn::LearnerConfig {
        gait_learn::LearnerConfig::Dqn(self.dqn.clone())
    }

    /// The learner of the discrete walks, activities and goto with its table
    /// (`[walk_dqn]`).
    pub fn walk_learner(&self) -> gait_learn::LearnerConfig {
        gait_learn::LearnerConfig::Dqn(self.walk_dqn.clone())
    }

    /// Checks the learners of levels 1 and 2 with their budgets (`[dqn]`,
    /// `[walk_dqn]`). A preset is checked so when it is read; a run checks it again,
    /// before it writes anything, for a budget a flag set. A level that owns its table
    /// checks its own learner ([`LevelTable::check`]).
    pub fn validate_learners(&self) -> Result<()> {
        self.pose_learner().validate().context("[dqn]")?;
        self.walk_learner().validate().context("[walk_dqn]")?;
        Ok(())
    }

    /// The raw table a level owns, by name.
    fn level_table(&self, name: &str) -> Option<&toml::Table> {
        match name {
            "goto" => self.goto.as_ref(),
            "joint_walk" => self.joint_walk.as_ref(),
            _ => panic!("[{name}] is not a level's table; they are {LEVEL_TABLES:?}"),
        }
    }

    /// Whether the preset has the level's table `T` (`[joint_walk]`: a walk by
    /// continuous control).
    pub fn has_table<T: LevelTable>(&self) -> bool {
        self.level_table(T::NAME).is_some()
    }

    /// The level's table `T`: the preset's, its missing fields (all of them without
    /// the table) at `T`'s defaults, checked ([`LevelTable::check`]).
    pub fn table<T: LevelTable>(&self) -> Result<T> {
        Ok(self.table_if()?.unwrap_or_default())
    }

    /// The level's table `T` if the preset has it ([`Preset::table`]), None if not.
    pub fn table_if<T: LevelTable>(&self) -> Result<Option<T>> {
        let Some(raw) = self.level_table(T::NAME).cloned() else {
            return Ok(None);
        };
        let read = || -> Result<T> {
            let table: T = toml::Value::Table(raw)
                .try_into()
                .map_err(RunError::from)
                .with_context(|| format!("[{}]", T::NAME))?;
            table.check(self)?;
            Ok(table)
        };
        match (read(), &self.origin.0) {
            (Err(e), Some(path)) => Err(e.context(format!("invalid preset {}", path.display()))),
            (read, _) => read.map(Some),
        }
    }

    /// This preset with the level's table `T` read and written back whole, every
    /// field at its value or `T`'s default: what a run of that level records in its
    /// `config.toml`, as the other tables are recorded. A resume reads the old run's
    /// preset the same way ([`Preset::read_tables_as`]), so a field added to `T`
    /// since does not block it and a changed value does.
    pub fn with_table_defaults<T: LevelTable>(&self) -> Result<Preset> {
        let mut preset = self.clone();
        read_whole::<T>(&mut preset)?;
        preset.readers.0.push(read_whole::<T>);
        Ok(preset)
    }

    /// Reads this (an old run's) preset's level tables whole as `like`'s were
    /// ([`Preset::with_table_defaults`]).
    pub fn read_tables_as(&mut self, like: &Preset) -> Result<()> {
        for read in &like.readers.0 {
            read(self)?;
        }
        Ok(())
    }

    /// Sets the level's table `T` (a flag's override), written whole.
    pub fn set_table<T: LevelTable>(&mut self, table: &T) {
        let raw = Some(toml::Table::try_from(table).expect("a level's table serialises"));
        match T::NAME {
            "goto" => self.goto = raw,
            "joint_walk" => self.joint_walk = raw,
            name => panic!("[{name}] is not a level's table; they are {LEVEL_TABLES:?}"),
        }
    }

    /// The level-1 task settings of `target`: `turning_pose` for a turning pose,
    /// `crouch_pose` for the crouches, `hello_pose` for a hello pose and `side_pose`
    /// for a side-step pose where the preset has them, `stepping_pose` for a stepping
    /// (turning, crouch, hello, side-step) pose where it has one, `pose` otherwise.
    pub fn pose_task(&self, target: &gait_tasks::PoseTarget) -> &PoseTaskConfig {
        let own = if target.is_crouch() {
            self.crouch_pose.as_ref()
        } else if target.is_hello() {
            self.hello_pose.as_ref()
        } else if target.is_side() {
            self.side_pose.as_ref()
        } else {
            None
        };
        if let Some(own) = own {
            return own;
        }
        match (&self.turning_pose, &self.stepping_pose, target.step) {
            (Some(turning), _, Some(_)) if target.is_turning() => turning,
            (_, Some(stepping), Some(_)) => stepping,
            _ => &self.pose,
        }
    }

    /// The merged configuration as TOML, for run directories.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a preset always serialises")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gait_tasks::DistanceFrom;
    use gait_tasks::activity::{SIDE_LEFT, STAND_UP, TURN_LEFT, TURN_RIGHT, WALK_BACKWARD};

    #[test]
    fn shipped_presets_load() {
        for name in [
            "paper",
            "tuned",
            "gait",
            "activities",
            "joint_walk",
            "command_walk",
        ] {
            let (n, p) = Preset::load(name).unwrap();
            assert_eq!(n, name);
            assert!(p.dqn.total_steps > 0);
            assert_eq!(p.joint_walk.is_some(), name.ends_with("_walk"));
        }
        let (_, paper) = Preset::load("paper").unwrap();
        assert_eq!(paper.dqn.buffer_capacity, 60);
        assert_eq!(paper.dqn.batch_size, 30);
        assert_eq!(paper.pose.step_deg, 1.0);
        assert_eq!(paper.walk_dqn.q_network.hidden_units, vec![150, 120]);
        assert_eq!(
            paper.walk_learning.action_times_s,
            vec![0.10, 0.15, 0.20, 0.25]
        );
    }

    #[test]
    fn an_activity_is_its_table_laid_over_the_walk() {
        let (_, gait) = Preset::load("gait").unwrap();
        let names: Vec<&str> = gait.activity.keys().map(String::as_str).collect();
        assert_eq!(
            names,
            [
                "side_left",
                "side_right",
                "turn_left",
                "turn_right",
                "walk_backward",
                "walk_forward"
            ]
        );
        let turn = gait.activity_task(TURN_LEFT).unwrap();
        assert_eq!(turn.activity, TURN_LEFT);
        assert_eq!((turn.goal_turn_deg, turn.drift_limit_m), (90.0, 0.10));
        assert_eq!(turn.max_episode_s, Some(15.0));
        // What the table does not say is the walk's.
        let walk = WalkTaskConfig {
            activity: TURN_LEFT,
            goal_turn_deg: 90.0,
            drift_limit_m: 0.10,
            progress_per_deg: 1.0,
            max_episode_s: Some(15.0),
            action_time_s: 0.15,
            odometry: gait_sim::StancePoint::Pressure,
            ..gait.walk.clone()
        };
        assert_eq!(turn, walk);
        assert_eq!(gait.walk.odometry, gait_sim::StancePoint::Ankle);
        let back = gait.activity_task(WALK_BACKWARD).unwrap();
        assert_eq!(back.goal_distance_m, 1.0);
        assert_eq!(back.distance_from, DistanceFrom::Odometry);
        // A walk keeps to its line: 10° of bearing at its distance.
        assert_eq!(back.off_course_limit_m, Some(0.18));
        assert_eq!(turn.off_course_limit_m, None);
        // A preset without the table says so, and what it has.
        let (_, tuned) = Preset::load("tuned").unwrap();
        let err = tuned.activity_task(SIDE_LEFT).unwrap_err().to_string();
        assert!(
            err.contains("[activity.side_left]") && err.contains("[]"),
            "{err}"
        );
        // Its round trip through a run's config.toml keeps it.
        let again = Preset::parse(&gait.to_toml()).unwrap();
        assert_eq!(again.activity, gait.activity);
        // `activities` is `gait` whose reproduction learns them and the task.
        let (_, activities) = Preset::load("activities").unwrap();
        assert!(activities.reproduce.activities && !gait.reproduce.activities);
        // Standing up starts first of the postures; the right turn is the left one's
        // mirror image.
        assert_eq!(activities.reproduce.first, [STAND_UP]);
        assert_eq!(activities.reproduce.mirrored, [TURN_RIGHT]);
        // It has `gait`'s activities and sitting down, standing up and the hello
        // gesture beside them.
        for (name, task) in &gait.activity {
            assert_eq!(activities.activity.get(name), Some(task), "{name}");
        }
        let extra: Vec<&str> = activities
            .activity
            .keys()
            .filter(|k| !gait.activity.contains_key(*k))
            .map(String::as_str)
            .collect();
        assert_eq!(extra, ["hello", "sit_down", "stand_up"]);
        assert_eq!(activities.activity["stand_up"].start_pose, Some(24));
        assert_eq!(activities.goto, gait.goto);
        // The crouch adds the squat, the hello poses the right arm at 10° a call.
        let crouch = activities.pose_task(&gait_tasks::PoseTarget::crouch());
        assert_eq!(crouch.squat_max_deg, Some(70.0));
        let hello = activities.pose_task(&gait_tasks::PoseTarget::hello(26).unwrap());
        assert!(hello.squat_max_deg.is_none() && hello.extra_joints.len() == 4);
        assert!(hello.extra_joints.iter().all(|e| e.step_deg == Some(10.0)));
        // Its turning poses add the hip yaw to the stepping poses' joints; the
        // stepping and the paper's poses learn as in `gait`.
        let turning = activities.pose_task(&gait_tasks::PoseTarget::turning(21).unwrap());
        let stepping = activities.pose_task(&gait_tasks::PoseTarget::stepping(13).unwrap());
        assert_eq!(stepping, gait.stepping_pose.as_ref().unwrap());
        assert_eq!(turning.extra_joints.len(), stepping.extra_joints.len() + 1);
        assert_eq!(turning.extra_joints.last().unwrap().joint, "left.hip_yaw");
        assert_eq!(
            (turning.step_deg, turning.lean_max_deg),
            (stepping.step_deg, stepping.lean_max_deg)
        );
        // Its side-step poses add each leg's rolls to the stepping poses' joints.
        let side = activities.pose_task(&gait_tasks::PoseTarget::side(30).unwrap());
        assert_eq!(side.extra_joints.len(), stepping.extra_joints.len() + 4);
        assert_eq!(side.extra_joints[..6], stepping.extra_joints[..]);
        assert_eq!(side.extra_joints[6].joint, "left.hip_roll");
        let paper_pose = gait_tasks::PoseTarget::paper(1).unwrap();
        assert_eq!(activities.pose_task(&paper_pose), &gait.pose);
        assert!(gait.turning_pose.is_none());
    }

    #[test]
    fn gait_extends_tuned_field_by_field() {
        let (_, tuned) = Preset::load("tuned").unwrap();
        let (_, gait) = Preset::load("gait").unwrap();
        // Its own fields,
        let stepping = gait.stepping_pose.as_ref().unwrap();
        assert_eq!(stepping.step_deg, 2.0);
        assert_eq!(stepping.progress_per_cm, tuned.pose.progress_per_cm);
        assert_eq!(gait.pose, tuned.pose);
        let one_foot = gait_tasks::PoseTarget::stepping(13).unwrap();
        assert_eq!(gait.pose_task(&one_foot), stepping);
        assert_eq!(
            gait.pose_task(&gait_tasks::PoseTarget::paper(1).unwrap()),
            &gait.pose
        );
        assert_eq!(gait.pose_learning.poses, (1..=20).collect::<Vec<u8>>());
        assert_eq!(gait.walk.distance_from, DistanceFrom::Odometry);
        // and tuned's where it says nothing, inside a table it also writes.
        assert_eq!(gait.walk.goal_hold_s, tuned.walk.goal_hold_s);
        assert_eq!(gait.dqn.optimizer, tuned.dqn.optimizer);
        assert_ne!(gait.dqn.total_steps, tuned.dqn.total_steps);
    }

    #[test]
    fn extends_is_checked() {
        let dir = std::env::temp_dir().join(format!("gaitlab-extends-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let write = |name: &str, text: &str| {
            let f = dir.join(name);
            std::fs::write(&f, text).unwrap();
            f.to_str().unwrap().to_owned()
        };
        let a = write("a.toml", "extends = \"b.toml\"\n");
        write("b.toml", "extends = \"a.toml\"\n");
        let err = Preset::load(&a).unwrap_err().chain().to_string();
        assert!(err.contains("extends") && err.contains("cycle"), "{err}");
        let bad = write("c.toml", "extends = 3\n");
        let err = Preset::load(&bad).unwrap_err().chain().to_string();
        assert!(
            err.contains("extends = 3") && err.contains("c.toml"),
            "{err}"
        );
        let missing = write("d.toml", "extends = \"nowhere.toml\"\n");
        let err = Preset::load(&missing).unwrap_err().chain().to_string();
        assert!(err.contains("nowhere.toml"), "{err}");
        // A file beside it, with the extender's fields on top.
        write("base.toml", "[pose]\nstep_deg = 3.0\nsettle_s = 1.0\n");
        let top = write(
            "top.toml",
            "extends = \"base.toml\"\n[pose]\nsettle_s = 2.0\n",
        );
        let (name, p) = Preset::load(&top).unwrap();
        assert_eq!(
            (name.as_str(), p.pose.step_deg, p.pose.settle_s),
            ("top", 3.0, 2.0)
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn walk_dqn_fields_merge_onto_the_walk_network() {
        let p = Preset::parse("[walk_dqn]\ntotal_steps = 123\n").unwrap();
        assert_eq!(p.walk_dqn.total_steps, 123);
        assert_eq!(p.walk_dqn.q_network.hidden_units, vec![150, 120]);
        let err = Preset::parse("[walk_dqn]\ntotal_step = 1\n").unwrap_err();
        assert!(err.chain().to_string().contains("total_step"));
    }

    #[test]
    fn a_typo_names_the_field() {
        let err = Preset::parse("[pose]\nstep_degs = 2.0\n").unwrap_err();
        let text = err.chain().to_string();
        assert!(text.contains("step_degs"), "{text}");
        let err = Preset::parse("[posse]\n").unwrap_err();
        assert!(err.chain().to_string().contains("posse"));
        let err = Preset::parse("[sim]\ntimestep_s = -1.0\n").unwrap_err();
        assert!(err.chain().to_string().contains("timestep_s"));
        let err =
            Preset::parse("[walk_learning]\ntrain_start_perturbation_deg = 45.0\n").unwrap_err();
        assert!(
            err.chain()
                .to_string()
                .contains("train_start_perturbation_deg = 45")
        );
        let err =
            Preset::parse("[walk_learning]\ntrain_stiffness_spread_pct = 80.0\n").unwrap_err();
        assert!(
            err.chain()
                .to_string()
                .contains("train_stiffness_spread_pct = 80")
        );
        let err = Preset::parse("[walk_learning.train_noise]\nsonar_m = -0.1\n").unwrap_err();
        assert!(
            err.chain()
                .to_string()
                .contains("train_noise.sonar_m = -0.1")
        );
        let err = Preset::parse("[walk_learning.train_noise]\nsonar = 0.1\n").unwrap_err();
        assert!(err.chain().to_string().contains("sonar"));
    }

    #[test]
    fn a_pose_starts_from_one_other_found_pose() {
        let (_, acts) = Preset::load("activities").unwrap();
        assert_eq!(acts.pose_learning.start_of(21), Some(13));
        assert_eq!(acts.pose_learning.start_of(22), Some(17));
        assert_eq!(acts.pose_learning.start_of(13), None);
        let (_, gait) = Preset::load("gait").unwrap();
        assert!(gait.pose_learning.start_from.is_empty());
        let refused = |rows: &str| {
            let toml = format!("[pose_learning]\nstart_from = [{rows}]\n");
            Preset::parse(&toml).unwrap_err().chain().to_string()
        };
        let text = refused("{ pose = 21, from = 21 }");
        assert!(text.contains("start_from[0].from = 21"), "{text}");
        let text = refused("{ pose = 21, from = 40 }");
        assert!(text.contains("start_from[0].from = 40"), "{text}");
        let text = refused("{ pose = 21, from = 13 }, { pose = 21, from = 17 }");
        assert!(text.contains("start_from[1].pose = 21"), "{text}");
        let text = refused("{ pose = 21, from = 13 }, { pose = 13, from = 1 }");
        assert!(text.contains("start_from[0].from = 13"), "{text}");
        let text = refused("{ pose = 21, form = 13 }");
        assert!(text.contains("form"), "{text}");
    }

    #[test]
    fn a_mirrored_activity_needs_a_twin_that_is_learned() {
        let tables = "[activity.turn_left]\ndistance_from = \"odometry\"\n\
                      [activity.turn_right]\ndistance_from = \"odometry\"\n\
                      [activity.walk_backward]\ndistance_from = \"odometry\"\n";
        let with = |mirrored: &str| {
            Preset::parse(&format!("[reproduce]\nmirrored = [{mirrored}]\n{tables}"))
        };
        let p = with("\"turn_right\"").unwrap();
        assert_eq!(p.reproduce.mirrored, [TURN_RIGHT]);
        let refused = |mirrored: &str| with(mirrored).unwrap_err().chain().to_string();
        let text = refused("\"walk_backward\"");
        assert!(
            text.contains("reproduce.mirrored[0]") && text.contains("its own mirror image"),
            "{text}"
        );
        let text = refused("\"side_left\"");
        assert!(
            text.contains("[activity.side_left]") && text.contains("[activity.side_right]"),
            "{text}"
        );
        let text = refused("\"turn_right\", \"turn_left\"");
        assert!(text.contains("one of them must be learned"), "{text}");
        let text = refused("\"moonwalk\"");
        assert!(text.contains("moonwalk"), "{text}");
        // Left out when empty, so that a run written before it still resumes.
        assert!(
            !Preset::parse(tables)
                .unwrap()
                .to_toml()
                .contains("mirrored")
        );
    }

    #[test]
    fn training_starts_from_banked_states_on_one_ground_only() {
        let p = Preset::parse("[walk_learning]\ntrain_start_from = [\"runs/a\"]\n").unwrap();
        assert_eq!(p.walk_learning.train_start_from_share, 0.5);
        let refused = |text: &str| Preset::parse(text).unwrap_err().chain().to_string();
        let text = refused(
            "[walk_learning]\ntrain_start_from = [\"runs/a\"]\ntrain_terrains = [\"flat\"]\n",
        );
        assert!(text.contains("train_terrains"), "{text}");
        let text = refused("[walk_learning]\ntrain_start_from_share = 1.5\n");
        assert!(
            text.contains("walk_learning.train_start_from_share = 1.5"),
            "{text}"
        );
        // Left out when unset, so that a run written before them still resumes.
        let toml = Preset::parse("").unwrap().to_toml();
        assert!(!toml.contains("train_start_from") && !toml.contains("check_perturbed"));
    }

    #[test]
    fn a_robustness_push_or_terrain_named_twice_is_refused() {
        for table in ["pushes_n_s = [1.0, 1.0]", "terrains = [\"flat\", \"flat\"]"] {
            let err = Preset::parse(&format!("[robustness]\n{table}\n"))
                .unwrap_err()
                .to_string();
            assert!(err.contains("robustness.pushes_n_s/terrains"), "{err}");
        }
    }

    #[test]
    fn a_missing_preset_says_where_it_looked_and_lists_every_shipped_one() {
        let err = Preset::load("papr").unwrap_err().to_string();
        assert!(err.contains("papr"), "{err}");
        let shipped = crate::runner::data::shipped().1;
        assert!(shipped.contains(&"activities".to_owned()), "{shipped:?}");
        assert!(
            err.contains(&format!("shipped presets: {}", shipped.join(", "))),
            "{err}"
        );
    }
}
