//! The viewer's state, apart from the window: the scene, the parameters, the camera, the views, the
//! renderer and its targets, and the operations the controls trigger (open a scene, load or save a preset,
//! take a screenshot, restore a screenshot's recipe). Every operation that can fail reports its error and
//! leaves the current scene and settings as they were.

mod jobs;
mod lit_reference;
mod parts;
mod pin;
mod reference;
mod scene_rule;
mod split;
mod tuning;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{bail, Context, Result};
use ao_core::AoParams;

use crate::files::output;
use crate::files::recipe::Recipe;
use crate::gpu::render::{FrameTargets, GpuScene, Present, Renderer, ViewSpec};
use crate::measure::session::{load_scene, prepare, resolve_params, SceneSpec};
use crate::model::camera::{Camera, OrbitController};
use crate::model::environment::Environment;
use crate::model::scene::Scene;
use crate::window::compare::CompareMode;
pub use parts::{CompareView, Drag, LastFrame, Loaded, Measured, ReferenceView, Screenshots, DEFAULT_DRAG_BUDGET_MS};

/// What the window opens with.
#[derive(Clone, Debug)]
pub struct WindowOptions {
    pub scene: SceneSpec,
    /// Window size (the 3-D view gets what the side panel leaves).
    pub size: (u32, u32),
    pub view: ViewSpec,
    /// The method right of the divider when the view is split (`None`: the live one).
    pub right_method: Option<ao_core::Method>,
    /// Save a screenshot of the 3-D view after `frames` frames, then exit.
    pub screenshot: Option<std::path::PathBuf>,
    pub frames: u32,
    /// Where screenshots go (`None`: `files::recent::default_screenshot_dir`).
    pub screenshot_dir: Option<PathBuf>,
}

/// What the 3-D view shows this frame, decided from the View menu, the Reference section and the Compare
/// section together: the viewport draws it and a screenshot saves it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shown {
    /// The live render of the View menu's view (or split).
    Live,
    /// The finished reference, current for this view, as grey.
    Reference,
    /// The live filtered AO minus the current reference, signed.
    ReferenceError,
    /// The pin against the live view, in this mode (never `Off`; wipe, flick and difference become side
    /// by side when the two cannot be laid over each other).
    Compare(CompareMode),
}

/// How long a message that is not an error stays over the 3-D view.
pub const NOTICE_SECONDS: f32 = 6.0;

/// A message shown over the 3-D view: an error until dismissed, anything else for `NOTICE_SECONDS`.
#[derive(Clone, Debug, PartialEq)]
pub struct Notice {
    pub text: String,
    pub is_error: bool,
    pub since: std::time::Instant,
}

impl Notice {
    pub fn info(text: impl Into<String>) -> Self {
        Self { text: text.into(), is_error: false, since: std::time::Instant::now() }
    }
    /// Whether it has been shown long enough to go.
    pub fn expired(&self) -> bool {
        !self.is_error && self.since.elapsed().as_secs_f32() > NOTICE_SECONDS
    }
}

pub struct Viewer {
    pub renderer: Renderer,
    /// The scene on screen and what came with it.
    pub loaded: Loaded,
    pub params: AoParams,
    pub controller: OrbitController,
    /// The Camera path section's path and playback.
    pub player: crate::window::player::PathPlayer,
    pub view: ViewSpec,
    /// Render resolution as a fraction of the view's pixels.
    pub render_scale: f32,
    targets: Option<FrameTargets>,
    /// What the last frame took and was rendered with.
    pub last_frame: LastFrame,
    /// How a slider drag renders.
    pub drag: Drag,
    /// What the scene has been measured and compared against; forgotten with the scene.
    pub measured: Measured,
    /// How the pin and the split are shown (kept across scenes).
    pub compare: CompareView,
    pub notice: Option<Notice>,
    /// Set when anything that changes the image changed.
    pub dirty: bool,
    pub screenshots: Screenshots,
    /// The Measure panel sweeps every method (each over its own settings) instead of the live one only.
    pub measure_all_methods: bool,
    /// Whether σ is moved with r (keeping σ/r) when the radius changes in the panel.
    pub sigma_follows_radius: bool,
    /// The opening view frames the scene: frame it again once the view's size (its aspect) is known.
    reframe: bool,
}

