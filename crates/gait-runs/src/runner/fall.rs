//! The fall module (paper section 4.2.2): labelled samples from the simulator, an MLP
//! 10-12(ReLU)-8(sigmoid)-1(sigmoid) trained on them, and its test.
//!
//! Inputs: the 8 FSR forces (left f1..f4, right f1..f4) divided by the FSR range
//! (25 N on the NAO) and TorsoAngleX, TorsoAngleY in radians. Output: 1 standing,
//! 0 fallen. Labels come from the ground-truth rule of the robot description (torso
//! origin below `fall_torso_height_m`, or tilted more than `fall_tilt_deg`).

use std::path::Path;
use std::time::Instant;

use gait_learn::derive_rng;
use gait_learn::nn::{Mlp, MlpConfig, OptimizerConfig, load_mlp, save_mlp};
use gait_learn::supervised::{FitConfig, SupervisedLoss, fit};
use gait_robot::{Joints, RobotModel};
use gait_sim::{SimConfig, World};
use gait_tasks::{FallClassifier, fall_features};
use rand::Rng;
use rand::seq::SliceRandom;
use serde::{Deserialize, Serialize};

use crate::runner::error::{Result, ResultExt, RunError, io};
use crate::runner::rundir::{write_atomic, write_json};

pub use crate::runner::preset::{FallConfig, FallDetectorKind};

/// One labelled sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Collection episode.
    pub episode: usize,
    /// Time in the episode, seconds.
    pub t: f64,
    /// The 10 raw inputs (FSRs in newtons, angles in radians).
    pub features: [f32; 10],
    /// Ground truth: fallen.
    pub fallen: bool,
}

/// The learned fall module: an MLP and its input scaling.
#[derive(Debug, Clone)]
pub struct FallModule {
    mlp: Mlp,
    fsr_scale: f32,
}

impl FallModule {
    /// Scales raw features into the network's inputs.
    fn inputs(&self, f: &[f32; 10]) -> [f32; 10] {
        let mut x = *f;
        for v in &mut x[..8] {
            *v /= self.fsr_scale;
        }
        x
    }

    /// Saves the module's weights (safetensors with a config sidecar).
    pub fn save(&self, path: &Path) -> Result<()> {
        save_mlp(path, &self.mlp)
            .with_context(|| format!("saving the fall module {}", path.display()))
    }

    /// Loads a module saved by [`train`] (`fall_module.safetensors` and its sidecar).
    pub fn load(path: &Path, robot: &RobotModel) -> Result<FallModule> {
        let mlp = load_mlp(path, Some(&MlpConfig::paper_fall()))
            .with_context(|| format!("loading the fall module {}", path.display()))?;
        Ok(FallModule {
            mlp,
            fsr_scale: robot.fsr_max_n as f32,
        })
    }
}

impl FallClassifier for FallModule {
    fn p_standing(&self, features: &[f32; 10]) -> f32 {
        self.mlp.predict(&self.inputs(features))[0]
    }
}

/// Draws joint targets for a collection episode: StandInit moved by up to `spread`
/// radians on the joints the robot description names for it (`fall_data.moved`).
fn random_targets(robot: &RobotModel, rng: &mut impl Rng, spread: f64) -> Joints<f64> {
    let mut t = robot.stand_init;
    for &j in &robot.fall_data_moved {
        t[j] += rng.random_range(-spread..=spread);
    }
    t
}

