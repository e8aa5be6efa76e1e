//! The window: winit for the event loop, egui (egui-winit, egui-wgpu) for the controls. The 3-D view is
//! rendered by `Viewer` into its own display texture at the view's size (times the render scale) and shown
//! by egui as an image. Resize, minimise (0x0), DPI changes and lost or outdated surfaces are handled;
//! errors in the frame are shown once and the previous state stays.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{anyhow, Context, Result};
use ao_core::gpu::GpuContext;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

use crate::gpu::render::Renderer;
use crate::model::scene::SceneSource;
use crate::window::input::HeldEvents;
use crate::window::state::{Action, UiState};
use crate::window::viewer::{Viewer, WindowOptions};
use crate::window::{ui, viewport};

/// The proportional (Ubuntu Light) and monospace (Hack) fonts egui uses by default.
fn fonts() -> egui::FontDefinitions {
    let mut fonts = egui::FontDefinitions::empty();
    for (name, bytes) in [("ubuntu_light", epaint_default_fonts::UBUNTU_LIGHT), ("hack", epaint_default_fonts::HACK_REGULAR)] {
        fonts.font_data.insert(name.into(), Arc::new(egui::FontData::from_static(bytes)));
    }
    fonts.families.insert(egui::FontFamily::Proportional, vec!["ubuntu_light".into(), "hack".into()]);
    fonts.families.insert(egui::FontFamily::Monospace, vec!["hack".into(), "ubuntu_light".into()]);
    fonts
}

/// Opens the window and runs until it closes (or, with `--screenshot`, until the screenshot is saved).
pub fn run(args: WindowOptions) -> Result<()> {
    let event_loop = EventLoop::new().context("cannot open a window (is there a display? under CI use xvfb-run)")?;
    event_loop.set_control_flow(ControlFlow::Wait);
    let mut app = App { args, running: None, result: Ok(()) };
    event_loop.run_app(&mut app).context("event loop")?;
    app.result
}

struct App {
    args: WindowOptions,
    running: Option<Running>,
    result: Result<()>,
}

struct Running {
    window: Arc<Window>,
    instance: wgpu::Instance,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    egui_ctx: egui::Context,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    texture: Option<egui::TextureId>,
    viewer: Viewer,
    ui: UiState,
    frames: u32,
    last_error: Option<String>,
    /// When egui wants the next frame, if it asked for one later rather than now.
    repaint_at: Option<std::time::Instant>,
    /// Whether the last frame's render size was clamped to the adapter (the overlay says so).
    clamped: bool,
    /// Fault injection for tests: destroy the device before this frame (`AO_VIEWER_LOSE_DEVICE_AT_FRAME`).
    lose_device_at: Option<u32>,
    /// `AO_VIEWER_LOG_FRAMES`: one line on stderr per frame with the window and render sizes (for tests).
    log_frames: bool,
    /// Fault injection for tests: every frame waits this long before it reads its input
    /// (`AO_VIEWER_SLOW_FRAME_MS`), so events arrive in batches as on a slow adapter.
    slow_frame: Option<std::time::Duration>,
    /// Input cut from a frame after a button's release, for the next frame.
    held: HeldEvents,
}

/// The egui context with our fonts, and its winit state, for a device with `max_texture_side`.
fn egui_context(window: &Window, max_texture_side: usize) -> (egui::Context, egui_winit::State) {
    let ctx = egui::Context::default();
    ctx.set_fonts(fonts());
    // A steady text cursor: a blinking one repaints the whole UI twice a second while a field has the
    // focus, which on a software adapter is a busy CPU for nothing.
    // Tooltips narrower than egui's 500 points, so one covers fewer of the controls around it.
    ctx.all_styles_mut(|style| {
        style.visuals.text_cursor.blink = false;
        style.spacing.tooltip_width = 300.0;
    });
    let state = egui_winit::State::new(ctx.clone(), egui::ViewportId::ROOT, window, Some(window.scale_factor() as f32), None, Some(max_texture_side));
    (ctx, state)
}

