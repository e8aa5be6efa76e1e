//! `EXT_meshopt_compression` buffer views, decoded with meshoptimizer (the `meshopt` crate, bindings to
//! the reference implementation): the vertex codec (`ATTRIBUTES`) with its octahedral, quaternion and
//! exponential filters, and both index codecs (`TRIANGLES`, `INDICES`).

use anyhow::{anyhow, bail, Result};

/// `stride` bytes of one element, for the codec's typed calls.
#[derive(Clone, Copy)]
struct Element<const N: usize>([u8; N]);

impl<const N: usize> Default for Element<N> {
    fn default() -> Self {
        Self([0; N])
    }
}

fn vertices<const N: usize>(encoded: &[u8], count: usize) -> Result<Vec<u8>> {
    let decoded = meshopt::decode_vertex_buffer::<Element<N>>(encoded, count).map_err(|e| anyhow!("meshopt vertex data does not decode: {e}"))?;
    Ok(decoded.into_iter().flat_map(|e| e.0).collect())
}

/// Decodes `count` vertices of `stride` bytes (a multiple of 4 up to 256, as the extension requires).
fn decode_vertices(encoded: &[u8], count: usize, stride: usize) -> Result<Vec<u8>> {
    macro_rules! by_stride {
        ($($n:literal)*) => {
            match stride {
                $($n => vertices::<$n>(encoded, count),)*
                _ => bail!("a byteStride of {stride} (the vertex codec takes multiples of 4 up to 256)"),
            }
        };
    }
    by_stride!(4 8 12 16 20 24 28 32 36 40 44 48 52 56 60 64 68 72 76 80 84 88 92 96 100 104 108 112 116 120 124 128
        132 136 140 144 148 152 156 160 164 168 172 176 180 184 188 192 196 200 204 208 212 216 220 224 228 232 236 240 244 248 252 256)
}

/// Decodes `count` indices of `stride` bytes (2 or 4) with the triangle codec or the sequence codec.
fn decode_indices(encoded: &[u8], count: usize, stride: usize, triangles: bool) -> Result<Vec<u8>> {
    let fail = |e: meshopt::Error| anyhow!("meshopt index data does not decode: {e}");
    Ok(match (stride, triangles) {
        (2, true) => meshopt::decode_index_buffer::<u16>(encoded, count).map_err(fail)?.into_iter().flat_map(u16::to_le_bytes).collect(),
        (4, true) => meshopt::decode_index_buffer::<u32>(encoded, count).map_err(fail)?.into_iter().flat_map(u32::to_le_bytes).collect(),
        (2, false) => meshopt::decode_index_sequence::<u16>(encoded, count).map_err(fail)?.into_iter().flat_map(u16::to_le_bytes).collect(),
        (4, false) => meshopt::decode_index_sequence::<u32>(encoded, count).map_err(fail)?.into_iter().flat_map(u32::to_le_bytes).collect(),
        _ => bail!("a byteStride of {stride} for indices (2 or 4)"),
    })
}

/// Undoes a filter in place over elements of `stride` bytes.
fn unfilter(bytes: &mut [u8], stride: usize, filter: &str) -> Result<()> {
    match (filter, stride) {
        ("NONE", _) => {}
        ("OCTAHEDRAL", 4) => {
            let mut v: Vec<[i8; 4]> = bytes.chunks_exact(4).map(|c| [c[0] as i8, c[1] as i8, c[2] as i8, c[3] as i8]).collect();
            meshopt::decode_filter_oct(&mut v);
            for (out, e) in bytes.chunks_exact_mut(4).zip(v) {
                out.copy_from_slice(&e.map(|c| c as u8));
            }
        }
        ("OCTAHEDRAL", 8) => {
            let mut v = to_i16x4(bytes);
            meshopt::decode_filter_oct(&mut v);
            from_i16x4(bytes, &v);
        }
        ("QUATERNION", 8) => {
            let mut v = to_i16x4(bytes);
            meshopt::decode_filter_quat(&mut v);
            from_i16x4(bytes, &v);
        }
        ("EXPONENTIAL", s) if s % 4 == 0 && s > 0 => {
            // Each 32-bit component on its own: one component per element gives the same result.
            let mut v: Vec<[u32; 1]> = bytes.chunks_exact(4).map(|c| [u32::from_le_bytes([c[0], c[1], c[2], c[3]])]).collect();
            meshopt::decode_filter_exp(&mut v);
            for (out, e) in bytes.chunks_exact_mut(4).zip(v) {
                out.copy_from_slice(&e[0].to_le_bytes());
            }
        }
        (other, s) => bail!("the filter {other} with a byteStride of {s} is not one the extension defines"),
    }
    Ok(())
}

fn to_i16x4(bytes: &[u8]) -> Vec<[i16; 4]> {
    bytes.chunks_exact(8).map(|c| std::array::from_fn(|i| i16::from_le_bytes([c[2 * i], c[2 * i + 1]]))).collect()
}

fn from_i16x4(bytes: &mut [u8], v: &[[i16; 4]]) {
    for (out, e) in bytes.chunks_exact_mut(8).zip(v) {
        for (i, c) in e.iter().enumerate() {
            out[2 * i..2 * i + 2].copy_from_slice(&c.to_le_bytes());
        }
    }
}

/// A compressed view's bytes, decoded from its extension object `ext` over `buffers`, and the stride of
/// its elements.
pub fn decode(ext: &serde_json::Value, buffers: &[gltf::buffer::Data]) -> Result<(Vec<u8>, usize)> {
    let field = |name: &str| ext.get(name).and_then(serde_json::Value::as_u64).map(|v| v as usize);
    let text = |name: &str, default: &'static str| ext.get(name).and_then(serde_json::Value::as_str).unwrap_or(default).to_string();
    let buffer = field("buffer").ok_or_else(|| anyhow!("EXT_meshopt_compression: no buffer"))?;
    let offset = field("byteOffset").unwrap_or(0);
    let length = field("byteLength").ok_or_else(|| anyhow!("EXT_meshopt_compression: no byteLength"))?;
    let stride = field("byteStride").ok_or_else(|| anyhow!("EXT_meshopt_compression: no byteStride"))?;
    let count = field("count").ok_or_else(|| anyhow!("EXT_meshopt_compression: no count"))?;
    let data = &buffers.get(buffer).ok_or_else(|| anyhow!("EXT_meshopt_compression: no buffer {buffer}"))?.0;
    let encoded = data.get(offset..offset + length).ok_or_else(|| anyhow!("EXT_meshopt_compression: its bytes run past buffer {buffer}"))?;
    let mode = text("mode", "ATTRIBUTES");
    let mut bytes = match mode.as_str() {
        "ATTRIBUTES" => decode_vertices(encoded, count, stride)?,
        "TRIANGLES" => decode_indices(encoded, count, stride, true)?,
        "INDICES" => decode_indices(encoded, count, stride, false)?,
        other => bail!("EXT_meshopt_compression: unknown mode {other}"),
    };
    unfilter(&mut bytes, stride, &text("filter", "NONE"))?;
    Ok((bytes, stride))
}
