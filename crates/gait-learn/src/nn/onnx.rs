//! An MLP as an ONNX model, for robot runtimes (onnxruntime and the like).
//!
//! The graph is one `Gemm` per layer (`x · W + b`, W stored `in x out` as
//! gaitlab keeps it) followed by the layer's activation node (`Tanh`,
//! `Relu`, `Sigmoid`; none for linear), opset 13, with a batch dimension
//! `N`: input `state` `[N, inputs]`, output `q` `[N, outputs]` (the name is
//! a parameter); a [`BoxPolicy`] is one graph from the raw observation to
//! the action in its box (`BoxPolicy::to_onnx`: input `observation`, output
//! `action`, the normaliser and both clips as nodes). gaitlab's tanh is a polynomial within 2e-7 of the exact one
//! that ONNX runtimes compute, so the exported model agrees to about 1e-6.
//!
//! The protobuf encoding is written here: the five ONNX messages this needs
//! take a few dozen lines of the wire format (varints and length-prefixed
//! fields), where a protobuf library would need the ONNX schema compiled by
//! `protoc`, which the build machine does not have. Field numbers are those
//! of `onnx.proto` (ONNX 1.x).

use std::path::Path;

use super::{Activation, Mlp, Network};
use crate::store::write_atomic;
use crate::{BoxPolicy, NnError, OBS_CLIP};

/// A protobuf message being written.
#[derive(Default)]
struct Message(Vec<u8>);

impl Message {
    fn varint(&mut self, mut v: u64) {
        while v >= 0x80 {
            self.0.push((v as u8) | 0x80);
            v >>= 7;
        }
        self.0.push(v as u8);
    }

    fn key(&mut self, field: u32, wire: u8) {
        self.varint(u64::from(field) << 3 | u64::from(wire));
    }

    /// A varint field (int32, int64, enum).
    fn int(&mut self, field: u32, v: i64) -> &mut Self {
        self.key(field, 0);
        self.varint(v as u64);
        self
    }

    /// A length-delimited field (bytes, string, message).
    fn bytes(&mut self, field: u32, b: &[u8]) -> &mut Self {
        self.key(field, 2);
        self.varint(b.len() as u64);
        self.0.extend_from_slice(b);
        self
    }

    fn text(&mut self, field: u32, s: &str) -> &mut Self {
        self.bytes(field, s.as_bytes())
    }

    fn message(&mut self, field: u32, m: &Message) -> &mut Self {
        self.bytes(field, &m.0)
    }
}

/// `TensorProto.DataType.FLOAT`.
const FLOAT: i64 = 1;

/// A float tensor `[N, width]` (ValueInfoProto with its TypeProto).
fn value_info(name: &str, width: usize) -> Message {
    let mut batch = Message::default();
    batch.text(2, "N"); // Dimension.dim_param
    let mut features = Message::default();
    features.int(1, width as i64); // Dimension.dim_value
    let mut shape = Message::default();
    shape.message(1, &batch).message(1, &features); // TensorShapeProto.dim
    let mut tensor = Message::default();
    tensor.int(1, FLOAT).message(2, &shape); // TypeProto.Tensor: elem_type, shape
    let mut ty = Message::default();
    ty.message(1, &tensor); // TypeProto.tensor_type
    let mut info = Message::default();
    info.text(1, name).message(2, &ty); // ValueInfoProto: name, type
    info
}

/// A float initializer (TensorProto: dims, data_type, name, raw_data).
fn initializer(name: &str, dims: &[usize], data: &[f32]) -> Message {
    let mut t = Message::default();
    for &d in dims {
        t.int(1, d as i64);
    }
    t.int(2, FLOAT).text(8, name);
    let raw: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
    t.bytes(9, &raw);
    t
}

/// A node (NodeProto: input, output, name, op_type).
fn node(op: &str, inputs: &[&str], output: &str, name: &str) -> Message {
    let mut n = Message::default();
    for i in inputs {
        n.text(1, i);
    }
    n.text(2, output).text(3, name).text(4, op);
    n
}