impl Running {
    fn new(event_loop: &ActiveEventLoop, args: &WindowOptions) -> Result<Self> {
        let (w, h) = args.size;
        let attributes = Window::default_attributes().with_title("ao-viewer: Alchemy ambient obscurance").with_inner_size(winit::dpi::PhysicalSize::new(w, h));
        let window = Arc::new(event_loop.create_window(attributes).context("cannot create the window")?);
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        let surface = instance.create_surface(window.clone()).context("cannot create a surface for the window")?;
        let adapter = pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(&instance, Some(&surface)))
            .map_err(|e| anyhow!(ao_core::AoError::NoAdapter(e.to_string())))?;
        let ctx = GpuContext::from_adapter(adapter)?;
        let caps = surface.get_capabilities(&ctx.adapter);
        let format = caps.formats.iter().copied().find(|f| !f.is_srgb()).or(caps.formats.first().copied()).context("the surface offers no format")?;
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps.alpha_modes.first().copied().unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
            color_space: Default::default(),
        };
        surface.configure(&ctx.device, &config);
        let (egui_ctx, egui_state) = egui_context(&window, ctx.device.limits().max_texture_dimension_2d as usize);
        let egui_renderer = egui_wgpu::Renderer::new(&ctx.device, format, egui_wgpu::RendererOptions::default());
        let renderer = Renderer::new(ctx)?;
        let mut viewer = Viewer::new(renderer, args)?;
        eprintln!("{}", viewer.loaded.scene.summary());
        let (mut recent, note) = crate::files::recent::Recent::load();
        if let Some(note) = note {
            viewer.report(Err(anyhow::anyhow!(note)));
        }
        // A scene opened from the command line is on the list like one opened in the window.
        if let SceneSource::File(path) = SceneSource::parse(&args.scene.scene) {
            if let Err(e) = recent.add(&path) {
                viewer.report(Err(e));
            }
        }
        let lose_device_at = std::env::var("AO_VIEWER_LOSE_DEVICE_AT_FRAME").ok().and_then(|v| v.parse().ok());
        let log_frames = std::env::var_os("AO_VIEWER_LOG_FRAMES").is_some();
        let slow_frame = std::env::var("AO_VIEWER_SLOW_FRAME_MS").ok().and_then(|v| v.parse().ok()).map(std::time::Duration::from_millis);
        Ok(Self {
            window,
            instance,
            surface,
            config,
            egui_ctx,
            egui_state,
            egui_renderer,
            texture: None,
            viewer,
            ui: UiState { recent, ..UiState::default() },
            frames: 0,
            last_error: None,
            repaint_at: None,
            clamped: false,
            lose_device_at,
            log_frames,
            slow_frame,
            held: HeldEvents::default(),
        })
    }

    fn resize(&mut self, width: u32, height: u32) {
        if width == 0 || height == 0 {
            return; // minimised: keep the old configuration until the window comes back
        }
        let max = self.viewer.renderer.ctx.device.limits().max_texture_dimension_2d;
        self.config.width = width.min(max);
        self.config.height = height.min(max);
        self.surface.configure(&self.viewer.renderer.ctx.device, &self.config);
    }

    /// The device was lost: a new device on a new adapter, the surface configured for it, egui's renderer
    /// and context made again (their textures lived on the old device), and the viewer's renderer rebuilt
    /// with the scene uploaded again. Parameters, camera, views and the pin stay.
    fn recover_device(&mut self, reason: &str) -> Result<()> {
        eprintln!("error: GPU device lost ({reason}); rebuilding the renderer");
        let failed = |e: anyhow::Error| anyhow!("the GPU device was lost ({reason}) and could not be made again: {e:#}");
        let adapter = pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(&self.instance, Some(&self.surface)))
            .map_err(|e| failed(anyhow!(ao_core::AoError::NoAdapter(e.to_string()))))?;
        let ctx = GpuContext::from_adapter(adapter).map_err(|e| failed(e.into()))?;
        self.surface.configure(&ctx.device, &self.config);
        self.egui_renderer = egui_wgpu::Renderer::new(&ctx.device, self.config.format, egui_wgpu::RendererOptions::default());
        (self.egui_ctx, self.egui_state) = egui_context(&self.window, ctx.device.limits().max_texture_dimension_2d as usize);
        self.texture = None;
        self.ui.forget_textures();
        self.last_error = None;
        let message = self.viewer.recover(ctx).map_err(failed)?;
        eprintln!("{message}");
        self.viewer.report(Ok(format!("The GPU device was lost ({reason}); {message}.")));
        Ok(())
    }

    fn apply(&mut self, action: Action) -> bool {
        let result = match action {
            Action::OpenPath(path) if SceneSource::of_path(&path) == SceneSource::Builtin => self.viewer.open_scene(SceneSource::BUILTIN),
            Action::OpenPath(path) => {
                let opened = self.viewer.open_path(&path);
                if opened.is_ok() {
                    self.remember(&path);
                }
                opened
            }
            Action::SavePreset(path) => {
                let saved = self.viewer.save_preset(&path);
                // The panel's preset field shows where the last preset went, however it was saved.
                if saved.is_ok() {
                    self.ui.preset_text = path.display().to_string();
                }
                saved
            }
            Action::Screenshot => self.viewer.screenshot(None),
            Action::ScreenshotTo(path) => self.viewer.screenshot(Some(&path)),
            Action::OpenDialog(purpose) => {
                use crate::window::dialog::{FileDialog, Purpose};
                // Open starts where the last opened file was; saving starts in the screenshot folder (for
                // screenshots) or the working folder, with the name the panel shows.
                let last = self.ui.recent.files.first().and_then(|f| f.parent().map(std::path::Path::to_path_buf));
                let (dir, name) = match purpose {
                    Purpose::Open => (last.unwrap_or_else(|| PathBuf::from(".")), String::new()),
                    Purpose::SavePreset => {
                        let last = PathBuf::from(self.ui.preset_text.trim());
                        let dir = last.parent().filter(|d| d.is_dir()).map_or_else(|| PathBuf::from("."), std::path::Path::to_path_buf);
                        (dir, last.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default())
                    }
                    Purpose::SaveScreenshot => {
                        let dir = if self.viewer.screenshots.dir.is_dir() { self.viewer.screenshots.dir.clone() } else { PathBuf::from(".") };
                        (dir, "view.png".into())
                    }
                };
                self.ui.dialog = Some(FileDialog::new(purpose, &dir, &name, self.ui.recent.existing()));
                return false;
            }
            Action::FrameAll => {
                self.viewer.frame_all();
                return false;
            }
            Action::Pin => self.viewer.pin_current(),
            Action::Flick => {
                if self.viewer.measured.pin.is_some() {
                    self.viewer.measured.compare_mode = crate::window::compare::CompareMode::Flick;
                    self.viewer.compare.flick_pin = !self.viewer.compare.flick_pin;
                }
                return false;
            }
            Action::TraceReference => self.viewer.start_reference(self.ui.reference_kind, self.ui.reference_spp),
            Action::CycleReference => self.viewer.cycle_reference(),
            Action::Measure => self.viewer.start_measure(),
            Action::ShowView(view) => {
                self.viewer.show_view(view);
                return false;
            }
            Action::Quit => return true,
        };
        self.viewer.report(result);
        false
    }

    /// Puts an opened file on the recent list; a list that cannot be saved is said once and kept for the run.
    fn remember(&mut self, path: &std::path::Path) {
        if SceneSource::of_path(path) == SceneSource::Builtin {
            return;
        }
        if let Err(e) = self.ui.recent.add(path) {
            self.viewer.report(Err(e));
        }
    }

    /// One frame: UI, the 3-D view if anything changed, egui on top. Returns true to quit.
    fn redraw(&mut self, screenshot: Option<&PathBuf>, frames_before_screenshot: u32) -> Result<bool> {
        if self.lose_device_at == Some(self.frames) {
            self.lose_device_at = None;
            self.viewer.renderer.ctx.device.destroy();
        }
        if let Some(reason) = self.viewer.renderer.ctx.lost() {
            self.recover_device(&reason)?;
        }
        if let Some(wait) = self.slow_frame {
            std::thread::sleep(wait);
        }
        let input = self.held.frame(self.egui_state.take_egui_input(&self.window));
        let mut actions = Vec::new();
        let clamped = self.clamped;
        let full = self.egui_ctx.run_ui(input, |ui| {
            actions.extend(ui::shortcuts(ui.ctx(), &mut self.ui));
            let mut panel = None;
            if self.ui.show_panel {
                // On a small window the panel gives way: at most 55% of the width below 755 points (it
                // kept 415 points of a 500-point window and left the 3-D view 80), and back at its 415 when
                // the window grows again (a width only clamped from above stayed as the small window left it).
                let most = (0.55 * ui.max_rect().width()).max(240.0);
                let least = 415f32.min(most);
                let shown = egui::Panel::right("controls").resizable(true).default_size(least).size_range(least..=most.max(least)).show(ui, |ui| {
                    actions.extend(ui::side_panel(ui, &mut self.viewer, &mut self.ui));
                });
                panel = Some(shown.response.rect);
            }
            // A drag that started in the panel: a slider moving (the view's own drags move the camera).
            let pressed_at = ui.ctx().input(|i| i.pointer.press_origin());
            let dragging = ui.ctx().dragged_id().is_some() && panel.zip(pressed_at).is_some_and(|(rect, at)| rect.contains(at));
            self.viewer.set_slider_drag(dragging);
            egui::CentralPanel::default().frame(egui::Frame::NONE).show(ui, |ui| {
                viewport::view_panel(ui, &mut self.viewer, &mut self.ui, self.texture, clamped);
            });
            actions.extend(ui::file_dialog(ui.ctx(), &mut self.ui));
        });
        // The size the UI just gave the 3-D view, so a frame after a resize renders at the new size instead
        // of showing the old image stretched until the next input.
        let (render_w, render_h, clamped) = self.viewer.render_size(self.ui.view_size_px.0, self.ui.view_size_px.1);
        self.clamped = clamped;
        let mut full = full;
        self.egui_state.handle_platform_output(&self.window, std::mem::take(&mut full.platform_output));
        let mut quit = false;
        for action in actions {
            quit |= self.apply(action);
        }

        // The 3-D view, at the size the panel had.
        let device = self.viewer.renderer.ctx.device.clone();
        if self.viewer.ensure_targets(render_w, render_h) || self.texture.is_none() {
            if let Some(targets) = self.viewer.targets() {
                let view = targets.display_view_for_ui();
                match self.texture {
                    Some(id) => self.egui_renderer.update_egui_texture_from_wgpu_texture(&device, &view, wgpu::FilterMode::Linear, id),
                    None => self.texture = Some(self.egui_renderer.register_native_texture(&device, &view, wgpu::FilterMode::Linear)),
                }
            }
        }
        match self.viewer.render() {
            Ok(()) => self.last_error = None,
            // A device lost during the frame is rebuilt at the start of the next one.
            Err(_) if self.viewer.renderer.ctx.lost().is_some() => {
                self.window.request_redraw();
                return Ok(quit);
            }
            Err(e) => {
                let text = format!("{e:#}");
                // A failing frame fails again every frame: say it once.
                if self.last_error.as_deref() != Some(text.as_str()) {
                    self.viewer.report(Err(anyhow!(text.clone())));
                    self.last_error = Some(text);
                }
            }
        }
        self.frames += 1;
        if self.log_frames {
            eprintln!("frame {}: window {}x{}, rendered {render_w}x{render_h}", self.frames, self.config.width, self.config.height);
        }
        if let Some(path) = screenshot {
            if self.frames >= frames_before_screenshot.max(1) {
                let message = self.viewer.screenshot(Some(path))?;
                eprintln!("{message}");
                return Ok(true);
            }
            self.window.request_redraw();
        }

        // egui on top of everything, into the surface.
        let delay = full.viewport_output.get(&egui::ViewportId::ROOT).map(|v| v.repaint_delay).unwrap_or(std::time::Duration::MAX);
        if !self.paint_ui(full) {
            self.window.request_redraw();
            return Ok(quit);
        }
        if delay.is_zero() || self.viewer.dirty || self.held.waiting() {
            self.window.request_redraw();
        } else {
            // A later repaint egui asked for (a progress bar), woken by the event loop's timer.
            self.repaint_at = std::time::Instant::now().checked_add(delay);
        }
        Ok(quit)
    }

    /// Tessellates and paints this frame's UI into the window's surface and presents it; false when the
    /// surface had no texture to give (it is reconfigured when outdated), so the frame must be drawn again.
    fn paint_ui(&mut self, full: egui::FullOutput) -> bool {
        let (device, queue) = (self.viewer.renderer.ctx.device.clone(), self.viewer.renderer.ctx.queue.clone());
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&device, &self.config);
                return false;
            }
            _ => return false,
        };
        let ppp = full.pixels_per_point;
        let jobs = self.egui_ctx.tessellate(full.shapes, ppp);
        for (id, deltas) in &full.textures_delta.set {
            for delta in deltas {
                self.egui_renderer.update_texture(&device, &queue, *id, delta);
            }
        }
        let screen = egui_wgpu::ScreenDescriptor { size_in_pixels: [self.config.width, self.config.height], pixels_per_point: ppp };
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("egui") });
        let extra = self.egui_renderer.update_buffers(&device, &queue, &mut encoder, &jobs, &screen);
        {
            let view = frame.texture.create_view(&Default::default());
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui_pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color { r: 0.1, g: 0.1, b: 0.1, a: 1.0 }), store: wgpu::StoreOp::Store },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            self.egui_renderer.render(&mut pass.forget_lifetime(), &jobs, &screen);
        }
        queue.submit(extra.into_iter().chain([encoder.finish()]));
        queue.present(frame);
        for id in &full.textures_delta.free {
            self.egui_renderer.free_texture(id);
        }
        true
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.running.is_some() {
            return;
        }
        match Running::new(event_loop, &self.args) {
            Ok(running) => {
                running.window.request_redraw();
                self.running = Some(running);
            }
            Err(e) => {
                self.result = Err(e);
                event_loop.exit();
            }
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(running) = self.running.as_mut() else { return };
        match running.repaint_at {
            Some(at) if at <= std::time::Instant::now() => {
                running.repaint_at = None;
                running.window.request_redraw();
                event_loop.set_control_flow(ControlFlow::Wait);
            }
            Some(at) => event_loop.set_control_flow(ControlFlow::WaitUntil(at)),
            None => event_loop.set_control_flow(ControlFlow::Wait),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(running) = self.running.as_mut() else { return };
        // Tab hides the panel unless a text field is being edited; egui never sees it, so it cannot move the
        // keyboard focus to a widget (which used to leave every shortcut dead).
        if let WindowEvent::KeyboardInput { event: key, .. } = &event {
            if key.logical_key == winit::keyboard::Key::Named(winit::keyboard::NamedKey::Tab) && !running.egui_ctx.text_edit_focused() {
                if key.state.is_pressed() && !key.repeat {
                    running.ui.show_panel = !running.ui.show_panel;
                    running.egui_ctx.memory_mut(|m| {
                        if let Some(id) = m.focused() {
                            m.surrender_focus(id);
                        }
                    });
                    running.window.request_redraw();
                }
                return;
            }
            // Numpad 5 switches perspective and orthographic, as in Blender; egui would read it as the 5
            // above the letters (the normals view), so it never sees it either.
            if key.physical_key == winit::keyboard::PhysicalKey::Code(winit::keyboard::KeyCode::Numpad5) && !running.egui_ctx.text_edit_focused() {
                if key.state.is_pressed() && !key.repeat {
                    let message = running.viewer.toggle_projection();
                    running.viewer.report(Ok(message));
                    running.window.request_redraw();
                    // One frame more: egui sizes the message's box from the frame before, and the overlay
                    // shows the new projection's times only after it has rendered.
                    running.egui_ctx.request_repaint();
                }
                return;
            }
        }
        let response = running.egui_state.on_window_event(&running.window, &event);
        // egui-winit asks for a repaint after every event, RedrawRequested included; honouring it there
        // would redraw forever. Its own repaint requests arrive through the frame's repaint delay.
        let wants_repaint = response.repaint && !matches!(event, WindowEvent::RedrawRequested);
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                running.resize(size.width, size.height);
                running.window.request_redraw();
            }
            WindowEvent::ScaleFactorChanged { .. } => running.window.request_redraw(),
            WindowEvent::DroppedFile(path) => {
                let result = running.viewer.open_path(&path);
                running.viewer.report(result);
                running.window.request_redraw();
            }
            WindowEvent::RedrawRequested => {
                let size = running.window.inner_size();
                if size.width == 0 || size.height == 0 {
                    return;
                }
                match running.redraw(self.args.screenshot.as_ref(), self.args.frames) {
                    Ok(true) => event_loop.exit(),
                    Ok(false) => {}
                    Err(e) => {
                        self.result = Err(e);
                        event_loop.exit();
                    }
                }
            }
            _ => {}
        }
        if wants_repaint {
            running.window.request_redraw();
        }
    }
}
