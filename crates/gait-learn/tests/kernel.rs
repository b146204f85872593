//! The two matrix kernels: a run is continued only on the kernel it started
//! on. (One test in its own binary: the kernel is chosen per process.)

use gait_env::classic::cartpole_v1;
use gait_learn::dqn::{CHECKPOINT_FILE, Dqn, DqnConfig, DqnError, TrainControl, train};
use gait_learn::nn::{Kernel, Network};

#[test]
fn a_checkpoint_resumes_only_on_the_kernel_that_wrote_it() {
    let dir = std::env::temp_dir().join(format!("gait-learn-kernel-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(CHECKPOINT_FILE);
    let mut config = DqnConfig::tuned();
    config.q_network.hidden_units = vec![24, 24];
    config.learning_starts = 64;
    config.batch_size = 16;
    config.total_steps = 300;

    let mut trained = Vec::new();
    for kernel in [Kernel::Fast, Kernel::Portable] {
        kernel.select();
        let mut env = cartpole_v1();
        let mut dqn = Dqn::new(config.clone(), 5, &env).unwrap();
        train(&mut dqn, &mut env, &TrainControl::default()).unwrap();
        trained.push(dqn.q_network().params().to_vec());
        dqn.save_checkpoint(&path).unwrap();
        // Its own kernel takes it back ...
        Dqn::load_checkpoint(&path, config.clone(), 5, &env).unwrap();
        // ... the other one refuses it, naming both and the flag.
        let other = if kernel == Kernel::Fast {
            Kernel::Portable
        } else {
            Kernel::Fast
        };
        other.select();
        let err = Dqn::load_checkpoint(&path, config.clone(), 5, &env).unwrap_err();
        assert!(matches!(err, DqnError::Checkpoint { .. }), "{err}");
        let text = err.to_string();
        assert!(
            text.contains(&kernel.label()) && text.contains(&other.label()),
            "{text}"
        );
        assert!(text.contains("--deterministic"), "{text}");
    }
    // The kernels round differently, and both learn.
    assert_ne!(trained[0], trained[1]);
    let gap = trained[0]
        .iter()
        .zip(&trained[1])
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f32::max);
    assert!(
        gap < 0.05,
        "the kernels' networks differ by {gap} after 300 steps"
    );
    let _ = std::fs::remove_dir_all(dir);
}