fn scale_of(scene: &Scene) -> f32 {
    let d = scene.bounds().diagonal();
    if d.is_finite() && d > 0.0 {
        d
    } else {
        1.0
    }
}

impl Viewer {
    pub fn new(renderer: Renderer, args: &WindowOptions) -> Result<Self> {
        // Framed at 16:9 for now; framed again for the view's own aspect when its size is first known.
        let job = prepare(&args.scene, 16.0 / 9.0)?;
        let reframe = args.scene.camera.is_none() && job.scene.cameras.is_empty();
        let mut renderer = renderer;
        // Interactive frames redo only what changed (an AO slider: AO and shading; the exposure: shading).
        renderer.reuse = true;
        renderer.ao_normal_maps = job.ao_normal_maps;
        if let Some(env) = &job.environment {
            renderer.set_environment(env.clone());
        }
        let gpu_scene = Arc::new(GpuScene::new(&renderer, &job.scene));
        let default_params = job.scene.default_params();
        let controller = OrbitController::from_camera(&job.camera, scale_of(&job.scene));
        let summary = job.scene.summary();
        Ok(Self {
            renderer,
            loaded: Loaded {
                timeline: crate::window::timeline::Timeline::of(&job.scene),
                scene: job.scene,
                source: args.scene.scene.clone(),
                gpu: gpu_scene,
                environment_path: args.scene.env.clone(),
                default_params,
            },
            params: job.params,
            controller,
            view: args.view,
            render_scale: 1.0,
            targets: None,
            last_frame: LastFrame { params: job.params, ..LastFrame::default() },
            drag: Drag::default(),
            measured: Measured::default(),
            compare: CompareView { right_method: args.right_method, ..CompareView::default() },
            notice: Some(Notice::info(summary)),
            dirty: true,
            player: Default::default(),
            screenshots: Screenshots { dir: args.screenshot_dir.clone().unwrap_or_else(crate::files::recent::default_screenshot_dir), count: 0 },
            measure_all_methods: false,
            sigma_follows_radius: true,
            reframe,
        })
    }

    pub fn report(&mut self, result: Result<String>) {
        match result {
            Ok(text) => self.notice = Some(Notice::info(text)),
            Err(e) => {
                let text = format!("{e:#}").replace('\n', " ");
                eprintln!("error: {text}");
                self.notice = Some(Notice { text, is_error: true, since: std::time::Instant::now() });
            }
        }
    }

    pub fn camera(&self) -> Camera {
        self.controller.camera()
    }

    /// Loads a scene; on failure the current one stays.
    pub fn open_scene(&mut self, source: &str) -> Result<String> {
        let scene = load_scene(source)?;
        self.loaded.gpu = Arc::new(GpuScene::new(&self.renderer, &scene));
        let d = scene.default_params();
        let kept = self.adopt_scene_params(&d);
        self.loaded.default_params = d;
        let camera = scene.default_camera(self.aspect());
        self.controller = OrbitController::from_camera(&camera, scale_of(&scene));
        self.loaded.source = source.to_string();
        let mut summary = scene.summary();
        if scene.cameras.is_empty() {
            // An enclosed scene (an atrium, a room) framed whole is seen from outside.
            summary.push_str("; framed from outside (it has no camera of its own): right-drag with W A S D flies in");
        }
        if !kept.is_empty() {
            summary.push_str(&format!("; kept from before: {} (Reset gives this scene's defaults)", kept.join(", ")));
        }
        self.loaded.timeline = crate::window::timeline::Timeline::of(&scene);
        self.loaded.scene = scene;
        // The last AO time was the scene before's.
        self.last_frame.ao_ms = None;
        let stopped = self.forget_measurements();
        if !stopped.is_empty() {
            summary.push_str(&format!("; stopped, as it was of the scene before: {}", stopped.join(", ")));
        }
        self.dirty = true;
        Ok(summary)
    }

