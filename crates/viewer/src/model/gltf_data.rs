//! The bytes behind a glTF file's accessors: its buffers (a meshopt fallback buffer, which holds nothing,
//! stands in as zeros), its buffer views (decoded where `EXT_meshopt_compression` compressed them) and
//! accessors read from them whatever their component type: floats, and the normalized and plain integers
//! `KHR_mesh_quantization` allows, with byte strides and sparse substitution.

use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use gltf::accessor::{DataType, Dimensions};

/// Every buffer view's bytes: a plain view read in place from its buffer, a compressed one decoded once.
pub struct Views<'a> {
    buffers: &'a [gltf::buffer::Data],
    views: Vec<View>,
    /// Per view: the stride its elements were decoded at (a meshopt view's `byteStride`), if compressed.
    decoded_stride: Vec<Option<usize>>,
}

/// Where one view's bytes are.
enum View {
    /// `range` of buffer `buffer` (checked to lie inside it).
    Plain {
        buffer: usize,
        range: std::ops::Range<usize>,
    },
    Decoded(Vec<u8>),
}

/// The buffers of `doc`: the GLB blob, data URIs and files under `base`. A buffer that
/// `EXT_meshopt_compression` marks as a fallback (its data lives only in compressed views) may have no
/// source; it reads as zeros.
pub fn buffers(doc: &gltf::Document, blob: Option<&[u8]>, base: &std::path::Path) -> Result<Vec<gltf::buffer::Data>> {
    let mut blob = blob;
    doc.buffers()
        .map(|b| {
            let label = format!("buffer {}", b.index());
            let fallback = b.extension_value("EXT_meshopt_compression").and_then(|e| e.get("fallback")).and_then(|f| f.as_bool()).unwrap_or(false);
            let data = match b.source() {
                gltf::buffer::Source::Bin => match blob.take() {
                    Some(bytes) => bytes.to_vec(),
                    None if fallback => vec![0; b.length()],
                    None => bail!("{label} has no URI and the file no binary chunk for it"),
                },
                gltf::buffer::Source::Uri(uri) => match read_uri(uri, base) {
                    Ok(bytes) => bytes,
                    Err(_) if fallback => vec![0; b.length()],
                    Err(e) => return Err(e.context(format!("{label} ('{uri}')"))),
                },
            };
            if data.len() < b.length() {
                bail!("{label} declares {} bytes but holds {}", b.length(), data.len());
            }
            Ok(gltf::buffer::Data(data))
        })
        .collect()
}

impl<'a> Views<'a> {
    /// Every view of `doc` over `buffers`, meshopt-compressed ones decoded.
    pub fn new(doc: &gltf::Document, buffers: &'a [gltf::buffer::Data]) -> Result<Self> {
        let mut views = Vec::new();
        let mut decoded_stride = Vec::new();
        for view in doc.views() {
            let label = format!("buffer view {}", view.index());
            if let Some(ext) = view.extension_value("EXT_meshopt_compression") {
                let (bytes, stride) = super::gltf_meshopt::decode(ext, buffers).with_context(|| label.clone())?;
                views.push(View::Decoded(bytes));
                decoded_stride.push(Some(stride));
                continue;
            }
            let buffer = view.buffer().index();
            let data = &buffers.get(buffer).ok_or_else(|| anyhow!("{label}: no buffer {buffer}"))?.0;
            let range = view.offset()..view.offset() + view.length();
            if data.get(range.clone()).is_none() {
                bail!("{label}: past the end of its buffer");
            }
            views.push(View::Plain { buffer, range });
            decoded_stride.push(None);
        }
        Ok(Self { buffers, views, decoded_stride })
    }

    /// The bytes of view `index`.
    pub fn bytes(&self, index: usize) -> Option<&[u8]> {
        match self.views.get(index)? {
            View::Plain { buffer, range } => self.buffers.get(*buffer)?.0.get(range.clone()),
            View::Decoded(bytes) => Some(bytes),
        }
    }
}

