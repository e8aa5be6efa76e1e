//! [`Ao`]: the passes as one type a wgpu renderer keeps, fed with the buffers it already has.
//!
//! What each pass reads and writes, in the order [`Ao::record`] records them:
//!
//! | pass | reads | writes |
//! |---|---|---|
//! | linearize (`shaders/input.wgsl`) | the renderer's depth texture (`Depth32Float`, `Depth24Plus`, `Depth24PlusStencil8`; its depth aspect) and four numbers of its projection matrix | linear depth, `R32Float` |
//! | normals (`shaders/normals.wgsl`), only without [`AoFrame::normals`] | the linear depth | view-space normals, `Rgba16Float` |
//! | estimate (`shaders/estimate*.wgsl`) | linear depth, normals, [`AoParams`], the [`Projection`] from the matrix | raw AO texels (A, depth, normal) |
//! | filter, two 1-D passes (`shaders/ao_filter.wgsl`) | the raw texels | reconstructed AO texels |
//! | half-resolution down/upsample (`shaders/half_res.wgsl`), with `half_resolution` | the G-buffer; the half-size AO | full-size AO texels |
//! | output (`shaders/output.wgsl`) | the reconstructed AO | the caller's texture, [`OutputFormat`] |
//!
//! The renderer's depth buffer has no guard band, so the passes run with `guard_band_px = 0` whatever the
//! parameters say (samples past the image's edge are left out and the rest renormalised, as
//! `border_renormalize` does).

use super::context::validated;
use super::passes::{
    compute_pipeline, dispatch, entries, pipeline_layout, resources, storage_texture_entry_as, texture_2d, texture_entry, uniform_entry, view,
};
use super::passes::{filter_runs, AoInputs, AoPasses, AoStage, AoTargets, Recorder};
use super::timer::GpuTimer;
use crate::error::AoError;
use crate::params::AoParams;
use crate::projection::Projection;

/// The format of the AO texture [`Ao`] hands back; channel r holds A (1 open, 0 fully obscured).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputFormat {
    /// 8 bits: what most renderers sample; steps of 1/255.
    R8Unorm,
    /// Half float: the passes' gradients without 8-bit steps.
    R16Float,
    /// Full float: the passes' values exactly, for measurement.
    R32Float,
}

impl OutputFormat {
    /// The texture format.
    pub fn texture_format(self) -> wgpu::TextureFormat {
        match self {
            OutputFormat::R8Unorm => wgpu::TextureFormat::R8Unorm,
            OutputFormat::R16Float => wgpu::TextureFormat::R16Float,
            OutputFormat::R32Float => wgpu::TextureFormat::R32Float,
        }
    }
}

/// What a frame gives [`Ao::record`]: the renderer's own depth buffer, the projection matrix that made it,
/// and its normals if it has them.
pub struct AoFrame<'a> {
    /// The depth texture (`Depth32Float`, `Depth24Plus` or `Depth24PlusStencil8`, with `TEXTURE_BINDING`),
    /// the size `Ao` was made for.
    pub depth: &'a wgpu::Texture,
    /// Clip from view space (wgpu's clip z in 0..1; right-handed view space looking down -z), as
    /// `glam::Mat4::perspective_rh`, `perspective_infinite_rh`, `perspective_infinite_reverse_rh` or
    /// `orthographic_rh` make it, off-centre allowed. Standard or reversed Z, finite or infinite far plane:
    /// the matrix says which.
    pub projection: glam::Mat4,
    /// The depth the renderer clears to, where no geometry was drawn: 1.0 with standard Z, 0.0 reversed.
    pub clear_depth: f32,
    /// View-space unit normals (`Rgba16Float` or `Rgba32Float`, xyz, the same size), or `None` to
    /// rebuild them from the depth (the `normals` pass).
    pub normals: Option<&'a wgpu::Texture>,
}

impl AoFrame<'_> {
    /// The clear value of standard Z.
    pub const STANDARD_Z_CLEAR: f32 = 1.0;
    /// The clear value of reversed Z.
    pub const REVERSED_Z_CLEAR: f32 = 0.0;
}