/// Simulates the collection episodes and returns every sample (unbalanced).
pub fn collect(
    robot: &RobotModel,
    sim: &SimConfig,
    config: &FallConfig,
    seed: u64,
) -> Result<Vec<Sample>> {
    let mut world = World::new(robot, sim.clone())?;
    let every = sim.steps_per(config.sample_every_s, "fall.sample_every_s")?;
    let per_episode = (config.episode_s / config.sample_every_s).round() as usize;
    let mut samples = Vec::with_capacity(config.episodes * per_episode);
    for e in 0..config.episodes {
        let mut rng = derive_rng(
            gait_learn::derive_seed_indexed(seed, "fall-collect", e as u64),
            "episode",
        );
        world.reset_with_seed(rng.random());
        // Four kinds of episode, in turn: stand and sway, random poses, a push, a lean too far.
        let kind = e % 4;
        let mut targets = random_targets(robot, &mut rng, if kind == 0 { 0.05 } else { 0.25 });
        let push_at = rng.random_range(10..per_episode / 2);
        let push_len = rng.random_range(2..6);
        let angle: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let force = rng.random_range(10.0..70.0);
        for k in 0..per_episode {
            if kind == 1 && k % 8 == 0 {
                targets = random_targets(robot, &mut rng, 0.3);
            }
            if kind == 3 {
                // Lean: ramp ankles and hips toward a random direction beyond Table 1.
                let a = (k as f64 / per_episode as f64).min(1.0);
                for leg in &robot.legs {
                    targets[leg.ankle_pitch] =
                        robot.stand_init[leg.ankle_pitch] - a * 0.6 * angle.cos();
                    targets[leg.ankle_roll] = a * 0.5 * angle.sin();
                }
            }
            world.set_targets_clamped(&targets);
            let pushing = kind == 2 && (push_at..push_at + push_len).contains(&k);
            world.push_torso(if pushing {
                [force * angle.cos(), force * angle.sin(), 0.0]
            } else {
                [0.0; 3]
            });
            world.step_n(every)?;
            let s = world.sense();
            samples.push(Sample {
                episode: e,
                t: world.time(),
                features: fall_features(&s),
                fallen: world.ground_truth().fell,
            });
        }
        world.push_torso([0.0; 3]);
    }
    Ok(samples)
}

/// Keeps every sample of the smaller class and as many of the larger, drawn at random.
pub fn balance(samples: &[Sample], seed: u64) -> Vec<Sample> {
    let (fallen, standing): (Vec<Sample>, Vec<Sample>) = samples.iter().partition(|s| s.fallen);
    let n = fallen.len().min(standing.len());
    let mut rng = derive_rng(seed, "fall-balance");
    let mut pick = |mut v: Vec<Sample>| {
        v.shuffle(&mut rng);
        v.truncate(n);
        v
    };
    let mut out = pick(fallen);
    out.extend(pick(standing));
    out.sort_by(|a, b| {
        (a.episode, a.t)
            .partial_cmp(&(b.episode, b.t))
            .expect("finite times")
    });
    out
}

/// Writes samples as CSV (episode, t, 10 features, fallen).
pub fn write_csv(path: &Path, samples: &[Sample]) -> Result<()> {
    let mut text = String::from(
        "episode,t_s,LFsrFL,LFsrFR,LFsrRL,LFsrRR,RFsrFL,RFsrFR,RFsrRL,RFsrRR,TorsoAngleX,TorsoAngleY,fallen\n",
    );
    for s in samples {
        let f: Vec<String> = s.features.iter().map(|v| format!("{v:.6}")).collect();
        text += &format!(
            "{},{:.3},{},{}\n",
            s.episode,
            s.t,
            f.join(","),
            u8::from(s.fallen)
        );
    }
    write_atomic(path, text.as_bytes())
}

/// Reads samples written by [`write_csv`]; errors name the file and the line.
pub fn read_csv(path: &Path) -> Result<Vec<Sample>> {
    let text = std::fs::read_to_string(path).map_err(io("reading", path))?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let bad = || RunError::Parse {
            what: "reading",
            path: path.to_owned(),
            message: format!("line {}: expected 13 numeric fields, got {line:?}", i + 1),
        };
        let v: Vec<&str> = line.split(',').collect();
        if v.len() != 13 {
            return Err(bad());
        }
        let mut features = [0f32; 10];
        for k in 0..10 {
            features[k] = v[k + 2].parse().map_err(|_| bad())?;
        }
        out.push(Sample {
            episode: v[0].parse().map_err(|_| bad())?,
            t: v[1].parse().map_err(|_| bad())?,
            features,
            fallen: match v[12] {
                "0" => false,
                "1" => true,
                _ => return Err(bad()),
            },
        });
    }
    Ok(out)
}

