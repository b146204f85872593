//! Parallel runs and the saved greedy policy.

use gait_env::classic::cartpole_v1;
use gait_learn::dqn::{Dqn, DqnConfig, GreedyPolicy, TrainControl, train, train_many};
use gait_learn::nn::Network;

fn short() -> DqnConfig {
    let mut c = DqnConfig::tuned();
    c.buffer_capacity = 1_000;
    c.learning_starts = 100;
    c.q_network.hidden_units = vec![16];
    c.total_steps = 600;
    c
}

#[test]
fn parallel_runs_equal_the_same_runs_one_by_one() {
    let parallel = train_many(|_| cartpole_v1(), &short(), &[1, 2, 3], None, None);
    for (seed, result) in [1, 2, 3].into_iter().zip(parallel) {
        let (dqn, _) = result.unwrap();
        let mut env = cartpole_v1();
        let mut alone = Dqn::new(short(), seed, &env).unwrap();
        train(&mut alone, &mut env, &TrainControl::default()).unwrap();
        assert_eq!(dqn.seed(), seed);
        assert_eq!(
            dqn.q_network().params(),
            alone.q_network().params(),
            "seed {seed}"
        );
    }
}

#[test]
fn a_saved_policy_loads_and_acts_the_same() {
    let mut env = cartpole_v1();
    let mut dqn = Dqn::new(short(), 4, &env).unwrap();
    train(&mut dqn, &mut env, &TrainControl::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("gait-learn-policy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("policy.safetensors");
    let mut policy = dqn.policy();
    policy.save(&path).unwrap();
    let mut loaded = GreedyPolicy::load(&path, Some(dqn.q_network().config())).unwrap();
    assert_eq!(loaded.q_network(), policy.q_network());
    let a = policy.evaluate(&mut cartpole_v1(), 5, 0).unwrap();
    let b = loaded.evaluate(&mut cartpole_v1(), 5, 0).unwrap();
    assert_eq!(a, b);
    std::fs::remove_dir_all(&dir).unwrap();
}
