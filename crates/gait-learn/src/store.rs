//! Tensor files: safetensors written atomically, read with checked shapes.
//!
//! Used for network weights and for DQN checkpoints. Values are stored as
//! raw little-endian bytes, so that a reload is bit-exact.

use std::collections::HashMap;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use safetensors::tensor::TensorView;
use safetensors::{Dtype, SafeTensors};

/// Tensors collected for one file, plus string metadata.
#[derive(Default)]
pub(crate) struct TensorWriter {
    tensors: Vec<(String, Dtype, Vec<usize>, Vec<u8>)>,
    metadata: HashMap<String, String>,
}

impl TensorWriter {
    pub fn f32(&mut self, name: &str, shape: &[usize], data: &[f32]) -> &mut Self {
        let bytes = data.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.tensors
            .push((name.into(), Dtype::F32, shape.to_vec(), bytes));
        self
    }

    pub fn f64(&mut self, name: &str, data: &[f64]) -> &mut Self {
        let bytes = data.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.tensors
            .push((name.into(), Dtype::F64, vec![data.len()], bytes));
        self
    }

    pub fn u32(&mut self, name: &str, data: &[u32]) -> &mut Self {
        let bytes = data.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.tensors
            .push((name.into(), Dtype::U32, vec![data.len()], bytes));
        self
    }

    pub fn u8(&mut self, name: &str, data: &[u8]) -> &mut Self {
        self.tensors
            .push((name.into(), Dtype::U8, vec![data.len()], data.to_vec()));
        self
    }

    pub fn meta(&mut self, key: &str, value: impl Into<String>) -> &mut Self {
        self.metadata.insert(key.into(), value.into());
        self
    }

    pub fn to_bytes(&self) -> Result<Vec<u8>, String> {
        let views = self
            .tensors
            .iter()
            .map(|(name, dtype, shape, data)| {
                TensorView::new(*dtype, shape.clone(), data).map(|v| (name.clone(), v))
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| e.to_string())?;
        safetensors::serialize(views, Some(self.metadata.clone())).map_err(|e| e.to_string())
    }
}

/// Writes `bytes` to `path` through a temporary file in the same directory and
/// a rename, so that `path` is never half written. The temporary file's name holds
/// the process id, so that two processes never write the same one, and it is removed
/// if the write fails.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".{}.tmp", std::process::id()));
    let tmp = PathBuf::from(tmp);
    let written = (|| {
        let mut file = fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if written.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    written
}

/// A parsed tensor file with checked accessors; errors are plain strings that
/// callers wrap with the file name.
pub(crate) struct TensorReader<'a> {
    file: SafeTensors<'a>,
    metadata: HashMap<String, String>,
}

impl<'a> TensorReader<'a> {
    pub fn parse(bytes: &'a [u8]) -> Result<Self, String> {
        let (_, meta) = SafeTensors::read_metadata(bytes)
            .map_err(|e| format!("not a safetensors file ({e})"))?;
        let metadata = meta.metadata().clone().unwrap_or_default();
        let file =
            SafeTensors::deserialize(bytes).map_err(|e| format!("not a safetensors file ({e})"))?;
        Ok(Self { file, metadata })
    }

    pub fn meta(&self, key: &str) -> Result<&str, String> {
        self.metadata
            .get(key)
            .map(String::as_str)
            .ok_or_else(|| format!("metadata `{key}` is missing"))
    }

    fn raw(&self, name: &str, dtype: Dtype, shape: Option<&[usize]>) -> Result<&'a [u8], String> {
        let view = self
            .file
            .tensor(name)
            .map_err(|_| format!("tensor `{name}` is missing"))?;
        if view.dtype() != dtype {
            return Err(format!(
                "tensor `{name}` has dtype {:?}, expected {dtype:?}",
                view.dtype()
            ));
        }
        if let Some(shape) = shape
            && view.shape() != shape
        {
            return Err(format!(
                "tensor `{name}` has shape {:?}, expected {shape:?}",
                view.shape()
            ));
        }
        Ok(view.data())
    }

    pub fn f32(&self, name: &str, shape: &[usize]) -> Result<Vec<f32>, String> {
        let raw = self.raw(name, Dtype::F32, Some(shape))?;
        Ok(raw
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
            .collect())
    }

    pub fn f64(&self, name: &str, len: usize) -> Result<Vec<f64>, String> {
        let raw = self.raw(name, Dtype::F64, Some(&[len]))?;
        Ok(raw
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
            .collect())
    }

    pub fn u32(&self, name: &str, len: usize) -> Result<Vec<u32>, String> {
        let raw = self.raw(name, Dtype::U32, Some(&[len]))?;
        Ok(raw
            .chunks_exact(4)
            .map(|b| u32::from_le_bytes(b.try_into().unwrap()))
            .collect())
    }

    /// A 1-D `u32` tensor of any length.
    pub fn u32_any(&self, name: &str) -> Result<Vec<u32>, String> {
        let raw = self.raw(name, Dtype::U32, None)?;
        Ok(raw
            .chunks_exact(4)
            .map(|b| u32::from_le_bytes(b.try_into().unwrap()))
            .collect())
    }

    pub fn u8(&self, name: &str, len: usize) -> Result<Vec<u8>, String> {
        Ok(self.raw(name, Dtype::U8, Some(&[len]))?.to_vec())
    }
}
