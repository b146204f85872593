//! Exact resume, determinism by seed, and refused checkpoints.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use gait_env::classic::cartpole_v1;
use gait_learn::dqn::{
    self, CHECKPOINT_FILE, Dqn, DqnConfig, DqnError, METRICS_FILE, Outcome, TargetNetwork,
    TrainControl,
};
use gait_learn::nn::Network;
use safetensors::SafeTensors;

fn config() -> DqnConfig {
    let mut c = DqnConfig::tuned();
    c.buffer_capacity = 2_000;
    c.batch_size = 32;
    c.learning_starts = 200;
    c.target_network = Some(TargetNetwork {
        interval_steps: 100,
        tau: 0.5,
    });
    c.epsilon.decay_steps = 1_500;
    c.q_network.hidden_units = vec![32, 32];
    c.total_steps = 2_500;
    c.log_interval = 100;
    c
}

/// A fresh folder, removed when dropped.
fn temp_dir(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("gait-learn-{name}-"))
        .tempdir()
        .unwrap()
}

fn bits(dqn: &Dqn) -> Vec<u32> {
    dqn.q_network()
        .params()
        .iter()
        .map(|p| p.to_bits())
        .collect()
}

/// A checkpoint's metadata: the one header key `gaitlab`, a JSON object in key order.
fn checkpoint_metadata(bytes: &[u8]) -> std::collections::BTreeMap<String, String> {
    let header = SafeTensors::read_metadata(bytes).unwrap().1;
    let outer = header.metadata().clone().unwrap();
    assert_eq!(outer.len(), 1, "{outer:?}");
    serde_json::from_str(&outer["gaitlab"]).unwrap()
}

/// The metrics file without the wall-clock fields (steps a second, an update's time).
fn metrics_without_speed(dir: &Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(dir.join(METRICS_FILE)).unwrap();
    text.lines()
        .map(|line| {
            let mut v: serde_json::Value = serde_json::from_str(line).unwrap();
            let fields = v.as_object_mut().unwrap();
            if fields.get("kind").is_some_and(|k| k == "train") {
                // An update's time is measured where updates ran.
                let us = fields
                    .remove("update_us")
                    .expect("train lines time updates");
                assert!(us.is_null() || us.as_f64().is_some_and(|t| t > 0.0), "{us}");
            }
            fields.remove("steps_per_second");
            v
        })
        .collect()
}

#[test]
fn a_run_stopped_and_resumed_equals_the_run_that_never_stopped() {
    let (straight_dir, stopped_dir) = (temp_dir("straight"), temp_dir("stopped"));
    let (straight, stopped) = (straight_dir.path(), stopped_dir.path());
    let (a, outcome) = dqn::run(&mut cartpole_v1(), config(), 11, straight, None).unwrap();
    assert_eq!(outcome, Outcome::Finished { steps: 2_500 });

    // Stop at step 1 237 (mid-episode), as if the process ended there.
    {
        let mut env = cartpole_v1();
        let mut b = Dqn::new(config(), 11, &env).unwrap();
        let control = TrainControl {
            until_step: Some(1_237),
            run_dir: Some(stopped),
            stop: None,
        };
        dqn::train(&mut b, &mut env, &control).unwrap();
    }
    // A Ctrl-C right after the resume: checkpoints and says so.
    let flag = AtomicBool::new(true);
    let (_, outcome) = dqn::run(&mut cartpole_v1(), config(), 11, stopped, Some(&flag)).unwrap();
    let checkpoint = stopped.join(CHECKPOINT_FILE);
    assert_eq!(
        outcome,
        Outcome::Interrupted {
            steps: 1_237,
            checkpoint: Some(checkpoint)
        }
    );
    // Resume in a fresh environment and finish.
    let (b, outcome) = dqn::run(&mut cartpole_v1(), config(), 11, stopped, None).unwrap();
    assert_eq!(outcome, Outcome::Finished { steps: 2_500 });

    assert_eq!(a.counters(), b.counters());
    assert!(a.counters().updates > 0 && a.counters().target_syncs > 0);
    assert_eq!(bits(&a), bits(&b), "Q-network differs after resume");
    assert_eq!(a.replay(), b.replay(), "replay memory differs after resume");
    assert_eq!(
        metrics_without_speed(straight),
        metrics_without_speed(stopped)
    );
    // The checkpoints of both runs hold the same state (optimiser moments,
    // random streams, target network, ...), tensor by tensor and key by key.
    let (x, y) = (
        std::fs::read(straight.join(CHECKPOINT_FILE)).unwrap(),
        std::fs::read(stopped.join(CHECKPOINT_FILE)).unwrap(),
    );
    let (x, y) = (
        SafeTensors::deserialize(&x).unwrap(),
        SafeTensors::deserialize(&y).unwrap(),
    );
    let mut names = x.names();
    names.sort();
    assert!(
        names.len() > 20 && names.iter().any(|n| n.starts_with("optimizer.")),
        "{names:?}"
    );
    for name in names {
        assert!(
            x.tensor(name).unwrap().data() == y.tensor(name).unwrap().data(),
            "tensor {name} differs"
        );
    }
    // Every metadata key, the metrics file's line count and the checksum too.
    let meta = |dir: &Path| checkpoint_metadata(&std::fs::read(dir.join(CHECKPOINT_FILE)).unwrap());
    let (ma, mb) = (meta(straight), meta(stopped));
    assert!(ma.len() > 15, "{} metadata keys", ma.len());
    assert!(ma.contains_key("metrics_lines") && !ma.contains_key("metrics_bytes"));
    for (key, value) in &ma {
        assert!(
            mb.get(key) == Some(value),
            "checkpoint metadata `{key}` differs"
        );
    }
}