/// Held-out test figures of a fall module.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FallReport {
    /// Balanced samples used (train + test).
    pub samples: usize,
    /// Training samples.
    pub train_samples: usize,
    /// Held-out samples.
    pub test_samples: usize,
    /// Held-out accuracy (fraction).
    pub accuracy: f64,
    /// Held-out precision of "fallen".
    pub precision: f64,
    /// Held-out recall of "fallen".
    pub recall: f64,
    /// Held-out episodes that fell (ground truth).
    pub falls: usize,
    /// Mean time by which the module flags a fall before the ground truth does, seconds
    /// (negative: after).
    pub mean_lead_s: Option<f64>,
    /// Earliest and latest lead over the held-out falls, seconds.
    pub lead_range_s: Option<[f64; 2]>,
    /// Mean time of one inference, microseconds.
    pub inference_us: f64,
}

fn is_test(episode: usize, config: &FallConfig) -> bool {
    episode % config.held_out_every == config.held_out_every - 1
}

/// Trains the module on the training episodes of `balanced` samples.
pub fn train(
    balanced: &[Sample],
    robot: &RobotModel,
    config: &FallConfig,
    seed: u64,
) -> Result<FallModule> {
    let train: Vec<&Sample> = balanced
        .iter()
        .filter(|s| !is_test(s.episode, config))
        .collect();
    if train.is_empty() {
        return Err(RunError::NoTrainingSamples {
            samples: balanced.len(),
        });
    }
    let mut rng = derive_rng(seed, "fall-init");
    let mlp = Mlp::new(MlpConfig::paper_fall(), &mut rng)?;
    let mut module = FallModule {
        mlp,
        fsr_scale: robot.fsr_max_n as f32,
    };
    let inputs: Vec<f32> = train
        .iter()
        .flat_map(|s| module.inputs(&s.features))
        .collect();
    let targets: Vec<f32> = train
        .iter()
        .map(|s| if s.fallen { 0.0 } else { 1.0 })
        .collect();
    let fit_config = FitConfig {
        loss: SupervisedLoss::BinaryCrossEntropy,
        optimizer: OptimizerConfig::adam(config.learning_rate),
        epochs: config.epochs,
        batch_size: config.batch_size,
        seed,
    };
    fit(&mut module.mlp, &inputs, &targets, &fit_config);
    Ok(module)
}

/// Tests the module on the held-out episodes: balanced samples for accuracy,
/// precision and recall; every sample of the falling episodes for the lead time.
pub fn test(
    module: &FallModule,
    all: &[Sample],
    balanced: &[Sample],
    config: &FallConfig,
) -> FallReport {
    let fallen_pred = |s: &Sample| module.p_standing(&s.features) < config.threshold;
    let test: Vec<&Sample> = balanced
        .iter()
        .filter(|s| is_test(s.episode, config))
        .collect();
    let (mut tp, mut fp, mut tn, mut fn_) = (0usize, 0usize, 0usize, 0usize);
    for s in &test {
        match (fallen_pred(s), s.fallen) {
            (true, true) => tp += 1,
            (true, false) => fp += 1,
            (false, false) => tn += 1,
            (false, true) => fn_ += 1,
        }
    }
    let ratio = |a: usize, b: usize| if b == 0 { 0.0 } else { a as f64 / b as f64 };
    let mut leads = Vec::new();
    let episodes: std::collections::BTreeSet<usize> = all
        .iter()
        .filter(|s| is_test(s.episode, config))
        .map(|s| s.episode)
        .collect();
    for e in episodes {
        let ep: Vec<&Sample> = all.iter().filter(|s| s.episode == e).collect();
        let truth = ep.iter().find(|s| s.fallen).map(|s| s.t);
        let pred = ep.iter().find(|s| fallen_pred(s)).map(|s| s.t);
        if let (Some(t), Some(p)) = (truth, pred) {
            leads.push(t - p);
        }
    }
    let x = [1.0f32; 10];
    let start = Instant::now();
    let mut sink = 0.0;
    for _ in 0..10_000 {
        sink += module.p_standing(std::hint::black_box(&x));
    }
    std::hint::black_box(sink);
    let inference_us = start.elapsed().as_secs_f64() * 1e6 / 10_000.0;
    FallReport {
        samples: balanced.len(),
        train_samples: balanced.len() - test.len(),
        test_samples: test.len(),
        accuracy: ratio(tp + tn, test.len()),
        precision: ratio(tp, tp + fp),
        recall: ratio(tp, tp + fn_),
        falls: leads.len(),
        mean_lead_s: (!leads.is_empty()).then(|| leads.iter().sum::<f64>() / leads.len() as f64),
        lead_range_s: (!leads.is_empty()).then(|| {
            [
                leads.iter().cloned().fold(f64::INFINITY, f64::min),
                leads.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            ]
        }),
        inference_us,
    }
}

