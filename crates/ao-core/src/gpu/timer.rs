//! GPU time per pass from timestamp queries written at pass boundaries (`Features::TIMESTAMP_QUERY`).
//!
//! Where the device has no timestamps, `GpuTimer` hands out `None` and reports nothing; callers that still
//! need a number time whole submissions on the CPU instead.

use crate::error::AoError;

/// A pass of a frame, as its timings name it: the AO passes of this crate and the frame's own passes
/// around them (the G-buffer before, the shading after).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Pass {
    /// The frame's G-buffer pass, which renders the linear depth and normals the AO passes read.
    GBuffer,
    /// s = 0: the raw target cleared to A = 1 instead of estimated.
    AoClear,
    /// The obscurance estimate into the raw target (timed on the CPU: its whole submission, the depth
    /// pyramid included).
    AoEstimate,
    /// The raw estimate made again from the sums an earlier estimate kept, for another strength or
    /// contrast (`AoPasses::record_reshape`), instead of the estimate.
    AoReshape,
    /// Accumulation over frames (`temporal = accumulate`): the reprojection and blend, and the copy of
    /// its result into the raw target.
    AoTemporal,
    /// Both filter passes, where they are timed together (on the CPU, one submission).
    AoFilter,
    /// The filter's horizontal pass, from the raw target into the intermediate one.
    AoFilterH,
    /// The filter's vertical pass, from the intermediate target into the filtered one.
    AoFilterV,
    /// The frame's shading pass, which applies the AO.
    Shade,
}

impl Pass {
    /// The pass's name in output (JSON keys, tables, the overlay), also its GPU label.
    pub fn label(self) -> &'static str {
        match self {
            Pass::GBuffer => "gbuffer",
            Pass::AoClear => "ao_clear",
            Pass::AoEstimate => "ao_estimate",
            Pass::AoReshape => "ao_reshape",
            Pass::AoTemporal => "ao_temporal",
            Pass::AoFilter => "ao_filter",
            Pass::AoFilterH => "ao_filter_h",
            Pass::AoFilterV => "ao_filter_v",
            Pass::Shade => "shade",
        }
    }

    /// Whether the pass belongs to AO (what the AO time of a frame sums).
    pub fn is_ao(self) -> bool {
        matches!(self, Pass::AoClear | Pass::AoEstimate | Pass::AoReshape | Pass::AoTemporal | Pass::AoFilter | Pass::AoFilterH | Pass::AoFilterV)
    }

    /// Whether the pass is (part of) the reconstruction filter.
    pub fn is_filter(self) -> bool {
        matches!(self, Pass::AoFilter | Pass::AoFilterH | Pass::AoFilterV)
    }
}

/// One pass's time in a frame. `kept`: the pass did not run because what it made last frame still held
/// (its `ms` is then 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassTime {
    /// Which pass.
    pub pass: Pass,
    /// Its GPU time (or, without timestamps, its submission's wall time), ms.
    pub ms: f64,
    /// The pass was skipped and last frame's result reused.
    pub kept: bool,
}

impl PassTime {
    /// A pass that ran and took `ms` milliseconds.
    pub fn ran(pass: Pass, ms: f64) -> Self {
        Self { pass, ms, kept: false }
    }

    /// A pass that did not run because its last result still held (0 ms).
    pub fn kept(pass: Pass) -> Self {
        Self { pass, ms: 0.0, kept: true }
    }
}

/// Hands out begin/end timestamp slots for passes, then reads their durations back.
pub struct GpuTimer {
    queries: Option<Queries>,
    passes: Vec<Pass>,
    capacity: u32,
}

struct Queries {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    read: wgpu::Buffer,
    period_ns: f32,
}

impl GpuTimer {
    /// A timer for up to `max_passes` passes per frame; inert when `enabled` is false.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, enabled: bool, max_passes: u32) -> Self {
        let count = max_passes * 2;
        let queries = enabled.then(|| {
            let size = u64::from(count) * 8;
            Queries {
                set: device.create_query_set(&wgpu::QuerySetDescriptor { label: Some("ao_timer_queries"), ty: wgpu::QueryType::Timestamp, count }),
                resolve: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("ao_timer_resolve"),
                    size,
                    usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                    mapped_at_creation: false,
                }),
                read: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("ao_timer_read"),
                    size,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
                period_ns: queue.get_timestamp_period(),
            }
        });
        Self { queries, passes: Vec::new(), capacity: max_passes }
    }

    /// Whether this timer writes timestamps.
    pub fn enabled(&self) -> bool {
        self.queries.is_some()
    }

    fn slot(&mut self, pass: Pass) -> Option<(&wgpu::QuerySet, u32)> {
        let queries = self.queries.as_ref()?;
        if self.passes.len() as u32 >= self.capacity {
            return None;
        }
        let index = self.passes.len() as u32 * 2;
        self.passes.push(pass);
        Some((&queries.set, index))
    }

    /// Timestamp writes for the compute pass `pass`.
    pub fn compute_pass(&mut self, pass: Pass) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        self.slot(pass).map(|(query_set, i)| wgpu::ComputePassTimestampWrites {
            query_set,
            beginning_of_pass_write_index: Some(i),
            end_of_pass_write_index: Some(i + 1),
        })
    }

    /// Timestamp writes for the render pass `pass`.
    pub fn render_pass(&mut self, pass: Pass) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        self.slot(pass).map(|(query_set, i)| wgpu::RenderPassTimestampWrites {
            query_set,
            beginning_of_pass_write_index: Some(i),
            end_of_pass_write_index: Some(i + 1),
        })
    }

    /// Records the resolve of this frame's queries; call once, after the last timed pass.
    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        if let Some(q) = &self.queries {
            let used = self.passes.len() as u32 * 2;
            if used > 0 {
                encoder.resolve_query_set(&q.set, 0..used, &q.resolve, 0);
                encoder.copy_buffer_to_buffer(&q.resolve, 0, &q.read, 0, u64::from(used) * 8);
            }
        }
    }

    /// Waits for the frame and returns the time of each timed pass, then forgets the passes so the timer
    /// can be used for the next frame.
    pub fn read(&mut self, device: &wgpu::Device) -> Result<Vec<PassTime>, AoError> {
        let passes = std::mem::take(&mut self.passes);
        let Some(q) = &self.queries else { return Ok(Vec::new()) };
        if passes.is_empty() {
            return Ok(Vec::new());
        }
        let bytes = u64::from(passes.len() as u32 * 2) * 8;
        let slice = q.read.slice(0..bytes);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| AoError::Readback(e.to_string()))?;
        rx.recv().map_err(|e| AoError::Readback(e.to_string()))?.map_err(|e| AoError::Readback(e.to_string()))?;
        let stamps: Vec<u64> = {
            let data = slice.get_mapped_range().map_err(|e| AoError::Readback(e.to_string()))?;
            bytemuck::pod_collect_to_vec(&data)
        };
        q.read.unmap();
        let period = f64::from(q.period_ns);
        Ok(passes
            .iter()
            .enumerate()
            .map(|(i, pass)| {
                let ticks = stamps[2 * i + 1].saturating_sub(stamps[2 * i]);
                PassTime::ran(*pass, ticks as f64 * period * 1e-6)
            })
            .collect())
    }
}
