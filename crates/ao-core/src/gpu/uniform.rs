//! The private GPU uniform, derived from [`AoParams`] and a [`Projection`]. Its layout mirrors `AoUniform` in
//! `shaders/common.wgsl`; `tests/shader_validation.rs` checks every offset against naga's layout.

use bytemuck::{Pod, Zeroable};

use crate::{AoParams, DepthPrecision, Projection};

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct AoUniform {
    pub inv_focal_px: [f32; 2],
    pub center_px: [f32; 2],
    pub radius_focal: f32,
    pub radius: f32,
    pub bias: f32,
    pub two_sigma: f32,
    pub epsilon: f32,
    pub contrast: f32,
    pub samples: u32,
    pub max_radius_px: f32,
    pub guard_band_px: u32,
    pub depth_f16: u32,
    pub lod_enabled: u32,
    pub lod_samples_per_band: u32,
    pub lod_max_bands: u32,
    pub inv_lod_band_distance: f32,
    pub out_size: [u32; 2],
    pub filter_radius: i32,
    pub depth_sharpness: f32,
    pub plane_sharpness: f32,
    pub normal_sharpness: f32,
    pub inv_reach: f32,
    pub filter_surface: u32,
    pub orthographic: u32,
    pub angle_bias_sin: f32,
    pub frame_rotation: u32,
    pub frame_jitter: u32,
    pub temporal_sharpen: f32,
    pub history_cap: f32,
    pub filter_weights: [[f32; 4]; 4],
}

// One Gaussian weight per tap offset 0..=radius, four to a vec4: the widest filter must fit.
const _: () = assert!(crate::MAX_FILTER_WIDTH / 2 < 4 * 4, "filter_weights holds too few weights for MAX_FILTER_WIDTH");

impl AoUniform {
    /// The uniform of frame `frame` (of an accumulation; the pattern is the still frame's unless
    /// `params.temporal` accumulates).
    pub fn new(params: &AoParams, projection: &Projection, out_size: [u32; 2], frame: u32) -> Self {
        let (frame_rotation, frame_jitter) =
            if params.temporal == crate::Temporal::Accumulate { crate::pattern::frame_offsets(frame, params.pattern_symmetry()) } else { (0, 0) };
        let mut filter_weights = [[0.0f32; 4]; 4];
        for j in 0..=params.filter_radius() as usize {
            filter_weights[j / 4][j % 4] = crate::cpu::filter_tap_weight(j as i32, params) as f32;
        }
        Self {
            inv_focal_px: [1.0 / projection.focal_px[0], 1.0 / projection.focal_px[1]],
            center_px: projection.center_px,
            radius_focal: params.radius * projection.focal_px[1],
            radius: params.radius,
            bias: params.bias,
            two_sigma: 2.0 * params.sigma,
            epsilon: params.epsilon,
            contrast: params.contrast,
            samples: params.samples,
            max_radius_px: params.max_radius_px,
            guard_band_px: params.guard_band_px,
            depth_f16: u32::from(params.depth_precision == DepthPrecision::F16),
            lod_enabled: u32::from(params.lod),
            lod_samples_per_band: params.lod_samples_per_band,
            lod_max_bands: params.lod_max_bands,
            inv_lod_band_distance: 1.0 / params.lod_band_distance,
            out_size,
            filter_radius: params.filter_radius() as i32,
            depth_sharpness: params.filter_depth_sharpness,
            plane_sharpness: params.filter_plane_sharpness,
            normal_sharpness: params.filter_normal_sharpness,
            inv_reach: params.inv_filter_reach(),
            filter_surface: u32::from(params.filter_edges == crate::FilterEdges::Surface),
            orthographic: u32::from(projection.orthographic),
            angle_bias_sin: params.hbao_angle_bias.to_radians().sin(),
            frame_rotation,
            frame_jitter,
            temporal_sharpen: params.temporal_sharpen,
            history_cap: params.temporal_frames as f32,
            filter_weights,
        }
    }

    /// (field name, byte offset) for every field, for the layout test.
    pub fn field_offsets() -> Vec<(&'static str, usize)> {
        use std::mem::offset_of;
        vec![
            ("inv_focal_px", offset_of!(Self, inv_focal_px)),
            ("center_px", offset_of!(Self, center_px)),
            ("radius_focal", offset_of!(Self, radius_focal)),
            ("radius", offset_of!(Self, radius)),
            ("bias", offset_of!(Self, bias)),
            ("two_sigma", offset_of!(Self, two_sigma)),
            ("epsilon", offset_of!(Self, epsilon)),
            ("contrast", offset_of!(Self, contrast)),
            ("samples", offset_of!(Self, samples)),
            ("max_radius_px", offset_of!(Self, max_radius_px)),
            ("guard_band_px", offset_of!(Self, guard_band_px)),
            ("depth_f16", offset_of!(Self, depth_f16)),
            ("lod_enabled", offset_of!(Self, lod_enabled)),
            ("lod_samples_per_band", offset_of!(Self, lod_samples_per_band)),
            ("lod_max_bands", offset_of!(Self, lod_max_bands)),
            ("inv_lod_band_distance", offset_of!(Self, inv_lod_band_distance)),
            ("out_size", offset_of!(Self, out_size)),
            ("filter_radius", offset_of!(Self, filter_radius)),
            ("depth_sharpness", offset_of!(Self, depth_sharpness)),
            ("plane_sharpness", offset_of!(Self, plane_sharpness)),
            ("normal_sharpness", offset_of!(Self, normal_sharpness)),
            ("inv_reach", offset_of!(Self, inv_reach)),
            ("filter_surface", offset_of!(Self, filter_surface)),
            ("orthographic", offset_of!(Self, orthographic)),
            ("angle_bias_sin", offset_of!(Self, angle_bias_sin)),
            ("frame_rotation", offset_of!(Self, frame_rotation)),
            ("frame_jitter", offset_of!(Self, frame_jitter)),
            ("temporal_sharpen", offset_of!(Self, temporal_sharpen)),
            ("history_cap", offset_of!(Self, history_cap)),
            ("filter_weights", offset_of!(Self, filter_weights)),
        ]
    }
}