    /// After the device was lost: builds the renderer again on `ctx`, uploads the scene (kept in memory) and
    /// the environment again, and keeps everything else (parameters, camera, views, pin, reference). The
    /// frame targets are made again at the next `ensure_targets`.
    pub fn recover(&mut self, ctx: ao_core::gpu::GpuContext) -> Result<String> {
        let adapter = ctx.adapter_description();
        let mut renderer = Renderer::new(ctx).context("rebuilding the renderer")?;
        renderer.lighting = self.renderer.lighting;
        renderer.reuse = self.renderer.reuse;
        renderer.back_faces = self.renderer.back_faces;
        renderer.ao_normal_maps = self.renderer.ao_normal_maps;
        renderer.fuse_upsample = self.renderer.fuse_upsample;
        // The split's scratch texture belonged to the lost device.
        self.compare.split_scratch = None;
        let mut note = String::new();
        if let Some(path) = &self.loaded.environment_path {
            match Environment::load(path) {
                Ok(env) => renderer.set_environment(env),
                Err(e) => {
                    note = format!("; the environment could not be read again ({e:#}), so the procedural sky is shown");
                    self.loaded.environment_path = None;
                }
            }
        }
        self.loaded.gpu = Arc::new(GpuScene::new(&renderer, &self.loaded.scene));
        self.renderer = renderer;
        self.targets = None;
        self.measured.comparison = None;
        self.dirty = true;
        Ok(format!("renderer rebuilt on {adapter} and {} uploaded again{note}", self.loaded.source))
    }

    /// The 3-D view's width over its height (16:9 before the first frame).
    pub fn aspect(&self) -> f32 {
        self.targets.as_ref().map(|t| t.width as f32 / t.height.max(1) as f32).unwrap_or(16.0 / 9.0)
    }

    /// Perspective to orthographic and back, the view's height at the target kept (numpad 5).
    pub fn toggle_projection(&mut self) -> String {
        self.controller.toggle_projection();
        self.dirty = true;
        match self.controller.projection {
            crate::model::camera::ProjectionKind::Orthographic => format!("orthographic, {} m tall", format_length(self.controller.ortho_height)),
            crate::model::camera::ProjectionKind::Perspective => format!("perspective, {:.0}° field of view", self.controller.fov_y_deg),
        }
    }

    /// The whole scene in view with a margin, at the current field of view and the view's aspect.
    pub fn frame_all(&mut self) {
        let camera = self.controller.camera().framed_like(&self.loaded.scene.bounds(), self.aspect());
        self.controller = OrbitController::from_camera(&camera, scale_of(&self.loaded.scene));
        self.dirty = true;
    }

    /// Looks through a camera file (a shipped one from the camera menu, say); on failure the camera stays.
    pub fn use_camera_file(&mut self, path: &Path) -> Result<String> {
        let camera = Camera::load(path)?;
        self.controller = OrbitController::from_camera(&camera, scale_of(&self.loaded.scene));
        self.dirty = true;
        Ok(format!("camera {}", crate::files::shipped::name_of(path).unwrap_or_else(|| path.display().to_string())))
    }

    /// Moves the live view to the pin's camera and view, so the two can be laid over each other again.
    pub fn go_to_pin(&mut self) -> Result<String> {
        let pin = self.measured.pin.as_ref().context("nothing is pinned")?;
        self.controller = OrbitController::from_camera(&pin.recipe.camera, scale_of(&self.loaded.scene));
        self.view = pin.recipe.view;
        self.dirty = true;
        Ok("back at A's camera and view".into())
    }

    pub fn use_scene_camera(&mut self, index: usize) {
        if let Some(c) = self.loaded.scene.cameras.get(index) {
            self.controller = OrbitController::from_camera(&c.camera, scale_of(&self.loaded.scene));
            self.dirty = true;
        }
    }