/// The uniform of `shaders/input.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct InputUniform {
    z_c: f32,
    z_t: f32,
    w_c: f32,
    w_t: f32,
    focal_px: [f32; 2],
    center_px: [f32; 2],
    clear_depth: f32,
    orthographic: u32,
    _pad: [u32; 2],
}

/// The numbers of a projection matrix the passes need: the clip z and w rows' coefficients on view-space z
/// (hardware depth `d = (z_c z + z_t) / (w_c z + w_t)`) and the pixel mapping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthProjection {
    /// Coefficient of view-space z in clip z.
    pub z_c: f32,
    /// Constant term of clip z.
    pub z_t: f32,
    /// Coefficient of view-space z in clip w (-1 perspective, 0 orthographic).
    pub w_c: f32,
    /// Constant term of clip w (0 perspective, 1 orthographic).
    pub w_t: f32,
    /// The pixel mapping.
    pub projection: Projection,
}

impl DepthProjection {
    /// From a right-handed clip-from-view matrix (wgpu's clip z in 0..1) for an image of `width` x
    /// `height`. Refused: a matrix whose clip w is neither -z (perspective) nor 1 (orthographic), such
    /// as a left-handed one, and a zero focal length.
    pub fn from_matrix(m: glam::Mat4, width: u32, height: u32) -> Result<Self, AoError> {
        let (w, h) = (width as f32, height as f32);
        let (w_c, w_t) = (m.z_axis.w, m.w_axis.w);
        let orthographic = if w_c == -1.0 && w_t == 0.0 {
            false
        } else if w_c == 0.0 && w_t == 1.0 {
            true
        } else {
            return Err(AoError::Unsupported(format!(
                "the projection matrix's clip w is {w_c} z + {w_t}: expected -z (a right-handed perspective) or 1 (orthographic)"
            )));
        };
        let (fx, fy) = (m.x_axis.x * 0.5 * w, m.y_axis.y * 0.5 * h);
        if !(fx.is_finite() && fy.is_finite() && fx > 0.0 && fy > 0.0) {
            return Err(AoError::Unsupported(format!("the projection matrix's focal lengths are {fx} and {fy} px: expected positive and finite")));
        }
        // x_ndc = f x / -z - z_axis.x (perspective) or f x + w_axis.x (orthographic); pixel rows grow down.
        let (ox, oy) = if orthographic { (m.w_axis.x, m.w_axis.y) } else { (-m.z_axis.x, -m.z_axis.y) };
        let center_px = [0.5 * w * (1.0 + ox), 0.5 * h * (1.0 - oy)];
        Ok(Self { z_c: m.z_axis.z, z_t: m.w_axis.z, w_c, w_t, projection: Projection { focal_px: [fx, fy], center_px, orthographic } })
    }

    /// Hardware depth at linear depth `depth` (the inverse of `linear`), in f64.
    pub fn hardware(&self, depth: f64) -> f64 {
        let z = -depth;
        (f64::from(self.z_c) * z + f64::from(self.z_t)) / (f64::from(self.w_c) * z + f64::from(self.w_t))
    }

    /// Linear depth at hardware depth `d`, 0 for the clear value or a depth outside (0, +inf): the
    /// `linearize` pass in f64.
    pub fn linear(&self, d: f64, clear_depth: f64) -> f64 {
        if d == clear_depth {
            return 0.0;
        }
        let depth = (d * f64::from(self.w_t) - f64::from(self.z_t)) / (d * f64::from(self.w_c) - f64::from(self.z_c));
        if depth > 0.0 && depth < 3.0e38 {
            depth
        } else {
            0.0
        }
    }

    fn uniform(&self, clear_depth: f32) -> InputUniform {
        InputUniform {
            z_c: self.z_c,
            z_t: self.z_t,
            w_c: self.w_c,
            w_t: self.w_t,
            focal_px: self.projection.focal_px,
            center_px: self.projection.center_px,
            clear_depth,
            orthographic: u32::from(self.projection.orthographic),
            _pad: [0; 2],
        }
    }
}