/// File names inside a fall-module directory.
pub const SAMPLES_FILE: &str = "samples.csv";
/// All collected samples, before balancing.
pub const ALL_SAMPLES_FILE: &str = "samples_all.csv";
/// The trained module's weights.
pub const MODULE_FILE: &str = "fall_module.safetensors";
/// The test report.
pub const REPORT_FILE: &str = "report.json";

/// Collects, balances, trains and tests a fall module into `dir`.
pub fn build(
    dir: &Path,
    robot: &RobotModel,
    sim: &SimConfig,
    config: &FallConfig,
    seed: u64,
) -> Result<FallReport> {
    let all = collect(robot, sim, config, seed)?;
    let balanced = balance(&all, seed);
    if balanced.len() < config.min_samples {
        return Err(RunError::TooFewSamples {
            samples: balanced.len(),
            episodes: config.episodes,
            min_samples: config.min_samples,
        });
    }
    write_csv(&dir.join(ALL_SAMPLES_FILE), &all)?;
    write_csv(&dir.join(SAMPLES_FILE), &balanced)?;
    let module = train(&balanced, robot, config, seed)?;
    module.save(&dir.join(MODULE_FILE))?;
    let report = test(&module, &all, &balanced, config);
    write_json(&dir.join(REPORT_FILE), &report)?;
    Ok(report)
}

/// How the levels detect falls.
#[derive(Debug, Clone)]
pub enum FallChoice {
    /// Ground truth.
    GroundTruth,
    /// The learned module, fallen below `threshold`.
    Learned(FallModule, f32),
}

impl FallChoice {
    /// A fresh detector for one environment.
    pub fn detection(&self) -> gait_tasks::FallDetection {
        match self {
            FallChoice::GroundTruth => gait_tasks::FallDetection::GroundTruth,
            FallChoice::Learned(m, threshold) => gait_tasks::FallDetection::Learned {
                classifier: Box::new(m.clone()),
                threshold: *threshold,
            },
        }
    }
}

/// Loads the fall module a user named (`--fall-module`): its weights file, or a
/// directory holding `fall_module.safetensors` (the `fall` folder of a run). Called
/// before a run directory is touched, so a bad path writes nothing.
pub fn given_fall_module(path: Option<&Path>, robot: &RobotModel) -> Result<Option<FallModule>> {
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

/// The fall detection a run uses: ground truth, the module given (see
/// [`given_fall_module`]), or one built (once) into `out/fall`.
pub fn fall_choice(
    out: &Path,
    robot: &RobotModel,
    preset: &crate::runner::preset::Preset,
    module: Option<FallModule>,
    seed: u64,
    progress: &dyn crate::runner::progress::Progress,
) -> Result<FallChoice> {
    let threshold = preset.fall.threshold;
    Ok(match (preset.fall.detector, module) {
        (FallDetectorKind::GroundTruth, _) => FallChoice::GroundTruth,
        (FallDetectorKind::Learned, Some(module)) => FallChoice::Learned(module, threshold),
        (FallDetectorKind::Learned, None) => {
            let dir = out.join("fall");
            let file = dir.join(MODULE_FILE);
            if !file.exists() {
                progress.note(&format!("building the fall module in {}", dir.display()));
                let seed = gait_learn::derive_seed_indexed(seed, "fall", 0);
                let r = build(&dir, robot, &preset.sim, &preset.fall, seed)?;
                progress.note(&format!(
                    "  held-out accuracy {:.2} %, precision {:.2} %, recall {:.2} %",
                    100.0 * r.accuracy,
                    100.0 * r.precision,
                    100.0 * r.recall
                ));
            }
            FallChoice::Learned(FallModule::load(&file, robot)?, threshold)
        }
    })
}
