//! `BoxPolicy::to_onnx`: the file read back by a small ONNX reader and
//! evaluator written here (protobuf wire format, the nine operators the
//! export uses, exact `tanh` and sigmoid) acts as `BoxPolicy::act` does.

use std::collections::HashMap;

use gait_learn::nn::{Activation, Init, Mlp, MlpConfig, Network};
use gait_learn::{BoxPolicy, OBS_CLIP};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One protobuf field: its number and its value (a varint or the bytes of a
/// length-delimited field; the export writes no other wire type).
enum Field<'a> {
    Int(u64),
    Bytes(&'a [u8]),
}

fn varint(b: &[u8], at: &mut usize) -> u64 {
    let mut v = 0u64;
    for shift in (0..64).step_by(7) {
        let byte = b[*at];
        *at += 1;
        v |= u64::from(byte & 0x7f) << shift;
        if byte < 0x80 {
            break;
        }
    }
    v
}

fn fields(b: &[u8]) -> Vec<(u32, Field<'_>)> {
    let mut at = 0;
    let mut out = Vec::new();
    while at < b.len() {
        let key = varint(b, &mut at);
        let (field, wire) = ((key >> 3) as u32, key & 7);
        match wire {
            0 => out.push((field, Field::Int(varint(b, &mut at)))),
            2 => {
                let len = varint(b, &mut at) as usize;
                out.push((field, Field::Bytes(&b[at..at + len])));
                at += len;
            }
            _ => panic!("wire type {wire} is not written by the export"),
        }
    }
    out
}

fn bytes_of(b: &[u8], field: u32) -> Vec<&[u8]> {
    fields(b)
        .into_iter()
        .filter_map(|(f, v)| match v {
            Field::Bytes(x) if f == field => Some(x),
            _ => None,
        })
        .collect()
}

fn text(b: &[u8], field: u32) -> String {
    bytes_of(b, field)
        .first()
        .map(|x| String::from_utf8(x.to_vec()).unwrap())
        .unwrap_or_default()
}

/// A tensor: its shape and values.
#[derive(Clone, Debug)]
struct Tensor {
    dims: Vec<usize>,
    data: Vec<f32>,
}

/// An ONNX model as far as the evaluator needs it.
struct Model {
    opset: u64,
    nodes: Vec<(String, Vec<String>, String)>,
    values: HashMap<String, Tensor>,
    /// Graph inputs and outputs: name and feature width (the batch is `N`).
    input: (String, usize),
    output: (String, usize),
}

fn value_info(b: &[u8]) -> (String, usize) {
    let ty = bytes_of(b, 2)[0];
    let tensor = bytes_of(ty, 1)[0];
    let shape = bytes_of(tensor, 2)[0];
    let dims = bytes_of(shape, 1);
    assert_eq!(dims.len(), 2, "[N, width]");
    assert_eq!(text(dims[0], 2), "N", "a batch dimension");
    let width = fields(dims[1])
        .into_iter()
        .find_map(|(f, v)| match v {
            Field::Int(w) if f == 1 => Some(w as usize),
            _ => None,
        })
        .unwrap();
    (text(b, 1), width)
}

fn parse(model: &[u8]) -> Model {
    let graph = bytes_of(model, 7)[0];
    let opset = bytes_of(model, 8)[0];
    let opset = fields(opset)
        .into_iter()
        .find_map(|(f, v)| match v {
            Field::Int(x) if f == 2 => Some(x),
            _ => None,
        })
        .unwrap();
    let nodes = bytes_of(graph, 1)
        .into_iter()
        .map(|n| {
            let inputs = bytes_of(n, 1)
                .iter()
                .map(|x| String::from_utf8(x.to_vec()).unwrap())
                .collect();
            (text(n, 4), inputs, text(n, 2))
        })
        .collect();
    let mut values = HashMap::new();
    for t in bytes_of(graph, 5) {
        let mut dims = Vec::new();
        for (f, v) in fields(t) {
            match (f, v) {
                (1, Field::Int(d)) => dims.push(d as usize),
                (2, Field::Int(ty)) => assert_eq!(ty, 1, "FLOAT"),
                _ => {}
            }
        }
        let raw = bytes_of(t, 9)[0];
        let data: Vec<f32> = raw
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(data.len(), dims.iter().product::<usize>());
        values.insert(text(t, 8), Tensor { dims, data });
    }
    Model {
        opset,
        nodes,
        values,
        input: value_info(bytes_of(graph, 11)[0]),
        output: value_info(bytes_of(graph, 12)[0]),
    }
}

/// `a op b` with `b` broadcast over `a`'s rows (a scalar, a row, or the same shape).
fn broadcast(a: &Tensor, b: &Tensor, op: impl Fn(f32, f32) -> f32) -> Tensor {
    let width = *a.dims.last().unwrap();
    let data = a
        .data
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            let y = match b.data.len() {
                1 => b.data[0],
                n if n == width => b.data[i % width],
                _ => b.data[i],
            };
            op(x, y)
        })
        .collect();
    Tensor {
        dims: a.dims.clone(),
        data,
    }
}

