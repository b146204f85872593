//! PPO on the classic box tasks: a smoke run that must learn something, the
//! bit-exact resume, refused configurations and checkpoints; the learning
//! checks against CleanRL's published scores are `#[ignore]`d (run them with
//! `cargo test --release -p gait-learn --test learn ppo:: -- --ignored --nocapture`).

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use gait_env::classic::{cartpole_continuous_v1, pendulum_v1};
use gait_env::{BoxSpace, Env, NoMask};
use gait_learn::nn::Network;
use gait_learn::ppo::{PPO_CHECKPOINT_FILE, PPO_METRICS_FILE, Ppo, PpoConfig};
use gait_learn::{LearnError, Learner, LearnerConfig, Policy, Trained, open_learner};

/// The mean return of `policy` over `episodes` episodes from fixed seeds.
fn greedy_return<E: Env<Space = BoxSpace>>(
    policy: &mut dyn Policy<BoxSpace>,
    env: &mut E,
    episodes: u64,
) -> f64 {
    let mut total = 0.0;
    for e in 0..episodes {
        let mut obs = env.reset(Some(10_000 + e)).unwrap();
        loop {
            let step = env.step(policy.act(&obs, &NoMask)).unwrap();
            total += f64::from(step.reward.total());
            if step.done() {
                break;
            }
            obs = step.observation;
        }
    }
    total / episodes as f64
}

/// A small PPO for tests of the machinery (not of learning).
fn tiny() -> PpoConfig {
    PpoConfig {
        total_steps: 2_000,
        num_envs: 3,
        rollout_steps: 16,
        minibatches: 4,
        update_epochs: 2,
        hidden: vec![8],
        episode_sync_iterations: 2,
        ..PpoConfig::default()
    }
}

fn train<E: Env<Space = BoxSpace> + Send>(
    ppo: &mut Ppo,
    make: fn() -> E,
    until: u64,
    dir: &Path,
) -> Trained {
    let mut envs: Vec<E> = (0..ppo.config().num_envs).map(|_| make()).collect();
    ppo.train_until(&mut envs, until, dir, None).unwrap()
}

