//! Weights as safetensors with a JSON config sidecar.
//!
//! `net.safetensors` holds `layers.{l}.weight` (`in x out`, f32) and
//! `layers.{l}.bias` (`out`); `net.json` holds the [`MlpConfig`]. Loading
//! builds the expected shapes from the sidecar and names every mismatch.

use std::path::{Path, PathBuf};

use super::{Mlp, MlpConfig, Network};
use crate::NnError;
use crate::store::{TensorReader, TensorWriter, write_atomic};

/// The config sidecar of a weights file: same name, extension `json`.
pub fn sidecar_path(weights: &Path) -> PathBuf {
    weights.with_extension("json")
}

/// Adds the MLP's tensors under `prefix` (e.g. `"q_network."`).
pub(crate) fn write_mlp(w: &mut TensorWriter, prefix: &str, mlp: &Mlp) {
    for (l, (fan_in, fan_out)) in mlp.config().shapes().into_iter().enumerate() {
        let (weight, bias) = mlp.layer(l);
        w.f32(
            &format!("{prefix}layers.{l}.weight"),
            &[fan_in, fan_out],
            weight,
        );
        w.f32(&format!("{prefix}layers.{l}.bias"), &[fan_out], bias);
    }
}

/// Reads an MLP of configuration `config` from tensors under `prefix`; a weight that
/// is not finite is refused.
pub(crate) fn read_mlp(
    r: &TensorReader<'_>,
    prefix: &str,
    config: &MlpConfig,
) -> Result<Mlp, String> {
    let mut params = Vec::with_capacity(config.n_params());
    for (l, (fan_in, fan_out)) in config.shapes().into_iter().enumerate() {
        let (weight, bias) = (
            format!("{prefix}layers.{l}.weight"),
            format!("{prefix}layers.{l}.bias"),
        );
        params.extend(r.finite_f32(&weight, &[fan_in, fan_out])?);
        params.extend(r.finite_f32(&bias, &[fan_out])?);
    }
    Mlp::from_params(config.clone(), params).map_err(|e| e.to_string())
}

/// Saves `mlp` to `path` (safetensors) and its config to [`sidecar_path`],
/// each atomically.
pub fn save_mlp(path: &Path, mlp: &Mlp) -> Result<(), NnError> {
    let mut w = TensorWriter::default();
    write_mlp(&mut w, "", mlp);
    w.meta("format", "gaitlab-mlp-1");
    let bytes = w.to_bytes().map_err(|what| NnError::Mismatch {
        file: path.into(),
        what,
    })?;
    let io = |file: PathBuf| move |source| NnError::Io { file, source };
    let config =
        serde_json::to_string_pretty(mlp.config()).expect("an MlpConfig always serialises");
    let sidecar = sidecar_path(path);
    write_atomic(&sidecar, config.as_bytes()).map_err(io(sidecar.clone()))?;
    write_atomic(path, &bytes).map_err(io(path.into()))?;
    debug_assert_eq!(mlp.params().len(), mlp.config().n_params());
    Ok(())
}

/// Loads an MLP saved by [`save_mlp`]; if `expected` is given, the sidecar's
/// configuration must equal it. Every mismatch names the file and the tensor.
pub fn load_mlp(path: &Path, expected: Option<&MlpConfig>) -> Result<Mlp, NnError> {
    let sidecar = sidecar_path(path);
    let text = std::fs::read_to_string(&sidecar).map_err(|source| NnError::Io {
        file: sidecar.clone(),
        source,
    })?;
    let config: MlpConfig = serde_json::from_str(&text).map_err(|e| NnError::Mismatch {
        file: sidecar.clone(),
        what: format!("bad MLP config: {e}"),
    })?;
    if let Some(expected) = expected
        && &config != expected
    {
        let what = format!("configuration {config:?} differs from the expected {expected:?}");
        return Err(NnError::Mismatch {
            file: sidecar,
            what,
        });
    }
    config.validate()?;
    let bytes = std::fs::read(path).map_err(|source| NnError::Io {
        file: path.into(),
        source,
    })?;
    let mismatch = |what| NnError::Mismatch {
        file: path.into(),
        what,
    };
    let reader = TensorReader::parse(&bytes).map_err(mismatch)?;
    read_mlp(&reader, "", &config).map_err(mismatch)
}
