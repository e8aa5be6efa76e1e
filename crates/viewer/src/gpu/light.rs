//! The image-based light on the GPU: the environment with its GGX-prefiltered levels as the mips of one
//! texture, and the split sum's BRDF table (`model::ibl` makes both).

use ao_core::gpu::GpuContext;
use wgpu::util::DeviceExt;

use crate::model::environment::Environment;

/// The environment and its prefiltered levels as one `Rgba16Float` texture, a level per mip (level 0, the
/// map itself, is what the sky shows).
pub(crate) fn environment_texture(ctx: &GpuContext, env: &Environment) -> wgpu::TextureView {
    let levels = env.rgba16_levels();
    let texture = ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("shade_environment"),
        size: wgpu::Extent3d { width: env.width, height: env.height, depth_or_array_layers: 1 },
        mip_level_count: levels.len() as u32,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba16Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    for (mip, (data, level)) in levels.iter().zip(&env.prefiltered).enumerate() {
        ctx.queue.write_texture(
            wgpu::TexelCopyTextureInfo { texture: &texture, mip_level: mip as u32, origin: wgpu::Origin3d::ZERO, aspect: wgpu::TextureAspect::All },
            bytemuck::cast_slice(data),
            wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(level.width * 8), rows_per_image: Some(level.height) },
            wgpu::Extent3d { width: level.width, height: level.height, depth_or_array_layers: 1 },
        );
    }
    texture.create_view(&Default::default())
}

/// The split sum's BRDF table (`model::ibl::brdf_table`) as an `Rgba16Float` texture: (A, B) in red and
/// green, n·v across, perceptual roughness down.
pub(crate) fn brdf_table_texture(ctx: &GpuContext) -> wgpu::TextureView {
    let n = crate::model::ibl::BRDF_TABLE_SIZE as u32;
    let texels: Vec<u16> = crate::model::ibl::brdf_table().iter().flat_map(|t| [t[0], t[1], 0.0, 1.0].map(|c| half::f16::from_f32(c).to_bits())).collect();
    ctx.device
        .create_texture_with_data(
            &ctx.queue,
            &wgpu::TextureDescriptor {
                label: Some("shade_brdf_table"),
                size: wgpu::Extent3d { width: n, height: n, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba16Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            bytemuck::cast_slice(&texels),
        )
        .create_view(&Default::default())
}