/// Appends `mlp`'s layers to `graph`: its nodes from the value `input` to the
/// value `output`, and its weights as initializers (`{prefix}layers.{l}.weight`,
/// `.bias`).
fn mlp_nodes(graph: &mut Message, mlp: &Mlp, input: &str, output: &str, prefix: &str) {
    let config = mlp.config();
    let shapes = config.shapes();
    let mut x = input.to_owned();
    for (l, (&(fan_in, fan_out), layer)) in shapes.iter().zip(&config.layers).enumerate() {
        let last = l + 1 == shapes.len();
        let (w, b) = mlp.layer(l);
        let (wn, bn) = (
            format!("{prefix}layers.{l}.weight"),
            format!("{prefix}layers.{l}.bias"),
        );
        let act = match layer.activation {
            Activation::Tanh => Some("Tanh"),
            Activation::Relu => Some("Relu"),
            Activation::Sigmoid => Some("Sigmoid"),
            Activation::Linear => None,
        };
        let gemm_out = if last && act.is_none() {
            output.to_owned()
        } else {
            format!("{prefix}layers.{l}.linear")
        };
        graph.message(
            1,
            &node(
                "Gemm",
                &[&x, &wn, &bn],
                &gemm_out,
                &format!("{prefix}layer{l}_gemm"),
            ),
        );
        x = gemm_out;
        if let Some(op) = act {
            let out = if last {
                output.to_owned()
            } else {
                format!("{prefix}layers.{l}.out")
            };
            let name = format!("{prefix}layer{l}_{}", op.to_lowercase());
            graph.message(1, &node(op, &[&x], &out, &name));
            x = out;
        }
        graph.message(5, &initializer(&wn, &[fan_in, fan_out], w));
        graph.message(5, &initializer(&bn, &[fan_out], b));
    }
}

/// The model (ModelProto) of `graph`, opset 13, with `doc` as its description.
fn model(graph: &Message, doc: &str) -> Vec<u8> {
    let mut opset = Message::default();
    opset.text(1, "").int(2, 13); // OperatorSetIdProto: domain (default), version
    let mut model = Message::default();
    model
        .int(1, 8) // ir_version 8 (ONNX 1.10+)
        .text(2, "gaitlab")
        .text(3, env!("CARGO_PKG_VERSION"))
        .text(6, doc) // doc_string
        .message(7, graph)
        .message(8, &opset);
    model.0
}

/// The ONNX model of `mlp`: input `state`, output `output`; `doc` goes into
/// the model's description.
pub fn to_onnx(mlp: &Mlp, output: &str, doc: &str) -> Vec<u8> {
    let mut graph = Message::default();
    mlp_nodes(&mut graph, mlp, "state", output, "");
    graph.text(2, "gaitlab_mlp");
    graph.message(11, &value_info("state", mlp.n_inputs()));
    graph.message(12, &value_info(output, mlp.n_outputs()));
    model(&graph, doc)
}

// A box policy's graph is written here rather than in `box_policy.rs` because
// the protobuf writer above is private to this module.
impl BoxPolicy {
    /// The name of the ONNX graph's input: the raw observation `[N, inputs]`.
    pub const ONNX_INPUT: &'static str = "observation";
    /// The name of the ONNX graph's output: the action in its box `[N, outputs]`.
    pub const ONNX_OUTPUT: &'static str = "action";

