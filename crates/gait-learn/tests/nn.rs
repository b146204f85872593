//! The MLP against an external reference, against finite differences, and
//! through its weights files.

use gait_learn::NnError;
use gait_learn::nn::{Activation, Init, Mlp, MlpConfig, Network, Tape, load_mlp, save_mlp};
use rand::SeedableRng;

fn reference_net() -> Mlp {
    use Activation::*;
    let config = MlpConfig::new(
        3,
        &[(5, Tanh), (4, Relu), (3, Sigmoid), (2, Linear)],
        Init::GlorotUniform,
    );
    let params = (0..config.n_params())
        .map(|k| ((0.7 * k as f64 + 0.3).sin() * 0.8) as f32)
        .collect();
    Mlp::from_params(config, params).unwrap()
}

/// Outputs pinned to an independent float64 numpy implementation of the same
/// fixed-weight net (3-5 tanh-4 ReLU-3 sigmoid-2 linear; flat parameter k =
/// 0.8 sin(0.7 k + 0.3), each layer's weight `in x out` row-major then its
/// bias), computed once with numpy 2 by:
///
/// ```text
/// import numpy as np
/// sizes = [3, 5, 4, 3, 2]; acts = ["tanh", "relu", "sigmoid", "linear"]
/// k = 0; layers = []
/// for fi, fo in zip(sizes[:-1], sizes[1:]):
///     n = fi * fo
///     w = np.sin(0.7 * np.arange(k, k + n) + 0.3).reshape(fi, fo) * 0.8; k += n
///     b = np.sin(0.7 * np.arange(k, k + fo) + 0.3) * 0.8; k += fo
///     layers.append((w, b))
/// x = np.array([[0.5, -1.2, 2.0], [-0.3, 0.8, 0.1]])
/// f = {"tanh": np.tanh, "relu": lambda z: np.maximum(z, 0),
///      "sigmoid": lambda z: 1 / (1 + np.exp(-z)), "linear": lambda z: z}
/// for (w, b), a in zip(layers, acts): x = f[a](x @ w + b)
/// print(repr(x.ravel().tolist()))
/// ```
#[test]
fn outputs_match_a_numpy_reference() {
    let reference = [
        0.14689995510431442,
        0.13988449651799184,
        0.14588258552231803,
        0.13594987022373006,
    ];
    let net = reference_net();
    let mut tape = Tape::new();
    let y = net.forward(&[0.5, -1.2, 2.0, -0.3, 0.8, 0.1], 2, &mut tape);
    for (got, want) in y.iter().zip(reference) {
        assert!(
            (f64::from(*got) - want).abs() < 2e-6,
            "got {got}, numpy {want}"
        );
    }
    // The single-row path (no GEMM) gives the same first row.
    let one = net.predict(&[0.5, -1.2, 2.0]);
    assert!(
        (f64::from(one[0]) - reference[0]).abs() < 2e-6
            && (f64::from(one[1]) - reference[1]).abs() < 2e-6
    );
}

/// Backpropagation against central finite differences of L = sum(c ⊙ y).
/// `eps` is the finite-difference step; `abs_tol` covers f32 rounding and the
/// fast tanh's error divided by `2 eps`.
fn check_gradients(config: MlpConfig, batch: usize, eps: f32, abs_tol: f64) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let mut net = Mlp::new(config.clone(), &mut rng).unwrap();
    // Non-zero biases, so that every parameter matters.
    for p in net.params_mut().iter_mut() {
        *p += 0.05;
    }
    let x: Vec<f32> = (0..batch * config.inputs)
        .map(|i| ((i as f32) * 0.37).sin())
        .collect();
    let c: Vec<f32> = (0..batch * config.outputs())
        .map(|i| ((i as f32) * 0.91).cos())
        .collect();
    let loss = |net: &Mlp| -> f64 {
        let mut tape = Tape::new();
        let y = net.forward(&x, batch, &mut tape);
        y.iter().zip(&c).map(|(a, b)| f64::from(a * b)).sum()
    };
    let has_relu = config
        .layers
        .iter()
        .any(|l| l.activation == Activation::Relu);
    let mut tape = Tape::new();
    net.forward(&x, batch, &mut tape);
    let mut grads = vec![0.0; net.params().len()];
    net.backward(&x, &mut tape, &c, &mut grads);
    for (k, &grad) in grads.iter().enumerate() {
        let mut plus = net.clone();
        plus.params_mut()[k] += eps;
        let mut minus = net.clone();
        minus.params_mut()[k] -= eps;
        let (l0, lp, lm) = (loss(&net), loss(&plus), loss(&minus));
        let central = (lp - lm) / (2.0 * f64::from(eps));
        // Where a ReLU input lies within eps of its kink, the central
        // difference straddles the kink; backprop then equals the one-sided
        // difference on the side that does not cross it.
        let one_sided = [(lp - l0) / f64::from(eps), (l0 - lm) / f64::from(eps)];
        let analytic = f64::from(grad);
        let tol = abs_tol + 1e-2 * central.abs();
        let close = |numeric: f64| (numeric - analytic).abs() < tol;
        let kink_ok = has_relu && one_sided.iter().any(|&n| (n - analytic).abs() < 2.0 * tol);
        assert!(
            close(central) || kink_ok,
            "{config:?} param {k}: backprop {analytic}, finite differences {central} (central), {one_sided:?} (one-sided)"
        );
    }
}