fn map(a: &Tensor, f: impl Fn(f32) -> f32) -> Tensor {
    Tensor {
        dims: a.dims.clone(),
        data: a.data.iter().map(|&x| f(x)).collect(),
    }
}

/// Runs `model` on a batch of observations (`rows x width`).
fn run(model: &Model, observations: &[f32]) -> Vec<f32> {
    let width = model.input.1;
    let mut values = model.values.clone();
    values.insert(
        model.input.0.clone(),
        Tensor {
            dims: vec![observations.len() / width, width],
            data: observations.to_vec(),
        },
    );
    for (op, inputs, out) in &model.nodes {
        let arg = |k: usize| &values[&inputs[k]];
        let y = match op.as_str() {
            "Sub" => broadcast(arg(0), arg(1), |x, y| x - y),
            "Div" => broadcast(arg(0), arg(1), |x, y| x / y),
            "Max" => broadcast(arg(0), arg(1), f32::max),
            "Min" => broadcast(arg(0), arg(1), f32::min),
            "Clip" => {
                let (lo, hi) = (arg(1), arg(2));
                assert!(
                    lo.dims.is_empty() && hi.dims.is_empty(),
                    "opset 13: scalar bounds"
                );
                map(arg(0), |x| x.max(lo.data[0]).min(hi.data[0]))
            }
            "Tanh" => map(arg(0), f32::tanh),
            "Relu" => map(arg(0), |x| x.max(0.0)),
            "Sigmoid" => map(arg(0), |x| 1.0 / (1.0 + (-x).exp())),
            "Gemm" => {
                let (x, w, b) = (arg(0), arg(1), arg(2));
                let (rows, k, n) = (x.dims[0], w.dims[0], w.dims[1]);
                assert_eq!(x.dims[1], k);
                let mut data = vec![0.0; rows * n];
                for r in 0..rows {
                    for j in 0..n {
                        let dot: f64 = (0..k)
                            .map(|i| f64::from(x.data[r * k + i]) * f64::from(w.data[i * n + j]))
                            .sum();
                        data[r * n + j] = (dot + f64::from(b.data[j])) as f32;
                    }
                }
                Tensor {
                    dims: vec![rows, n],
                    data,
                }
            }
            other => panic!("operator {other} is not one the export writes"),
        };
        values.insert(out.clone(), y);
    }
    let y = &values[&model.output.0];
    assert_eq!(y.dims[1], model.output.1);
    y.data.clone()
}

fn policy(seed: u64, hidden: Activation, inputs: usize, outputs: usize) -> BoxPolicy {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let config = MlpConfig::new(
        inputs,
        &[(16, hidden), (12, hidden), (outputs, Activation::Linear)],
        Init::TorchDefault,
    );
    let net = Mlp::new(config, &mut rng).unwrap();
    let mean = (0..inputs).map(|_| rng.random_range(-2.0..2.0)).collect();
    let std = (0..inputs).map(|_| rng.random_range(0.05..3.0)).collect();
    // A box narrow enough that some actions are clipped, on both sides.
    let low = (0..outputs)
        .map(|_| rng.random_range(-0.3..-0.01))
        .collect();
    let high = (0..outputs).map(|_| rng.random_range(0.01..0.3)).collect();
    BoxPolicy::new(net, (mean, std), (low, high))
}