    pub fn open_environment(&mut self, path: &Path) -> Result<String> {
        let env = Environment::load(path)?;
        let said = format!("environment: {}", env.name);
        self.renderer.set_environment(env);
        self.loaded.environment_path = Some(path.to_path_buf());
        self.dirty = true;
        Ok(said)
    }

    pub fn procedural_environment(&mut self) {
        self.renderer.set_environment(Environment::procedural());
        self.loaded.environment_path = None;
        self.dirty = true;
    }

    /// Applies a preset on top of the current parameters; any bad key leaves them untouched.
    pub fn load_preset(&mut self, path: &Path) -> Result<String> {
        let args = SceneSpec { scene: self.loaded.source.clone(), presets: vec![path.to_path_buf()], ..SceneSpec::default() };
        // Presets apply over the scene's defaults, as on the command line.
        let params = resolve_params(&self.loaded.scene, &args)?;
        self.params = params;
        self.dirty = true;
        Ok(format!("preset {} loaded", crate::files::shipped::name_of(path).unwrap_or_else(|| path.display().to_string())))
    }

    pub fn save_preset(&self, path: &Path) -> Result<String> {
        output::write_atomic(path, self.params.to_toml()?.as_bytes())?;
        Ok(format!("preset saved to {}", path.display()))
    }

    pub fn recipe(&self) -> Recipe {
        let (w, h) = self.targets.as_ref().map(|t| (t.width, t.height)).unwrap_or((1, 1));
        Recipe {
            scene: self.loaded.source.clone(),
            environment: self.loaded.environment_path.as_ref().map(|p| p.display().to_string()),
            width: w,
            height: h,
            view: self.view,
            adapter: self.renderer.ctx.adapter_description(),
            camera: self.camera(),
            lighting: self.renderer.lighting,
            params: self.params,
            shows: None,
            back_faces: self.renderer.back_faces,
            ao_normal_maps: self.renderer.ao_normal_maps,
            // The frames the still camera has accumulated (a view that moved before counts from its stop).
            frames: match self.params.temporal {
                ao_core::Temporal::Accumulate => self.renderer.accumulation.as_ref().map_or(1, |a| a.still_frames().clamp(1, 4096)),
                ao_core::Temporal::Off => 1,
            },
            animation: self.loaded.scene.posed().map(|(name, _)| name),
            time: self.loaded.scene.posed().map(|(_, t)| t),
        }
    }

    /// Restores a screenshot's view from its sidecar `.toml` or its PNG.
    pub fn load_recipe(&mut self, path: &Path) -> Result<String> {
        let recipe = Recipe::load(path)?;
        if recipe.scene != self.loaded.source {
            self.open_scene(&recipe.scene).with_context(|| format!("{}: its scene", path.display()))?;
        }
        let asked = self.loaded.scene.pose_asked(recipe.animation.as_deref(), recipe.time).with_context(|| format!("{}: its animation", path.display()))?;
        if let Some(animated) = &self.loaded.scene.animation {
            // The recipe's pose, or the start of the first animation where it names none.
            let (index, t) = asked.unwrap_or((0, animated.animations.first().map_or(0.0, |a| a.start)));
            self.pose(index, t).with_context(|| format!("{}: its animation", path.display()))?;
        }
        match &recipe.environment {
            Some(env) => {
                self.open_environment(Path::new(env))?;
            }
            None => self.procedural_environment(),
        }
        self.params = recipe.params;
        self.view = recipe.view;
        self.renderer.lighting = recipe.lighting;
        self.renderer.back_faces = recipe.back_faces;
        self.renderer.ao_normal_maps = recipe.ao_normal_maps;
        self.controller = OrbitController::from_camera(&recipe.camera, scale_of(&self.loaded.scene));
        self.dirty = true;
        Ok(format!("restored {}", path.display()))
    }

