//! Tensor files: safetensors written atomically, read with checked shapes.
//!
//! Used for network weights and for DQN checkpoints. Values are stored as
//! raw little-endian bytes, so that a reload is bit-exact.
//!
//! The metadata goes into the header as one key, [`METADATA_KEY`], whose value is a
//! JSON object in key order: safetensors writes its metadata map in the order a hash
//! map iterates, which differs from process to process, so that identical runs would
//! write files that differ in bytes. The object carries a CRC-32 ([`CHECKSUM_KEY`]) of
//! every tensor (name, type, shape, bytes) and of the other metadata: a file with a
//! flipped byte anywhere in its data is refused. Files written before carry their
//! keys one by one and no checksum; they are read as they are.

use std::collections::{BTreeMap, HashMap};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use safetensors::tensor::TensorView;
use safetensors::{Dtype, SafeTensors};

/// Tensors collected for one file, plus string metadata.
#[derive(Default)]
pub(crate) struct TensorWriter {
    tensors: Vec<(String, Dtype, Vec<usize>, Vec<u8>)>,
    metadata: BTreeMap<String, String>,
}

/// The one header metadata key whose value holds all of a file's metadata.
pub(crate) const METADATA_KEY: &str = "gaitlab";
/// The checksum's key inside it.
pub(crate) const CHECKSUM_KEY: &str = "crc32";

/// The CRC-32 of a file's metadata (without the checksum) and its tensors, in name
/// order, as hex.
fn checksum<'t>(
    metadata: &BTreeMap<String, String>,
    tensors: impl Iterator<Item = (&'t str, Dtype, &'t [usize], &'t [u8])>,
) -> String {
    let mut hasher = crc32fast::Hasher::new();
    for (k, v) in metadata.iter().filter(|(k, _)| *k != CHECKSUM_KEY) {
        hasher.update(&(k.len() as u64).to_le_bytes());
        hasher.update(k.as_bytes());
        hasher.update(&(v.len() as u64).to_le_bytes());
        hasher.update(v.as_bytes());
    }
    let mut tensors: Vec<_> = tensors.collect();
    tensors.sort_by(|a, b| a.0.cmp(b.0));
    for (name, dtype, shape, data) in tensors {
        hasher.update(&(name.len() as u64).to_le_bytes());
        hasher.update(name.as_bytes());
        hasher.update(format!("{dtype:?}").as_bytes());
        for d in shape {
            hasher.update(&(*d as u64).to_le_bytes());
        }
        hasher.update(&(data.len() as u64).to_le_bytes());
        hasher.update(data);
    }
    format!("{:08x}", hasher.finalize())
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
        let mut metadata = self.metadata.clone();
        let sum = checksum(
            &metadata,
            self.tensors
                .iter()
                .map(|(n, d, s, b)| (n.as_str(), *d, s.as_slice(), b.as_slice())),
        );
        metadata.insert(CHECKSUM_KEY.into(), sum);
        let json = serde_json::to_string(&metadata).map_err(|e| e.to_string())?;
        let header = HashMap::from([(METADATA_KEY.to_owned(), json)]);
        safetensors::serialize(views, Some(header)).map_err(|e| e.to_string())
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

/// `Ok` if every value of the tensor `name` is finite, else the first that is not.
fn finite<T: Copy + std::fmt::Display>(
    name: &str,
    values: &[T],
    is_finite: impl Fn(T) -> bool,
) -> Result<(), String> {
    match values.iter().position(|&x| !is_finite(x)) {
        None => Ok(()),
        Some(i) => Err(format!(
            "tensor `{name}` holds {} at index {i}; only finite values are read back",
            values[i]
        )),
    }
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
        let mut metadata = meta.metadata().clone().unwrap_or_default();
        let file =
            SafeTensors::deserialize(bytes).map_err(|e| format!("not a safetensors file ({e})"))?;
        if let Some(json) = metadata.remove(METADATA_KEY) {
            let inner: BTreeMap<String, String> = serde_json::from_str(&json)
                .map_err(|e| format!("metadata `{METADATA_KEY}` unreadable ({e})"))?;
            let stored = inner
                .get(CHECKSUM_KEY)
                .ok_or_else(|| format!("metadata `{CHECKSUM_KEY}` is missing"))?;
            let tensors = file.tensors();
            let computed = checksum(
                &inner,
                tensors
                    .iter()
                    .map(|(n, v)| (n.as_str(), v.dtype(), v.shape(), v.data())),
            );
            if *stored != computed {
                return Err(format!(
                    "corrupt: its checksum is {stored} but its contents sum to {computed}"
                ));
            }
            metadata.extend(inner);
        }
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

    /// An `f32` tensor that must hold finite values only (weights, Adam moments,
    /// observations, rewards): a NaN or an infinity, which a correct checksum does not
    /// rule out, is refused by the tensor's name and the value's index.
    pub fn finite_f32(&self, name: &str, shape: &[usize]) -> Result<Vec<f32>, String> {
        let values = self.f32(name, shape)?;
        finite(name, &values, |x| x.is_finite())?;
        Ok(values)
    }

    /// An `f64` tensor that must hold finite values only, as [`Self::finite_f32`].
    pub fn finite_f64(&self, name: &str, len: usize) -> Result<Vec<f64>, String> {
        let values = self.f64(name, len)?;
        finite(name, &values, |x| x.is_finite())?;
        Ok(values)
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
