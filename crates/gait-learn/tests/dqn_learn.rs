//! The DQN learns: gradient updates and target syncs happen, the CartPole
//! return rises, bootstrapping follows `terminated` and not `truncated`, and
//! masks hold.

use crate::common;

use gait_env::classic::cartpole_v1;
use gait_env::{Env, check_env};
use gait_learn::dqn::{
    Dqn, DqnConfig, EpsilonSchedule, Loss, Outcome, TargetNetwork, TrainControl, train,
};
use gait_learn::nn::{Activation, Init, OptimizerConfig};

/// A small, fast CartPole configuration for a test of seconds.
fn quick_cartpole() -> DqnConfig {
    let mut c = DqnConfig::tuned();
    c.buffer_capacity = 10_000;
    c.learning_starts = 1_000;
    c.train_frequency = 2;
    c.target_network = Some(TargetNetwork {
        interval_steps: 250,
        tau: 1.0,
    });
    c.optimizer = OptimizerConfig::adam(1e-3);
    c.epsilon = EpsilonSchedule {
        start: 1.0,
        end: 0.04,
        decay_steps: 3_000,
    };
    c.q_network.hidden_units = vec![64, 64];
    c.q_network.hidden_activation = Activation::Relu;
    c.total_steps = 10_000;
    c
}

/// Mean return of the uniformly random policy (about 22 on CartPole-v1).
fn random_return(episodes: u64) -> f64 {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let mut env = cartpole_v1();
    let mut total = 0.0;
    for k in 0..episodes {
        env.reset(Some(k)).unwrap();
        while !env.step(rng.random_range(0..2)).unwrap().done() {
            total += 1.0;
        }
        total += 1.0;
    }
    total / episodes as f64
}

#[test]
fn cartpole_return_rises_with_updates_and_target_syncs() {
    let mut env = cartpole_v1();
    let mut dqn = Dqn::new(quick_cartpole(), 3, &env).unwrap();
    let outcome = train(&mut dqn, &mut env, &TrainControl::default()).unwrap();
    assert_eq!(outcome, Outcome::Finished { steps: 10_000 });
    let c = dqn.counters();
    assert!(c.updates >= 1, "no gradient update happened");
    assert_eq!(c.updates, (10_000 - 1_000) / 2 + 1);
    assert!(c.target_syncs >= 1, "no target sync happened");
    let random = random_return(20);
    let after = dqn
        .policy()
        .evaluate(&mut cartpole_v1(), 20, 10_000)
        .unwrap();
    println!("greedy return {after} after training, random policy {random}");
    assert!(
        after > 80.0 && after > 3.0 * random,
        "greedy return {after}, random policy {random}"
    );
}

#[test]
fn the_paper_preset_updates_once_a_step_once_the_buffer_is_full() {
    let mut env = common::Joints::new();
    check_env(&mut env, 2, 500).unwrap();
    let config = DqnConfig {
        total_steps: 300,
        ..DqnConfig::paper()
    };
    let mut dqn = Dqn::new(config, 1, &env).unwrap();
    // Masked actions would make the environment return an error.
    train(&mut dqn, &mut env, &TrainControl::default()).unwrap();
    let c = dqn.counters();
    assert_eq!((c.steps, c.updates, c.target_syncs), (300, 300 - 59, 0));
    assert_eq!(dqn.replay().len, 60);
}

/// Q on one-step episodes of reward 1 with gamma 0.5: 1 when the step
/// terminates (no bootstrap), 1 / (1 - 0.5) = 2 when it is only truncated.
fn learned_q(truncate: bool) -> f32 {
    let mut env = common::OneStep::new(truncate);
    check_env(&mut env, 0, 50).unwrap();
    let config = DqnConfig {
        gamma: 0.5,
        loss: Loss::Mse,
        optimizer: OptimizerConfig::adam(3e-3),
        total_steps: 1_500,
        q_network: gait_learn::dqn::QNetworkConfig {
            hidden_units: vec![16],
            hidden_activation: Activation::Tanh,
            output_activation: Activation::Linear,
            init: Init::GlorotUniform,
        },
        ..DqnConfig::paper()
    };
    let mut dqn = Dqn::new(config, 4, &env).unwrap();
    train(&mut dqn, &mut env, &TrainControl::default()).unwrap();
    dqn.q_network().predict(&[0.5])[0]
}

#[test]
fn truncated_steps_bootstrap_and_terminated_steps_do_not() {
    let terminated = learned_q(false);
    let truncated = learned_q(true);
    assert!(
        (terminated - 1.0).abs() < 0.1,
        "terminated: Q = {terminated}, expected 1"
    );
    assert!(
        (truncated - 2.0).abs() < 0.2,
        "truncated: Q = {truncated}, expected 2"
    );
}