    /// The ONNX model of the whole policy, from the raw observation to the
    /// action in its box, with the normaliser folded in as nodes of its own
    /// (opset 13; `doc` goes into the model's description):
    ///
    /// ```text
    /// observation [N, n] -> Sub obs_mean -> Div obs_std -> Clip ±OBS_CLIP
    ///   -> Gemm (+ activation) per layer -> Max action_low -> Min action_high -> action [N, m]
    /// ```
    ///
    /// Sub and Div (rather than the normaliser folded into the first layer's
    /// weights) keep the normalisation and its clip the same f32 operations as
    /// [`BoxPolicy::act`]'s, so the graph differs from `act` only by the
    /// network's summation order and gaitlab's polynomial tanh (about 1e-6).
    ///
    /// Limitation: a NaN observation gives a NaN action here, where `act` gives
    /// the box's middle; a runtime should refuse non-finite sensor readings.
    pub fn to_onnx(&self, doc: &str) -> Vec<u8> {
        let (mean, std) = self.obs_normalizer();
        let (low, high) = self.action_bounds();
        let (n, m) = (mean.len(), low.len());
        let mut graph = Message::default();
        let (input, output) = (Self::ONNX_INPUT, Self::ONNX_OUTPUT);
        let steps: [(&str, &[&str], &str); 3] = [
            ("Sub", &[input, "obs_mean"], "obs.centred"),
            ("Div", &["obs.centred", "obs_std"], "obs.scaled"),
            (
                "Clip",
                &["obs.scaled", "obs_clip_low", "obs_clip_high"],
                "obs.normalised",
            ),
        ];
        for (op, inputs, out) in steps {
            graph.message(
                1,
                &node(op, inputs, out, &format!("{out}_{}", op.to_lowercase())),
            );
        }
        mlp_nodes(
            &mut graph,
            self.network(),
            "obs.normalised",
            "action.raw",
            "policy.",
        );
        // `f32::clamp(a, low, high)` is `min(max(a, low), high)` for low <= high.
        graph.message(
            1,
            &node(
                "Max",
                &["action.raw", "action_low"],
                "action.above_low",
                "action_max_low",
            ),
        );
        graph.message(
            1,
            &node(
                "Min",
                &["action.above_low", "action_high"],
                output,
                "action_min_high",
            ),
        );
        graph.message(5, &initializer("obs_mean", &[n], mean));
        graph.message(5, &initializer("obs_std", &[n], std));
        // Opset 13's Clip takes its bounds as scalars (rank-0 tensors).
        graph.message(5, &initializer("obs_clip_low", &[], &[-OBS_CLIP]));
        graph.message(5, &initializer("obs_clip_high", &[], &[OBS_CLIP]));
        graph.message(5, &initializer("action_low", &[m], low));
        graph.message(5, &initializer("action_high", &[m], high));
        graph.text(2, "gaitlab_box_policy");
        graph.message(11, &value_info(input, n));
        graph.message(12, &value_info(output, m));
        model(&graph, doc)
    }
}

/// Writes [`to_onnx`] of `mlp` to `path`, atomically.
pub fn save_onnx(path: &Path, mlp: &Mlp, output: &str, doc: &str) -> Result<(), NnError> {
    write_atomic(path, &to_onnx(mlp, output, doc)).map_err(|source| NnError::Io {
        file: path.into(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::{Init, MlpConfig};

    #[test]
    fn varints_are_little_endian_groups_of_seven_bits() {
        let mut m = Message::default();
        m.varint(1);
        m.varint(300);
        m.varint(u64::MAX);
        assert_eq!(&m.0[..3], &[0x01, 0xAC, 0x02]);
        assert_eq!(m.0.len(), 3 + 10);
    }

    #[test]
    fn the_model_holds_every_weight_and_a_node_per_operation() {
        let config = MlpConfig::new(
            4,
            &[(5, Activation::Tanh), (3, Activation::Linear)],
            Init::GlorotUniform,
        );
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
        let mlp = Mlp::new(config, &mut rng).unwrap();
        let bytes = to_onnx(&mlp, "q", "test");
        // Every parameter's bytes appear in the file, in order per tensor.
        for l in 0..2 {
            let (w, b) = mlp.layer(l);
            for t in [w, b] {
                let raw: Vec<u8> = t.iter().flat_map(|v| v.to_le_bytes()).collect();
                assert!(bytes.windows(raw.len()).any(|x| x == raw.as_slice()));
            }
        }
        let count = |s: &str| {
            bytes
                .windows(s.len())
                .filter(|x| *x == s.as_bytes())
                .count()
        };
        assert_eq!(count("Gemm"), 2);
        assert_eq!(count("Tanh"), 1);
        assert_eq!(count("layer1_gemm"), 1);
    }
}
