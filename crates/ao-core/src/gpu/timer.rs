//! GPU time per pass from timestamp queries written at pass boundaries (`Features::TIMESTAMP_QUERY`).
//!
//! Where the device has no timestamps, `GpuTimer` hands out `None` and reports nothing; callers that still
//! need a number time whole submissions on the CPU instead.

use crate::AoError;

/// Hands out begin/end timestamp slots for labelled passes, then reads their durations back.
pub struct GpuTimer {
    queries: Option<Queries>,
    labels: Vec<&'static str>,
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
        Self { queries, labels: Vec::new(), capacity: max_passes }
    }

    /// Whether this timer writes timestamps.
    pub fn enabled(&self) -> bool {
        self.queries.is_some()
    }

    fn slot(&mut self, label: &'static str) -> Option<(&wgpu::QuerySet, u32)> {
        let queries = self.queries.as_ref()?;
        if self.labels.len() as u32 >= self.capacity {
            return None;
        }
        let index = self.labels.len() as u32 * 2;
        self.labels.push(label);
        Some((&queries.set, index))
    }

    /// Timestamp writes for a compute pass called `label`.
    pub fn compute_pass(&mut self, label: &'static str) -> Option<wgpu::ComputePassTimestampWrites<'_>> {
        self.slot(label).map(|(query_set, i)| wgpu::ComputePassTimestampWrites {
            query_set,
            beginning_of_pass_write_index: Some(i),
            end_of_pass_write_index: Some(i + 1),
        })
    }

    /// Timestamp writes for a render pass called `label`.
    pub fn render_pass(&mut self, label: &'static str) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        self.slot(label).map(|(query_set, i)| wgpu::RenderPassTimestampWrites {
            query_set,
            beginning_of_pass_write_index: Some(i),
            end_of_pass_write_index: Some(i + 1),
        })
    }

    /// Records the resolve of this frame's queries; call once, after the last timed pass.
    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        if let Some(q) = &self.queries {
            let used = self.labels.len() as u32 * 2;
            if used > 0 {
                encoder.resolve_query_set(&q.set, 0..used, &q.resolve, 0);
                encoder.copy_buffer_to_buffer(&q.resolve, 0, &q.read, 0, u64::from(used) * 8);
            }
        }
    }

    /// Waits for the frame and returns (label, milliseconds) per timed pass, then forgets the labels so the
    /// timer can be used for the next frame.
    pub fn read(&mut self, device: &wgpu::Device) -> Result<Vec<(&'static str, f64)>, AoError> {
        let labels = std::mem::take(&mut self.labels);
        let Some(q) = &self.queries else { return Ok(Vec::new()) };
        if labels.is_empty() {
            return Ok(Vec::new());
        }
        let bytes = u64::from(labels.len() as u32 * 2) * 8;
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
        Ok(labels
            .iter()
            .enumerate()
            .map(|(i, label)| {
                let ticks = stamps[2 * i + 1].saturating_sub(stamps[2 * i]);
                (*label, ticks as f64 * period * 1e-6)
            })
            .collect())
    }
}