/// Components of one element.
fn components(d: Dimensions) -> usize {
    match d {
        Dimensions::Scalar => 1,
        Dimensions::Vec2 => 2,
        Dimensions::Vec3 => 3,
        Dimensions::Vec4 | Dimensions::Mat2 => 4,
        Dimensions::Mat3 => 9,
        Dimensions::Mat4 => 16,
    }
}

fn component_size(t: DataType) -> usize {
    match t {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

/// A normalized integer component `v` of type `t` as the spec maps it: unsigned to [0, 1], signed to
/// [-1, 1] (the most negative value clamps to -1). Floats and 32-bit integers are not normalized.
pub fn normalize(v: f32, t: DataType) -> f32 {
    match t {
        DataType::I8 => (v / 127.0).max(-1.0),
        DataType::U8 => v / 255.0,
        DataType::I16 => (v / 32767.0).max(-1.0),
        DataType::U16 => v / 65535.0,
        DataType::U32 | DataType::F32 => v,
    }
}

/// One component at `bytes`, as a float: normalized integers mapped as `normalize` says, other integers
/// as their value.
fn component(bytes: &[u8], t: DataType, normalized: bool) -> f32 {
    let v = match t {
        DataType::F32 => return f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
        DataType::U32 => u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f32,
        DataType::I8 => f32::from(bytes[0] as i8),
        DataType::U8 => f32::from(bytes[0]),
        DataType::I16 => f32::from(i16::from_le_bytes([bytes[0], bytes[1]])),
        DataType::U16 => f32::from(u16::from_le_bytes([bytes[0], bytes[1]])),
    };
    if normalized {
        normalize(v, t)
    } else {
        v
    }
}

/// The elements of `accessor` as floats, `components` per element, row-major. `label` names the accessor
/// in errors.
pub fn read_f32(accessor: &gltf::Accessor, views: &Views, label: &str) -> Result<Vec<f32>> {
    let n = components(accessor.dimensions());
    let (t, normalized) = (accessor.data_type(), accessor.normalized());
    let element = n * component_size(t);
    let count = accessor.count();
    let mut out = vec![0.0f32; count * n];
    if let Some(view) = accessor.view() {
        let bytes = views.bytes(view.index()).ok_or_else(|| anyhow!("{label}: no buffer view {}", view.index()))?;
        let stride = views.decoded_stride.get(view.index()).copied().flatten().or(view.stride()).unwrap_or(element);
        if stride < element {
            bail!("{label}: a stride of {stride} bytes is shorter than its {element}-byte elements");
        }
        let needed = if count == 0 { 0 } else { accessor.offset() + stride * (count - 1) + element };
        if needed > bytes.len() {
            bail!("{label}: {count} elements need {needed} bytes of its buffer view, which holds {}", bytes.len());
        }
        let size = component_size(t);
        for (i, slot) in out.chunks_exact_mut(n).enumerate() {
            let at = accessor.offset() + i * stride;
            for (c, v) in slot.iter_mut().enumerate() {
                *v = component(&bytes[at + c * size..], t, normalized);
            }
        }
    }
    if let Some(sparse) = accessor.sparse() {
        let indices = read_sparse_indices(&sparse, views, label)?;
        let values_view = sparse.values().view();
        let bytes = views.bytes(values_view.index()).ok_or_else(|| anyhow!("{label}: no buffer view {} for its sparse values", values_view.index()))?;
        let start = sparse.values().offset();
        if start + element * indices.len() > bytes.len() {
            bail!("{label}: its {} sparse values run past their buffer view", indices.len());
        }
        let size = component_size(t);
        for (k, &index) in indices.iter().enumerate() {
            let slot = out.get_mut(index * n..index * n + n).ok_or_else(|| anyhow!("{label}: sparse index {index} is past its {count} elements"))?;
            for (c, v) in slot.iter_mut().enumerate() {
                *v = component(&bytes[start + k * element + c * size..], t, normalized);
            }
        }
    }
    Ok(out)
}

fn read_sparse_indices(sparse: &gltf::accessor::sparse::Sparse, views: &Views, label: &str) -> Result<Vec<usize>> {
    let indices = sparse.indices();
    let bytes = views.bytes(indices.view().index()).ok_or_else(|| anyhow!("{label}: no buffer view for its sparse indices"))?;
    let size = match indices.index_type() {
        gltf::accessor::sparse::IndexType::U8 => 1,
        gltf::accessor::sparse::IndexType::U16 => 2,
        gltf::accessor::sparse::IndexType::U32 => 4,
    };
    let start = indices.offset();
    (0..sparse.count())
        .map(|k| {
            let b = bytes.get(start + k * size..start + (k + 1) * size).ok_or_else(|| anyhow!("{label}: its sparse indices run past their buffer view"))?;
            Ok(match size {
                1 => usize::from(b[0]),
                2 => usize::from(u16::from_le_bytes([b[0], b[1]])),
                _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize,
            })
        })
        .collect()
}

/// The elements of an index accessor (unsigned 8, 16 or 32-bit scalars).
pub fn read_indices(accessor: &gltf::Accessor, views: &Views, label: &str) -> Result<Vec<u32>> {
    if accessor.dimensions() != Dimensions::Scalar || !matches!(accessor.data_type(), DataType::U8 | DataType::U16 | DataType::U32) {
        bail!("{label}: indices must be SCALAR of unsigned integers, the accessor is {:?} of {:?}", accessor.dimensions(), accessor.data_type());
    }
    // Up to 2^24 a u32 index is exact as f32; above, read it exactly.
    if accessor.data_type() == DataType::U32 && accessor.sparse().is_none() {
        let view = accessor.view().ok_or_else(|| anyhow!("{label}: no buffer view"))?;
        let bytes = views.bytes(view.index()).ok_or_else(|| anyhow!("{label}: no buffer view {}", view.index()))?;
        let stride = views.decoded_stride.get(view.index()).copied().flatten().or(view.stride()).unwrap_or(4);
        return (0..accessor.count())
            .map(|i| {
                let at = accessor.offset() + i * stride;
                let b = bytes.get(at..at + 4).ok_or_else(|| anyhow!("{label}: {} indices run past their buffer view", accessor.count()))?;
                Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            })
            .collect();
    }
    Ok(read_f32(accessor, views, label)?.into_iter().map(|v| v as u32).collect())
}

/// `read_f32` as `[f32; N]` elements, for an accessor of exactly `N` components (or a fixed set of
/// types when `allowed` says which).
pub fn read_vec<const N: usize>(accessor: &gltf::Accessor, views: &Views, label: &str) -> Result<Vec<[f32; N]>> {
    let n = components(accessor.dimensions());
    if n != N {
        bail!("{label}: expected {N} components, the accessor is {:?}", accessor.dimensions());
    }
    Ok(read_f32(accessor, views, label)?.chunks_exact(N).map(|c| std::array::from_fn(|i| c[i])).collect())
}

/// The bytes a glTF URI names: a base64 data URI's, or a file's relative to `base` (percent-decoded).
pub(crate) fn read_uri(uri: &str, base: &Path) -> Result<Vec<u8>> {
    use base64::Engine;
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, data) = rest.split_once(";base64,").ok_or_else(|| anyhow!("data URI is not base64"))?;
        return base64::engine::general_purpose::STANDARD.decode(data).map_err(|e| anyhow!("bad base64 in data URI: {e}"));
    }
    let decoded = percent_decode(uri);
    let path = base.join(&decoded);
    std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))
}

fn percent_decode(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let Some(v) = std::str::from_utf8(&bytes[i + 1..i + 3]).ok().and_then(|h| u8::from_str_radix(h, 16).ok()) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}