#[test]
fn a_short_run_updates_its_networks_and_improves_the_cartpole_return() {
    let config = PpoConfig {
        total_steps: 12_288,
        num_envs: 4,
        rollout_steps: 128,
        minibatches: 8,
        ..PpoConfig::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let mut env = cartpole_continuous_v1();
    let mut ppo = Ppo::new(config, 1, &env).unwrap();
    let before = greedy_return(&mut ppo.policy(), &mut env, 5);
    let initial = ppo.networks().0.params().to_vec();
    let started = Instant::now();
    assert_eq!(
        train(&mut ppo, cartpole_continuous_v1, 12_288, dir.path()),
        Trained::Reached
    );
    let after = greedy_return(&mut ppo.policy(), &mut env, 5);
    println!("cartpole: {before} -> {after} in {:?}", started.elapsed());
    assert_eq!(
        ppo.grad_steps(),
        24 * 10 * 8,
        "every minibatch of every epoch is a step"
    );
    assert_ne!(ppo.networks().0.params(), &initial[..]);
    assert!(after > before + 50.0, "greedy return {before} -> {after}");
    let metrics = std::fs::read_to_string(dir.path().join(PPO_METRICS_FILE)).unwrap();
    assert_eq!(metrics.lines().count(), 24);
    let last: serde_json::Value = serde_json::from_str(metrics.lines().last().unwrap()).unwrap();
    assert_eq!(last["steps"], 12_288);
    assert!(last["approx_kl"].as_f64().unwrap().is_finite());
}

/// Pendulum from about -1 200 (random torques) to better than -500 (-164 measured) with
/// CleanRL's settings in 49 iterations (a few seconds in the test profile).
#[test]
fn a_short_pendulum_run_starts_the_swing_up() {
    let config = PpoConfig {
        total_steps: 100_352,
        ..PpoConfig::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let mut env = pendulum_v1();
    let mut ppo = Ppo::new(config.clone(), 3, &env).unwrap();
    let started = Instant::now();
    train(&mut ppo, pendulum_v1, config.total_steps, dir.path());
    let score = greedy_return(&mut ppo.policy(), &mut env, 10);
    println!(
        "pendulum after {} steps: {score} in {:?}",
        ppo.steps_taken(),
        started.elapsed()
    );
    assert!(score > -500.0, "greedy return {score}");
}

/// Uninterrupted, stopped and resumed in a fresh learner, or resumed through
/// the runner's `open_learner`: the same networks, to the bit. (Within a
/// process a learner keeps its environments from call to call.)
#[test]
fn a_resumed_run_is_bit_identical_to_an_uninterrupted_one() {
    let until = 7 * 48; // seven iterations of 3 x 16 steps
    let envs = || -> Vec<_> { (0..3).map(|_| pendulum_v1()).collect() };
    let env = pendulum_v1();
    let straight_dir = tempfile::tempdir().unwrap();
    let (mut straight, mut straight_envs) = (Ppo::new(tiny(), 5, &env).unwrap(), envs());
    straight
        .train_until(&mut straight_envs, until, straight_dir.path(), None)
        .unwrap();

    let dir = tempfile::tempdir().unwrap();
    let (mut first, mut first_envs) = (Ppo::new(tiny(), 5, &env).unwrap(), envs());
    first
        .train_until(&mut first_envs, 3 * 48, dir.path(), None)
        .unwrap();
    // The stop waits for the boundary at iteration 4.
    let stop = AtomicBool::new(true);
    let stopped = first
        .train_until(&mut first_envs, u64::MAX, dir.path(), Some(&stop))
        .unwrap();
    let checkpoint = dir.path().join(PPO_CHECKPOINT_FILE);
    assert_eq!(
        stopped,
        Trained::Stopped {
            checkpoint: Some(checkpoint.clone())
        }
    );
    assert_eq!(first.iteration(), 4);
    let mut resumed = Ppo::load_checkpoint(&checkpoint, tiny(), 5, &env).unwrap();
    assert_eq!((resumed.iteration(), resumed.steps_taken()), (4, 4 * 48));
    train(&mut resumed, pendulum_v1, until, dir.path());
    let bits = |p: &Ppo| {
        let (actor, log_std, critic) = p.networks();
        let all = actor.params().iter().chain(log_std).chain(critic.params());
        all.map(|x| x.to_bits()).collect::<Vec<u32>>()
    };
    assert_eq!(bits(&resumed), bits(&straight));
    assert_eq!(resumed.grad_steps(), straight.grad_steps());

    // Through the runner's door, from the boundary the resumed run
    // checkpointed at iteration 6.
    let mut opened = open_learner(&LearnerConfig::Ppo(tiny()), 5, &env, dir.path()).unwrap();
    assert_eq!(opened.steps(), 6 * 48);
    let mut opened_envs: Vec<_> = (0..opened.parallel_envs()).map(|_| pendulum_v1()).collect();
    opened
        .train_until(&mut opened_envs, 9 * 48, dir.path(), None)
        .unwrap();
    straight
        .train_until(&mut straight_envs, 9 * 48, straight_dir.path(), None)
        .unwrap();
    let (mut a, mut b) = (opened.greedy_policy(), straight.policy());
    for obs in [[1.0, 0.0, 0.0], [-0.6, 0.8, 3.0], [0.0, -1.0, -7.5]] {
        assert_eq!(a.act(&obs, &NoMask)[0].to_bits(), b.act(&obs)[0].to_bits());
    }
}

#[test]
fn a_bad_config_names_the_field() {
    let config = PpoConfig {
        minibatches: 5,
        ..tiny()
    };
    let err = Ppo::new(config, 0, &pendulum_v1()).unwrap_err();
    assert!(
        matches!(
            err,
            LearnError::BadConfig {
                field: "minibatches",
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().starts_with("ppo.minibatches = 5"), "{err}");
    let err = Ppo::new(
        PpoConfig {
            gae_lambda: 1.5,
            ..tiny()
        },
        0,
        &pendulum_v1(),
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            LearnError::BadConfig {
                field: "gae_lambda",
                ..
            }
        ),
        "{err}"
    );
    let typo = toml::from_str::<PpoConfig>("learning_rat = 0.1").unwrap_err();
    assert!(typo.to_string().contains("learning_rat"), "{typo}");
    let parsed: PpoConfig = toml::from_str("num_envs = 4\ntarget_kl = 0.02").unwrap();
    assert_eq!((parsed.num_envs, parsed.target_kl), (4, Some(0.02)));
}

#[test]
fn a_mismatched_or_corrupt_checkpoint_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let env = pendulum_v1();
    let mut ppo = Ppo::new(tiny(), 7, &env).unwrap();
    train(&mut ppo, pendulum_v1, 48, dir.path());
    let path = dir.path().join(PPO_CHECKPOINT_FILE);
    Ppo::load_checkpoint(&path, tiny(), 7, &env).unwrap();
    let refused = |result: Result<Ppo, LearnError>, what: &str| match result {
        Err(LearnError::Checkpoint { what: found, .. }) => assert!(found.contains(what), "{found}"),
        other => panic!("expected a refusal naming {what}, got {other:?}"),
    };
    refused(Ppo::load_checkpoint(&path, tiny(), 8, &env), "seed");
    refused(
        Ppo::load_checkpoint(
            &path,
            PpoConfig {
                gamma: 0.9,
                ..tiny()
            },
            7,
            &env,
        ),
        "written with",
    );
    refused(
        Ppo::load_checkpoint(&path, tiny(), 7, &cartpole_continuous_v1()),
        "written with",
    );
    let mut bytes = std::fs::read(&path).unwrap();
    let last = bytes.len() - 1;
    bytes[last] ^= 0x40;
    std::fs::write(&path, bytes).unwrap();
    refused(Ppo::load_checkpoint(&path, tiny(), 7, &env), "corrupt");
}

/// CleanRL's PPO reaches about -200 on Pendulum-v1 after 1M steps; with its
/// settings and a bootstrapped time limit, 150k steps are enough here.
#[test]
#[ignore = "a learning check of seconds in release, more in the test profile"]
fn pendulum_is_swung_up_and_held() {
    let config = PpoConfig {
        total_steps: 150_000,
        ..PpoConfig::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let mut env = pendulum_v1();
    let mut ppo = Ppo::new(config.clone(), 1, &env).unwrap();
    let started = Instant::now();
    train(&mut ppo, pendulum_v1, config.total_steps, dir.path());
    let score = greedy_return(&mut ppo.policy(), &mut env, 10);
    println!(
        "pendulum: {score} after {} steps in {:?}",
        ppo.steps_taken(),
        started.elapsed()
    );
    assert!(score >= -250.0, "greedy return {score}");
}

#[test]
#[ignore = "a learning check of seconds in release, more in the test profile"]
fn continuous_cartpole_is_balanced_to_the_time_limit() {
    let config = PpoConfig {
        total_steps: 100_000,
        ..PpoConfig::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let mut env = cartpole_continuous_v1();
    let mut ppo = Ppo::new(config.clone(), 1, &env).unwrap();
    let started = Instant::now();
    train(
        &mut ppo,
        cartpole_continuous_v1,
        config.total_steps,
        dir.path(),
    );
    let score = greedy_return(&mut ppo.policy(), &mut env, 10);
    println!(
        "cartpole: {score} after {} steps in {:?}",
        ppo.steps_taken(),
        started.elapsed()
    );
    assert!(score >= 475.0, "greedy return {score}");
}

/// A warm start takes the source run's networks and normalisers: opened
/// through the runner's door with the identity map, the policy acts as the
/// source's to the bit; with a component dropped from the map, as the source's
/// with that component zeroed out of the first layer; and a map of the wrong
/// size, or another width, is refused naming the checkpoint.
#[test]
fn a_warm_start_begins_from_the_source_runs_policy() {
    let env = pendulum_v1();
    let source_dir = tempfile::tempdir().unwrap();
    let mut source = Ppo::new(tiny(), 5, &env).unwrap();
    train(&mut source, pendulum_v1, 4 * 48, source_dir.path());
    let checkpoint = source_dir.path().join(PPO_CHECKPOINT_FILE);
    let warm = |map: Vec<Option<usize>>, hidden: Vec<usize>| PpoConfig {
        warm_start: Some(gait_learn::ppo::WarmStart {
            checkpoint: checkpoint.clone(),
            source_inputs: 3,
            inputs: map.len(),
            inputs_from: (map.iter().enumerate())
                .filter_map(|(to, from)| Some([to, (*from)?]))
                .collect(),
        }),
        hidden,
        ..tiny()
    };
    let mut from = Ppo::load_checkpoint(&checkpoint, tiny(), 5, &env)
        .unwrap()
        .policy();
    let open = |config: PpoConfig| {
        let dir = tempfile::tempdir().unwrap();
        open_learner(&LearnerConfig::Ppo(config), 9, &env, dir.path())
    };
    let mut same = open(warm(vec![Some(0), Some(1), Some(2)], vec![8]))
        .unwrap()
        .greedy_policy();
    let mut blind = open(warm(vec![Some(0), Some(1), None], vec![8]))
        .unwrap()
        .greedy_policy();
    let mut moved = 0;
    for obs in [[1.0, 0.0, 0.0], [-0.6, 0.8, 3.0], [0.0, -1.0, -7.5]] {
        let a = from.act(&obs);
        assert_eq!(same.act(&obs, &NoMask)[0].to_bits(), a[0].to_bits());
        // Blind to the speed: the same action whatever it is.
        let [c, s, _] = obs;
        let b = blind.act(&obs, &NoMask);
        assert_eq!(b, blind.act(&[c, s, 0.25], &NoMask));
        moved += usize::from(b != a);
    }
    assert!(moved > 0, "the speed moved the source's actions");
    for (config, says) in [
        (
            warm(vec![Some(0), Some(1)], vec![8]),
            "maps 2 observation components",
        ),
        (warm(vec![Some(0), Some(1), Some(2)], vec![16]), "wide"),
    ] {
        let e = open(config).err().unwrap().to_string();
        assert!(e.contains("warm start") && e.contains(says), "{e}");
    }
}

/// Pendulum-v1 is its own mirror image: the angle and its rate negated, so is the
/// torque that swings it up. The mirror loss makes the learned policy act as its
/// own mirror image, where the same run without it need not.
#[test]
fn the_mirror_loss_makes_the_policy_its_own_mirror_image() {
    use gait_learn::ppo::MirrorMaps;
    let mirror = MirrorMaps {
        observation: vec![(0, 1.0), (1, -1.0), (2, -1.0)],
        action: vec![(0, -1.0)],
    };
    let asymmetry = |coef: f32| {
        let config = PpoConfig {
            total_steps: 30_720,
            mirror_coef: coef,
            mirror: Some(mirror.clone()),
            ..PpoConfig::default()
        };
        let dir = tempfile::tempdir().unwrap();
        let mut ppo = Ppo::new(config.clone(), 5, &pendulum_v1()).unwrap();
        train(&mut ppo, pendulum_v1, config.total_steps, dir.path());
        let metrics = std::fs::read_to_string(dir.path().join(PPO_METRICS_FILE)).unwrap();
        let logged = metrics.lines().all(|l| l.contains("\"mirror_loss\""));
        assert_eq!(
            logged,
            coef > 0.0,
            "the mirror loss is logged when it is on"
        );
        let mut policy = ppo.policy();
        let mut total = 0.0;
        for k in 0..200 {
            let theta = -3.1 + 6.2 * (k as f32 * 0.618_034).fract();
            let rate = -6.0 + 12.0 * (k as f32 * 0.414_214).fract();
            let s = [theta.cos(), theta.sin(), rate];
            let image = [s[0], -s[1], -s[2]];
            total += (policy.act(&s)[0] + policy.act(&image)[0]).abs();
        }
        total / 200.0
    };
    let (without, with) = (asymmetry(0.0), asymmetry(1.0));
    println!("mean |mu(s) + mu(M s)|: {without} without, {with} with the mirror loss");
    assert!(with < 0.25 * without, "{with} against {without}");
}

#[test]
fn a_mirror_loss_without_a_mirror_or_with_a_wrong_one_is_refused() {
    use gait_learn::ppo::MirrorMaps;
    let config = PpoConfig {
        mirror_coef: 1.0,
        ..tiny()
    };
    let err = Ppo::new(config.clone(), 0, &pendulum_v1()).unwrap_err();
    assert!(err.to_string().contains("mirror_coef"), "{err}");
    let not_an_involution = MirrorMaps {
        observation: vec![(1, 1.0), (2, 1.0), (0, 1.0)],
        action: vec![(0, -1.0)],
    };
    let too_short = MirrorMaps {
        observation: vec![(0, 1.0), (1, -1.0)],
        action: vec![(0, -1.0)],
    };
    for (mirror, says) in [
        (not_an_involution, "its own inverse"),
        (too_short, "one per component"),
    ] {
        let config = PpoConfig {
            mirror: Some(mirror),
            ..config.clone()
        };
        let err = Ppo::new(config, 0, &pendulum_v1()).unwrap_err();
        assert!(err.to_string().contains(says), "{err}");
    }
}