#[test]
fn gradients_match_finite_differences_for_every_activation() {
    use Activation::*;
    let config = MlpConfig::new(
        4,
        &[(6, Tanh), (5, Sigmoid), (3, Linear)],
        Init::GlorotUniform,
    );
    check_gradients(config, 7, 1e-2, 2e-4);
    // With ReLU a step must not cross the kink, hence a smaller step (and a
    // tolerance for its larger rounding noise).
    check_gradients(
        MlpConfig::new(3, &[(4, Relu), (2, Tanh)], Init::TorchDefault),
        1,
        1e-3,
        5e-4,
    );
    check_gradients(MlpConfig::paper_fall(), 3, 1e-3, 5e-4);
    // The batched (GEMM) path with ReLU hidden layers, as the tuned DQN.
    let relu = MlpConfig::new(
        4,
        &[(16, Relu), (16, Relu), (2, Linear)],
        Init::TorchDefault,
    );
    check_gradients(relu, 8, 1e-3, 5e-4);
}

#[test]
fn the_papers_three_shapes() {
    let shapes = |c: MlpConfig| {
        (
            c.inputs,
            c.layers
                .iter()
                .map(|l| (l.units, l.activation))
                .collect::<Vec<_>>(),
        )
    };
    use Activation::*;
    assert_eq!(
        shapes(MlpConfig::paper_pose()),
        (4, vec![(165, Tanh), (120, Tanh), (20, Linear)])
    );
    assert_eq!(
        shapes(MlpConfig::paper_walk()),
        (11, vec![(150, Tanh), (120, Tanh), (12, Relu)])
    );
    assert_eq!(
        shapes(MlpConfig::paper_fall()),
        (10, vec![(12, Relu), (8, Sigmoid), (1, Sigmoid)])
    );
}

#[test]
fn weights_round_trip_bit_for_bit_and_mismatches_are_named() {
    let dir = std::env::temp_dir().join(format!("gait-learn-nn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("pose.safetensors");
    let net = Mlp::new(
        MlpConfig::paper_pose(),
        &mut rand_chacha::ChaCha8Rng::seed_from_u64(1),
    )
    .unwrap();
    save_mlp(&path, &net).unwrap();
    assert_eq!(
        load_mlp(&path, Some(&MlpConfig::paper_pose())).unwrap(),
        net
    );

    // Expected another architecture: refused, naming the sidecar.
    let err = load_mlp(&path, Some(&MlpConfig::paper_walk())).unwrap_err();
    assert!(
        matches!(&err, NnError::Mismatch { file, .. } if file.ends_with("pose.json")),
        "{err}"
    );

    // A sidecar that does not match the tensors: the tensor and both shapes named.
    let mut other = MlpConfig::paper_pose();
    other.layers[0].units = 160;
    std::fs::write(
        dir.join("pose.json"),
        serde_json::to_string(&other).unwrap(),
    )
    .unwrap();
    let err = load_mlp(&path, None).unwrap_err().to_string();
    assert!(
        err.contains("layers.0.weight") && err.contains("[4, 165]") && err.contains("[4, 160]"),
        "{err}"
    );

    // A truncated weights file.
    save_mlp(&path, &net).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let err = load_mlp(&path, None).unwrap_err().to_string();
    assert!(err.contains("pose.safetensors"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
