//! The supervised `fit` trains the paper's fall module shape with binary
//! cross-entropy.

use gait_learn::nn::{Mlp, MlpConfig, OptimizerConfig};
use gait_learn::supervised::{FitConfig, SupervisedLoss, fit};
use rand::{Rng, SeedableRng};

/// 790 labelled samples (as many as the paper's): 8 foot-pressure values and
/// 2 torso angles; "standing" (1) when the torso is within 0.5 rad of upright
/// and the feet carry weight, "fallen" (0) otherwise.
fn fall_data() -> (Vec<f32>, Vec<f32>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for _ in 0..790 {
        let standing = rng.random_bool(0.5);
        let load: f32 = if standing {
            rng.random_range(0.5..1.0)
        } else {
            rng.random_range(0.0..0.3)
        };
        x.extend((0..8).map(|_| load * rng.random_range(0.6..1.4)));
        let tilt = if standing { 0.4 } else { 1.5 };
        let angle = |rng: &mut rand_chacha::ChaCha8Rng| rng.random_range(-tilt..tilt);
        let (ax, ay) = (angle(&mut rng), angle(&mut rng));
        x.extend([ax, ay]);
        y.push(f32::from(u8::from(standing)));
    }
    (x, y)
}

#[test]
fn the_fall_module_learns_to_separate_standing_from_fallen() {
    let (x, y) = fall_data();
    let mut net = Mlp::new(
        MlpConfig::paper_fall(),
        &mut rand_chacha::ChaCha8Rng::seed_from_u64(1),
    )
    .unwrap();
    let accuracy = |net: &Mlp| {
        let right = (0..790)
            .filter(|&i| (net.predict(&x[i * 10..(i + 1) * 10])[0] > 0.5) == (y[i] > 0.5))
            .count();
        right as f64 / 790.0
    };
    let before = accuracy(&net);
    let config = FitConfig {
        loss: SupervisedLoss::BinaryCrossEntropy,
        optimizer: OptimizerConfig::adam(1e-2),
        epochs: 60,
        batch_size: 32,
        seed: 0,
    };
    let losses = fit(&mut net, &x, &y, &config);
    assert_eq!(losses.len(), 60);
    assert!(
        losses[59] < 0.5 * losses[0],
        "loss {} -> {}",
        losses[0],
        losses[59]
    );
    let after = accuracy(&net);
    assert!(after > 0.97, "accuracy {before} before, {after} after");
}