#[test]
fn the_onnx_graph_acts_as_the_policy_for_random_observations() {
    for (seed, hidden) in [
        (1, Activation::Tanh),
        (2, Activation::Relu),
        (3, Activation::Sigmoid),
    ] {
        let (n, m) = (53, 11);
        let mut policy = policy(seed, hidden, n, m);
        let model = parse(&policy.to_onnx("test"));
        assert_eq!(model.opset, 13);
        assert_eq!(model.input, (BoxPolicy::ONNX_INPUT.to_owned(), n));
        assert_eq!(model.output, (BoxPolicy::ONNX_OUTPUT.to_owned(), m));

        let mut rng = ChaCha8Rng::seed_from_u64(seed + 100);
        let rows = 200;
        // Observations around the normaliser's mean, with some far enough out
        // (50 standard deviations) that the ±OBS_CLIP clip is exercised.
        let (mean, std) = policy.obs_normalizer();
        let (mean, std) = (mean.to_vec(), std.to_vec());
        let observations: Vec<f32> = (0..rows * n)
            .map(|i| {
                let z = if rng.random_bool(0.1) { 50.0 } else { 3.0 };
                mean[i % n] + std[i % n] * rng.random_range(-z..z)
            })
            .collect();
        let onnx = run(&model, &observations);
        let (low, high) = policy.action_bounds();
        let (low, high) = (low.to_vec(), high.to_vec());
        let (mut worst, mut clipped) = (0f32, 0);
        for (r, obs) in observations.chunks(n).enumerate() {
            let ours = policy.act(obs);
            for (j, (&a, &b)) in ours.iter().zip(&onnx[r * m..(r + 1) * m]).enumerate() {
                worst = worst.max((a - b).abs());
                if a == low[j] || a == high[j] {
                    clipped += 1;
                    assert_eq!(a, b, "a clipped action is the box's bound exactly");
                }
            }
        }
        assert!(worst <= 1e-5, "{hidden:?}: |onnx - act| up to {worst}");
        assert!(
            clipped > 0 && clipped < rows * m,
            "{hidden:?}: {clipped} of {} clipped",
            rows * m
        );
    }
}

#[test]
fn the_normalised_observation_is_clipped_as_the_policy_clips_it() {
    // A linear network of one input: its action is proportional to the
    // normalised observation, so the clip shows in the action.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let config = MlpConfig::new(1, &[(1, Activation::Linear)], Init::TorchDefault);
    let mut net = Mlp::new(config, &mut rng).unwrap();
    net.params_mut().copy_from_slice(&[1.0, 0.0]);
    let mut policy = BoxPolicy::new(net, (vec![1.0], vec![0.5]), (vec![-100.0], vec![100.0]));
    let model = parse(&policy.to_onnx("test"));
    for o in [1.0f32, 2.0, 1e3, -1e3, 6.0, -4.0] {
        let want = ((o - 1.0) / 0.5).clamp(-OBS_CLIP, OBS_CLIP);
        assert_eq!(policy.act(&[o]), vec![want]);
        assert_eq!(run(&model, &[o]), vec![want], "observation {o}");
    }
}

#[test]
fn save_onnx_writes_the_graph_and_names_a_bad_path() {
    let policy = policy(4, Activation::Tanh, 5, 2);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("walker.onnx");
    policy.save_onnx(&path, "doc").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), policy.to_onnx("doc"));
    let bad = dir.path().join("nowhere/walker.onnx");
    let err = policy.save_onnx(&bad, "doc").unwrap_err().to_string();
    assert!(err.contains("nowhere"), "{err}");
}
