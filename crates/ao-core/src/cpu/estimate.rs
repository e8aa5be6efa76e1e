//! The raw estimate of a whole G-buffer on the CPU, by the method its parameters name.

use crate::cpu::frame::{depth_pyramid, Frame, Pixel};
use crate::cpu::gbuffer::{view_position, AoImage, GBuffer};
use crate::cpu::vector::dot;
use crate::error::AoError;
use crate::params::AoParams;
use crate::pattern::pattern_table;
use crate::projection::{is_geometry, Projection};

/// The raw obscurance estimate for every pixel inside the guard band, by `params.method`.
pub fn estimate(gbuffer: &GBuffer, projection: &Projection, params: &AoParams) -> Result<AoImage, AoError> {
    estimate_frame(gbuffer, projection, params, 0)
}

/// `estimate` for frame `frame` of an accumulation: with `temporal = accumulate` the pattern is turned by
/// `pattern::frame_offsets(frame)`; otherwise, and at frame 0, it is the still frame's.
pub fn estimate_frame(gbuffer: &GBuffer, projection: &Projection, params: &AoParams, frame: u32) -> Result<AoImage, AoError> {
    params.validate()?;
    let [out_w, out_h] = gbuffer.out_size(params.guard_band_px)?;
    let pyramid = if params.depth_mips { depth_pyramid(gbuffer) } else { Vec::new() };
    let offsets = if params.temporal == crate::params::Temporal::Accumulate { crate::pattern::frame_offsets(frame, params.pattern_symmetry()) } else { (0, 0) };
    let frame = Frame { gbuffer, projection, params, table: pattern_table(), pyramid, offsets };
    let estimator = params.method.spec().cpu;
    let precision = params.depth_precision;
    let guard = params.guard_band_px;
    let radius_focal = params.radius * projection.focal_px[1];
    let mut values = Vec::with_capacity(out_w as usize * out_h as usize);
    for oy in 0..out_h {
        for ox in 0..out_w {
            let (gx, gy) = (ox + guard, oy + guard);
            let i = gbuffer.index(gx, gy);
            let depth = precision.quantize(gbuffer.depth[i]);
            let n = gbuffer.normal[i].map(f64::from);
            let n_len_sq = dot(n, n);
            if !(is_geometry(depth) && n_len_sq > 1e-12 && n_len_sq < 1e30) {
                values.push(1.0);
                continue;
            }
            let radius_px = if projection.orthographic { radius_focal } else { radius_focal * (1.0 / depth) }.min(params.max_radius_px);
            let pixel = Pixel {
                out: [ox, oy],
                g: [gx, gy],
                depth,
                n: n.map(|c| c / n_len_sq.sqrt()),
                radius_px,
                c: view_position(projection, gx as i32, gy as i32, f64::from(depth)),
            };
            values.push(estimator(&frame, &pixel));
        }
    }
    Ok(AoImage { width: out_w, height: out_h, values })
}