/// The size-dependent textures of [`Ao`] and the bind groups over them, made once per size.
struct Sized {
    width: u32,
    height: u32,
    linear: wgpu::Texture,
    normals: wgpu::Texture,
    targets: AoTargets,
    output: wgpu::Texture,
    output_view: wgpu::TextureView,
    normals_bind: wgpu::BindGroup,
    /// The output pass reading the raw texels (no filter runs) and the filtered ones.
    output_binds: [wgpu::BindGroup; 2],
    /// The linearize pass over the last depth texture the renderer brought (made again when it brings another).
    linearize_bind: Option<(wgpu::Texture, wgpu::BindGroup)>,
}

impl Sized {
    fn new(device: &wgpu::Device, (width, height): (u32, u32), format: OutputFormat, uniform: &wgpu::Buffer, layouts: [&wgpu::BindGroupLayout; 2]) -> Self {
        let [normals_layout, output_layout] = layouts;
        let texture = |label, format, usage| texture_2d(device, label, width, height, format, usage);
        let work = wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC;
        let output = texture(
            "ao_output",
            format.texture_format(),
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
        );
        let linear = texture("ao_linear_depth", wgpu::TextureFormat::R32Float, work);
        let normals = texture("ao_normals_from_depth", wgpu::TextureFormat::Rgba16Float, work);
        let targets = AoTargets::new(device, width, height);
        let normals_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ao_normals_bind_group"),
            layout: normals_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(&view(&linear)) },
                wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::TextureView(&view(&normals)) },
            ],
        });
        let output_binds = [AoStage::Raw, AoStage::Filtered].map(|stage| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("ao_output_bind_group"),
                layout: output_layout,
                entries: &resources(0, [wgpu::BindingResource::TextureView(&view(targets.image(stage)))]),
            })
        });
        Self { width, height, linear, normals, targets, output_view: view(&output), output, normals_bind, output_binds, linearize_bind: None }
    }
}

/// Ambient obscurance for a wgpu renderer: pipelines, intermediate textures and the output, kept between
/// frames. Make it once for the view's size (`new`), call `resize` when the size changes, and `record`
/// each frame after the depth buffer is drawn; sample the view it returns.
///
/// ```no_run
/// # fn frame(device: &wgpu::Device, queue: &wgpu::Queue, depth: &wgpu::Texture, proj: glam::Mat4) -> Result<(), ao_core::AoError> {
/// use ao_core::{Ao, AoFrame, AoParams, OutputFormat};
/// let mut ao = Ao::new(device, 1280, 720, OutputFormat::R8Unorm)?;
/// let params = AoParams { radius: 0.5, ..AoParams::default() };
/// let mut encoder = device.create_command_encoder(&Default::default());
/// let frame = AoFrame { depth, projection: proj, clear_depth: AoFrame::STANDARD_Z_CLEAR, normals: None };
/// let ao_view = ao.record(device, queue, &mut encoder, &frame, &params)?;
/// // ... bind `ao_view` in the lighting pass, then:
/// queue.submit([encoder.finish()]);
/// # Ok(()) }
/// ```
pub struct Ao {
    passes: AoPasses,
    format: OutputFormat,
    uniform: wgpu::Buffer,
    linearize_layout: wgpu::BindGroupLayout,
    linearize: wgpu::ComputePipeline,
    normals_layout: wgpu::BindGroupLayout,
    normals: wgpu::ComputePipeline,
    output_layout: wgpu::BindGroupLayout,
    output: wgpu::RenderPipeline,
    sized: Sized,
    /// Inert: `record` times nothing (made on the first frame, when the queue is known).
    timer: Option<GpuTimer>,
}

const INPUT: &str = include_str!("../../shaders/input.wgsl");
const NORMALS: &str = include_str!("../../shaders/normals.wgsl");
const OUTPUT: &str = include_str!("../../shaders/output.wgsl");

