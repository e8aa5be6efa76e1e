//! Copies a texture back to the CPU, for tests, screenshots and measurements.

use crate::error::AoError;

fn read_raw(device: &wgpu::Device, queue: &wgpu::Queue, texture: &wgpu::Texture, bytes_per_pixel: u32) -> Result<Vec<u8>, AoError> {
    read_raw_level(device, queue, texture, bytes_per_pixel, 0)
}

fn read_raw_level(device: &wgpu::Device, queue: &wgpu::Queue, texture: &wgpu::Texture, bytes_per_pixel: u32, level: u32) -> Result<Vec<u8>, AoError> {
    let (width, height) = ((texture.width() >> level).max(1), (texture.height() >> level).max(1));
    let unpadded = width * bytes_per_pixel;
    let padded = unpadded.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("ao_readback_buffer"),
        size: u64::from(padded) * u64::from(height),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("ao_readback") });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo { texture, mip_level: level, origin: wgpu::Origin3d::ZERO, aspect: wgpu::TextureAspect::All },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(padded), rows_per_image: Some(height) },
        },
        wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
    );
    queue.submit([encoder.finish()]);
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| AoError::Readback(e.to_string()))?;
    rx.recv().map_err(|e| AoError::Readback(e.to_string()))?.map_err(|e| AoError::Readback(e.to_string()))?;
    let data = slice.get_mapped_range().map_err(|e| AoError::Readback(e.to_string()))?;
    let mut out = Vec::with_capacity((unpadded * height) as usize);
    for row in data.chunks(padded as usize) {
        out.extend_from_slice(&row[..unpadded as usize]);
    }
    drop(data);
    buffer.unmap();
    Ok(out)
}

/// Reads an `R32Uint` texture (a packed G-buffer target) as one u32 per pixel, row-major.
pub fn read_texture_u32(device: &wgpu::Device, queue: &wgpu::Queue, texture: &wgpu::Texture) -> Result<Vec<u32>, AoError> {
    if texture.format() != wgpu::TextureFormat::R32Uint {
        return Err(AoError::Readback(format!("read_texture_u32 reads R32Uint textures, not {:?}", texture.format())));
    }
    Ok(bytemuck::pod_collect_to_vec(&read_raw(device, queue, texture, 4)?))
}

/// Reads the first channel of an `R32Float`, `Rg32Float` or `Rgba32Float` texture (for AO targets: A) as one
/// f32 per pixel, row-major.
pub fn read_texture_f32(device: &wgpu::Device, queue: &wgpu::Queue, texture: &wgpu::Texture) -> Result<Vec<f32>, AoError> {
    let channels = match texture.format() {
        wgpu::TextureFormat::R32Float => 1,
        wgpu::TextureFormat::Rg32Float => 2,
        wgpu::TextureFormat::Rgba32Float => 4,
        other => return Err(AoError::Readback(format!("expected an R32Float, Rg32Float or Rgba32Float texture, got {other:?}"))),
    };
    let values: Vec<f32> = bytemuck::pod_collect_to_vec(&read_raw(device, queue, texture, 4 * channels)?);
    Ok(values.into_iter().step_by(channels as usize).collect())
}

/// Reads mip `level` of an `R32Float` texture, one f32 per pixel, row-major.
pub fn read_texture_level_f32(device: &wgpu::Device, queue: &wgpu::Queue, texture: &wgpu::Texture, level: u32) -> Result<Vec<f32>, AoError> {
    if texture.format() != wgpu::TextureFormat::R32Float {
        return Err(AoError::Readback(format!("expected an R32Float texture, got {:?}", texture.format())));
    }
    Ok(bytemuck::pod_collect_to_vec(&read_raw_level(device, queue, texture, 4, level)?))
}

/// Reads a four-channel texture (`Rgba32Float`, `Rgba16Float` or an 8-bit RGBA format) as f32 RGBA per pixel.
/// 8-bit formats come back as their stored 0..1 values (sRGB formats are not decoded).
pub fn read_texture_rgba(device: &wgpu::Device, queue: &wgpu::Queue, texture: &wgpu::Texture) -> Result<Vec<[f32; 4]>, AoError> {
    use wgpu::TextureFormat as F;
    let format = texture.format();
    Ok(match format {
        F::Rgba32Float => bytemuck::pod_collect_to_vec::<u8, [f32; 4]>(&read_raw(device, queue, texture, 16)?),
        F::Rgba16Float => {
            let halves: Vec<u16> = bytemuck::pod_collect_to_vec(&read_raw(device, queue, texture, 8)?);
            halves.chunks_exact(4).map(|c| std::array::from_fn(|i| half::f16::from_bits(c[i]).to_f32())).collect()
        }
        F::Rgba8Unorm | F::Rgba8UnormSrgb => {
            read_raw(device, queue, texture, 4)?.chunks_exact(4).map(|c| std::array::from_fn(|i| f32::from(c[i]) / 255.0)).collect()
        }
        other => return Err(AoError::Readback(format!("cannot read back a {other:?} texture"))),
    })
}