    /// Opens whatever was dropped or typed: a scene, a preset or recipe (.toml), a screenshot (.png) or an
    /// environment map (.hdr).
    pub fn open_path(&mut self, path: &Path) -> Result<String> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).unwrap_or_default();
        match ext.as_str() {
            "gltf" | "glb" => self.open_scene(&path.display().to_string()),
            "png" => self.load_recipe(path),
            "hdr" | "exr" => self.open_environment(path),
            "toml" => {
                let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))?;
                let camera = toml::from_str::<toml::Table>(&text).is_ok_and(|t| t.contains_key("eye") && t.contains_key("target") && !t.contains_key("params"));
                if crate::window::player::is_path_file(&text) {
                    self.player.open(path)
                } else if Recipe::is_recipe(&text) {
                    self.load_recipe(path)
                } else if camera {
                    self.use_camera_file(path)
                } else {
                    self.load_preset(path)
                }
            }
            _ => bail!("{}: cannot open .{ext} (scenes: .gltf .glb; presets, recipes: .toml; screenshots: .png; environments: .hdr .exr)", path.display()),
        }
    }

    /// The size the 3-D view renders at for a view of `width` x `height` pixels, clamped to the adapter.
    pub fn render_size(&self, width: u32, height: u32) -> (u32, u32, bool) {
        let max = self.renderer.ctx.device.limits().max_texture_dimension_2d.saturating_sub(2 * self.params.guard_band_px).max(1);
        let scaled = |v: u32| ((v as f32 * self.render_scale).round() as u32).max(1);
        let (w, h) = (scaled(width), scaled(height));
        (w.min(max), h.min(max), w > max || h > max)
    }

    /// Makes sure the targets have this size and the current guard band; returns true when rebuilt.
    pub fn ensure_targets(&mut self, width: u32, height: u32) -> bool {
        let fits = self.targets.as_ref().is_some_and(|t| t.width == width && t.height == height && t.guard_band_px == self.params.guard_band_px);
        if !fits {
            self.targets = Some(FrameTargets::new(&self.renderer.ctx.device, width, height, self.params.guard_band_px));
            self.dirty = true;
            if std::mem::take(&mut self.reframe) {
                self.frame_all();
            }
        }
        !fits
    }

    pub fn targets(&self) -> Option<&FrameTargets> {
        self.targets.as_ref()
    }

    /// The last frame's filtered AO at full size (brought up first where the shading upsampled a
    /// half-resolution one as it read it).
    pub fn filtered_ao(&mut self) -> Result<Vec<f32>> {
        let t = self.targets.as_ref().context("nothing rendered yet")?;
        crate::measure::truth::read_filtered(&mut self.renderer, t, &self.params)
    }

    /// The last frame's raw estimate at full size (brought up first where a half-resolution frame left it
    /// at half size).
    pub fn raw_estimate(&mut self) -> Result<Vec<f32>> {
        let t = self.targets.as_ref().context("nothing rendered yet")?;
        crate::measure::truth::read_raw(&mut self.renderer, t, &self.params)
    }

    /// Renders the 3-D view into the display texture when anything changed.
    pub fn render(&mut self) -> Result<()> {
        if !self.dirty {
            return Ok(());
        }
        if self.targets.as_ref().is_some_and(|t| t.guard_band_px != self.params.guard_band_px) {
            let (w, h) = self.targets.as_ref().map(|t| (t.width, t.height)).unwrap_or((1, 1));
            self.ensure_targets(w, h);
        }
        if self.targets.is_none() {
            return Ok(());
        }
        let (start, built) = (std::time::Instant::now(), self.renderer.pipelines_built());
        let params = self.frame_params();
        self.drag.half = params.half_resolution && !self.params.half_resolution;
        self.last_frame.params = params;
        let camera = self.controller.camera();
        let right = self.compare.right_method.filter(|m| *m != self.params.method).zip(self.view.split);
        let right_half = match right {
            Some((method, at)) => Some(self.render_right_method(&camera, method, at)?),
            None => None,
        };
        let Some(targets) = self.targets.as_ref() else { return Ok(()) };
        let result = self.renderer.render(&self.loaded.gpu, &camera, &params, &self.view, targets, Present::Display);
        if let (Some((scratch, x0)), Ok(_)) = (&right_half, &result) {
            crate::gpu::targets::copy_columns(&self.renderer.ctx, scratch, &targets.display, *x0, targets.width, targets.height);
        }
        self.last_frame.times = result?;
        // Accumulating, a still view keeps rendering until its history is full: it converges on screen
        // (only where this frame accumulated: views without AO do not).
        let accumulated = self.last_frame.times.iter().any(|t| t.pass == ao_core::gpu::Pass::AoTemporal && !t.kept);
        let still = self.renderer.accumulation.as_ref().map_or(0, |a| a.still_frames());
        self.dirty = accumulated && still < self.params.temporal_frames;
        // The Reference section measures the live filtered AO each frame: bring a half-size one up for it.
        if self.measured.reference.is_some() {
            let Some(targets) = self.targets.as_ref() else { return Ok(()) };
            self.renderer.ensure(ao_core::gpu::AoStage::Filtered, targets, &params)?;
        }
        // The AO time follows whatever made this frame's AO: the estimate, or the clear at s = 0.
        if self.params.samples == 0 || self.last_frame.times.iter().any(|t| t.pass == ao_core::gpu::Pass::AoEstimate && !t.kept) {
            self.last_frame.ao_ms = Some((self.params.method, crate::measure::sweep::ao_ms(&self.last_frame.times)));
        }
        self.note_frame_ms(start.elapsed().as_secs_f64() * 1e3, built);
        self.measured.comparison = None;
        self.last_frame.generation += 1;
        Ok(())
    }
}