#[test]
fn one_seed_gives_one_run_and_another_seed_another() {
    let train = |seed| {
        let mut env = cartpole_v1();
        let mut d = Dqn::new(
            DqnConfig {
                total_steps: 800,
                ..config()
            },
            seed,
            &env,
        )
        .unwrap();
        dqn::train(&mut d, &mut env, &TrainControl::default()).unwrap();
        d
    };
    let (a, b, c) = (train(5), train(5), train(6));
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.replay(), b.replay());
    assert_ne!(bits(&a), bits(&c));
}

#[test]
fn corrupt_and_mismatched_checkpoints_are_refused_and_kept() {
    let root = temp_dir("refuse");
    let dir = root.path();
    let short = DqnConfig {
        total_steps: 300,
        ..config()
    };
    dqn::run(&mut cartpole_v1(), short.clone(), 1, dir, None).unwrap();
    let path = dir.join(CHECKPOINT_FILE);
    let good = std::fs::read(&path).unwrap();
    let metrics = std::fs::read(dir.join(METRICS_FILE)).unwrap();

    // Another configuration: the differing field is named.
    let other = DqnConfig {
        gamma: 0.95,
        ..short.clone()
    };
    let err = dqn::run(&mut cartpole_v1(), other, 1, dir, None).unwrap_err();
    let message = err.to_string();
    assert!(
        matches!(err, DqnError::Checkpoint { .. }) && message.contains("gamma"),
        "{message}"
    );
    assert!(message.contains(CHECKPOINT_FILE), "{message}");

    // Another seed.
    let message = dqn::run(&mut cartpole_v1(), short.clone(), 2, dir, None)
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("seed 1") && message.contains("seed 2"),
        "{message}"
    );

    // A damaged file.
    let mut damaged = good.clone();
    damaged.truncate(good.len() - 100);
    std::fs::write(&path, &damaged).unwrap();
    let message = dqn::run(&mut cartpole_v1(), short, 1, dir, None)
        .unwrap_err()
        .to_string();
    assert!(
        message.contains(CHECKPOINT_FILE) && message.contains("refused"),
        "{message}"
    );

    // Nothing was overwritten.
    assert_eq!(std::fs::read(&path).unwrap(), damaged);
    assert_eq!(std::fs::read(dir.join(METRICS_FILE)).unwrap(), metrics);
}

#[test]
fn a_finished_run_can_be_extended_and_a_lost_metrics_file_is_not_padded() {
    let root = temp_dir("extend");
    let dir = root.path();
    let short = DqnConfig {
        total_steps: 300,
        ..config()
    };
    dqn::run(&mut cartpole_v1(), short.clone(), 3, dir, None).unwrap();
    std::fs::remove_file(dir.join(METRICS_FILE)).unwrap();
    let longer = DqnConfig {
        total_steps: 450,
        log_interval: 50,
        ..short
    };
    let (d, outcome) = dqn::run(&mut cartpole_v1(), longer, 3, dir, None).unwrap();
    assert_eq!(outcome, Outcome::Finished { steps: 450 });
    assert_eq!(d.counters().steps, 450);
    let text = std::fs::read_to_string(dir.join(METRICS_FILE)).unwrap();
    assert!(!text.contains('\0'), "metrics file padded with NUL bytes");
    let first: serde_json::Value = serde_json::from_str(text.lines().next().unwrap()).unwrap();
    assert!(first["step"].as_u64().unwrap() > 300, "{first}");
}

#[test]
fn identical_runs_write_identical_checkpoints_and_a_flipped_byte_is_refused() {
    let short = DqnConfig {
        total_steps: 300,
        ..config()
    };
    let (a_dir, b_dir) = (temp_dir("same-a"), temp_dir("same-b"));
    let (a, b) = (a_dir.path(), b_dir.path());
    for dir in [&a, &b] {
        dqn::run(&mut cartpole_v1(), short.clone(), 3, dir, None).unwrap();
    }
    let good = std::fs::read(a.join(CHECKPOINT_FILE)).unwrap();
    let other = std::fs::read(b.join(CHECKPOINT_FILE)).unwrap();
    // Byte for byte: the tensors, and the metadata in one order (the metrics
    // file is recorded by its line count, which wall-clock speeds in its lines
    // do not change).
    assert!(
        good == other,
        "the checkpoints of two identical runs differ"
    );
    let header = u64::from_le_bytes(good[..8].try_into().unwrap()) as usize;
    let path = a.join(CHECKPOINT_FILE);
    let resume = || {
        dqn::run(&mut cartpole_v1(), short.clone(), 3, a, None)
            .unwrap_err()
            .to_string()
    };
    // 400 bytes of the tensors flipped: the file still parses, its checksum does not.
    let mut flipped = good.clone();
    for byte in &mut flipped[8 + header + 100..8 + header + 500] {
        *byte ^= 0x5a;
    }
    std::fs::write(&path, &flipped).unwrap();
    let message = resume();
    assert!(
        message.contains("corrupt") && message.contains(CHECKPOINT_FILE),
        "{message}"
    );
    // The metadata edited in place (the steps made 999 of 300): refused the same way.
    let text = String::from_utf8_lossy(&good[8..8 + header]).into_owned();
    assert!(text.contains(r#"\"steps\":\"300\""#), "{text}");
    let edited = text.replace(r#"\"steps\":\"300\""#, r#"\"steps\":\"999\""#);
    let mut forged = good[..8].to_vec();
    forged.extend(edited.as_bytes());
    forged.extend(&good[8 + header..]);
    std::fs::write(&path, &forged).unwrap();
    let message = resume();
    assert!(message.contains("corrupt"), "{message}");
    assert_eq!(
        std::fs::read(&path).unwrap(),
        forged,
        "nothing was overwritten"
    );
}