impl Ao {
    /// The passes for a view of `width` x `height` writing AO in `format`. A device that rejects a
    /// pipeline gives the error.
    pub fn new(device: &wgpu::Device, width: u32, height: u32, format: OutputFormat) -> Result<Self, AoError> {
        if width == 0 || height == 0 {
            return Err(AoError::Size(format!("Ao of {width}x{height}: both sides must be at least 1")));
        }
        let passes = AoPasses::new(device)?;
        let uniform_size = std::mem::size_of::<InputUniform>();
        let depth_entry = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Depth, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false },
            count: None,
        };
        let linearize_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ao_linearize_bind_group_layout"),
            entries: &[uniform_entry(0, uniform_size), depth_entry(1), storage_texture_entry_as(2, wgpu::TextureFormat::R32Float)],
        });
        let normals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ao_normals_bind_group_layout"),
            entries: &[uniform_entry(0, uniform_size), texture_entry(3), storage_texture_entry_as(4, wgpu::TextureFormat::Rgba16Float)],
        });
        let module = |label, source: String| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor { label: Some(label), source: wgpu::ShaderSource::Wgsl(source.into()) })
        };
        let linearize_module = module("ao_linearize_shader", INPUT.to_string());
        let normals_module = module("ao_normals_shader", normals_source());
        let linearize =
            compute_pipeline(device, "ao_linearize", &pipeline_layout(device, "ao_linearize_layout", &linearize_layout), &linearize_module, "linearize", &[])?;
        let normals = compute_pipeline(device, "ao_normals", &pipeline_layout(device, "ao_normals_layout", &normals_layout), &normals_module, "normals", &[])?;
        let output_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("ao_output_bind_group_layout"),
            entries: &entries(0, [|b| wgpu::BindGroupLayoutEntry { visibility: wgpu::ShaderStages::FRAGMENT, ..texture_entry(b) }]),
        });
        let output_module = module("ao_output_shader", OUTPUT.to_string());
        let output = validated(device, "building the AO output pipeline", || {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("ao_output"),
                layout: Some(&pipeline_layout(device, "ao_output_layout", &output_layout)),
                vertex: wgpu::VertexState { module: &output_module, entry_point: Some("fullscreen"), compilation_options: Default::default(), buffers: &[] },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: None,
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &output_module,
                    entry_point: Some("copy_ao"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState { format: format.texture_format(), blend: None, write_mask: wgpu::ColorWrites::ALL })],
                }),
                multiview_mask: None,
                cache: None,
            })
        })?;
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ao_input_uniform"),
            size: uniform_size as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let sized = Sized::new(device, (width, height), format, &uniform, [&normals_layout, &output_layout]);
        Ok(Self { passes, format, uniform, linearize_layout, linearize, normals_layout, normals, output_layout, output, sized, timer: None })
    }

    /// Makes the size-dependent textures again for a view of `width` x `height` (nothing when it is the
    /// same size).
    pub fn resize(&mut self, device: &wgpu::Device, width: u32, height: u32) {
        if (width, height) != self.size() && width > 0 && height > 0 {
            self.sized = Sized::new(device, (width, height), self.format, &self.uniform, [&self.normals_layout, &self.output_layout]);
        }
    }

    /// The view size (width, height).
    pub fn size(&self) -> (u32, u32) {
        (self.sized.width, self.sized.height)
    }

    /// Records every pass for one frame into `encoder` and returns the view of the AO texture (the
    /// output format, the view's size). The input uniform is written through `queue`, so record at most
    /// once per submission. Bad parameters, or a depth or normal texture of another size or format, give an
    /// error naming it, and nothing is recorded.
    pub fn record(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        frame: &AoFrame<'_>,
        params: &AoParams,
    ) -> Result<&wgpu::TextureView, AoError> {
        let params = AoParams { guard_band_px: 0, ..*params };
        params.validate()?;
        let (w, h) = self.size();
        let check = |what: &str, t: &wgpu::Texture, formats: &[wgpu::TextureFormat]| {
            if (t.width(), t.height()) != (w, h) {
                return Err(AoError::Size(format!("the {what} texture is {}x{}, the Ao was made for {w}x{h} (Ao::resize)", t.width(), t.height())));
            }
            if !formats.contains(&t.format()) {
                return Err(AoError::Unsupported(format!("the {what} texture is {:?}; expected one of {formats:?}", t.format())));
            }
            if !t.usage().contains(wgpu::TextureUsages::TEXTURE_BINDING) {
                return Err(AoError::Unsupported(format!("the {what} texture was made without TEXTURE_BINDING")));
            }
            Ok(())
        };
        use wgpu::TextureFormat as F;
        check("depth", frame.depth, &[F::Depth32Float, F::Depth24Plus, F::Depth24PlusStencil8])?;
        if let Some(normals) = frame.normals {
            check("normal", normals, &[F::Rgba16Float, F::Rgba32Float])?;
        }
        let projection = DepthProjection::from_matrix(frame.projection, w, h)?;
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&projection.uniform(frame.clear_depth)));
        let sized = &mut self.sized;
        if sized.linearize_bind.as_ref().map(|(t, _)| t) != Some(frame.depth) {
            sized.linearize_bind = None;
        }
        let (_, linearize_bind) = sized.linearize_bind.get_or_insert_with(|| {
            let depth_view = frame.depth.create_view(&wgpu::TextureViewDescriptor { aspect: wgpu::TextureAspect::DepthOnly, ..Default::default() });
            let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("ao_linearize_bind_group"),
                layout: &self.linearize_layout,
                entries: &resources(
                    0,
                    [
                        self.uniform.as_entire_binding(),
                        wgpu::BindingResource::TextureView(&depth_view),
                        wgpu::BindingResource::TextureView(&view(&sized.linear)),
                    ],
                ),
            });
            (frame.depth.clone(), bind)
        });
        dispatch(encoder, "ao_linearize", None, &self.linearize, linearize_bind, (w, h));
        if frame.normals.is_none() {
            dispatch(encoder, "ao_normals", None, &self.normals, &sized.normals_bind, (w, h));
        }
        let inputs = AoInputs { depth: &sized.linear, normal: frame.normals.unwrap_or(&sized.normals), projection: projection.projection };
        let timer = self.timer.get_or_insert_with(|| GpuTimer::new(device, queue, false, 0));
        let mut rec = Recorder { device, queue, encoder, timer };
        self.passes.record(&mut rec, &inputs, &sized.targets, &params, true)?;
        let output_bind = &sized.output_binds[usize::from(filter_runs(&params))];
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("ao_output"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &sized.output_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::WHITE), store: wgpu::StoreOp::Store },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.output);
            pass.set_bind_group(0, output_bind, &[]);
            pass.draw(0..3, 0..1);
        }
        Ok(&sized.output_view)
    }

    /// The AO texture `record` writes (to copy or read back).
    pub fn output(&self) -> &wgpu::Texture {
        &self.sized.output
    }

    /// The linear depth the last `record` made from the hardware depth.
    pub fn linear_depth(&self) -> &wgpu::Texture {
        &self.sized.linear
    }

    /// The normals the last `record` rebuilt from depth (unused when the frame brought its own).
    pub fn normals_from_depth(&self) -> &wgpu::Texture {
        &self.sized.normals
    }

    /// The raw and reconstructed AO texels of the last frame (`AoTargets`), for tests and views.
    pub fn targets(&self) -> &AoTargets {
        &self.sized.targets
    }

    /// The passes themselves.
    pub fn passes(&self) -> &AoPasses {
        &self.passes
    }
}

/// The normals pass as compiled: `input.wgsl`'s uniform and bindings, then `normals.wgsl`.
pub fn normals_source() -> String {
    format!("{INPUT}\n{NORMALS}")
}