impl Viewer {
    /// Saves what the 3-D view shows (`shown`: the live view, the reference or its error, or the pin against
    /// the live view), without the UI, at render resolution, as a PNG with its recipe in text chunks and in a
    /// sidecar `.toml` (the recipe's `shows` says what it is when it is not the live render). With no path, a
    /// numbered file in `screenshot_dir`. The message names both files by their full paths.
    pub fn screenshot(&mut self, path: Option<&Path>) -> Result<String> {
        if self.targets.is_none() {
            bail!("nothing rendered yet");
        }
        let path = match path {
            Some(p) => p.to_path_buf(),
            None => {
                std::fs::create_dir_all(&self.screenshots.dir).with_context(|| format!("cannot create {}", self.screenshots.dir.display()))?;
                loop {
                    self.screenshots.count += 1;
                    let p = self.screenshots.dir.join(format!("ao-{:04}.png", self.screenshots.count));
                    if !p.exists() {
                        break p;
                    }
                }
            }
        };
        if output::file_kind(&path)? != output::FileKind::Png {
            bail!("{}: screenshots are PNG files", path.display());
        }
        let (image, grey, shows) = self.shown_image()?;
        let recipe = Recipe { shows, ..self.shown_recipe() };
        output::write_atomic(&path, &output::png_bytes(&image, grey, &recipe.png_chunks()?)?)?;
        let sidecar = path.with_extension("toml");
        output::write_atomic(&sidecar, recipe.to_toml()?.as_bytes())?;
        let full = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf()).display().to_string();
        Ok(format!("saved {} and {}", full(&path), full(&sidecar)))
    }

    /// The AO radius in pixels at the orbit target, where an artist's attention usually is.
    pub fn radius_px_at_target(&self) -> f32 {
        let Some(t) = self.targets.as_ref() else { return 0.0 };
        (self.params.radius / self.controller.units_per_px_at_target(t.height as f32).max(1e-12)).min(self.params.max_radius_px)
    }
}

/// A length as the panel shows it: three significant digits.
fn format_length(v: f32) -> String {
    format!("{:.3}", v).trim_end_matches('0').trim_end_matches('.').to_string()
}
