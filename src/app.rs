//! The interactive app: a winit window, the simulation thread, the wgpu scene
//! renderer into the window's surface, and the egui panel on top.
//!
//! How it works: the main thread runs the winit loop. Each frame it drains the
//! simulation's events (under a 2 ms budget), reads the newest snapshot from
//! the triple buffer (never waiting), runs the egui panel, sends the panel's
//! commands, extracts the frame and draws the scene, then egui with
//! `LoadOp::Load`. The simulation thread's waker asks for a redraw through an
//! `EventLoopProxy`. Events egui uses do not reach the scene. The same drawing
//! code renders offscreen for tests and screenshots ([`render_app_offscreen`]).

use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use glam::Vec2;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop, EventLoopProxy};
use winit::keyboard::{Key, NamedKey};
use winit::window::{Window, WindowId};

use crate::config;
use crate::render::extract::{self, FieldMode, FrameData, Trails};
use crate::render::{
    Camera, GpuContext, OFFSCREEN_FORMAT, OffscreenTarget, RenderError, SceneRenderer,
};
use crate::runner::{RunMode, SimCommand, SimHandle, SimSnapshot};
use crate::sim::{Scenario, SceneConfig, ValidScenario};
use crate::ui::{self, UiAction, UiState};

/// Errors that stop the app before or while it runs.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// The event loop failed.
    #[error("the window system failed: {0}")]
    EventLoop(#[from] winit::error::EventLoopError),
    /// The window could not be created.
    #[error("cannot open a window: {0}")]
    Window(#[from] winit::error::OsError),
    /// No surface for the window.
    #[error("cannot draw into the window: {0}")]
    Surface(#[from] wgpu::CreateSurfaceError),
    /// The GPU side failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The simulation thread could not start.
    #[error(transparent)]
    Runner(#[from] crate::runner::RunnerError),
}

/// Width of the side panel (points), for fitting the camera beside it.
const PANEL_WIDTH_POINTS: f32 = 340.0;

/// The simulation thread asks for a redraw.
#[derive(Clone, Copy, Debug)]
pub struct Wake;

/// Options of the window.
#[derive(Clone, Debug, Default)]
pub struct AppOptions {
    /// Close by itself after this many frames (smoke tests).
    pub max_frames: Option<u64>,
}

/// Opens the window on a scenario and runs until it is closed.
pub fn run(scenario: ValidScenario, options: AppOptions) -> Result<(), AppError> {
    let event_loop = EventLoop::<Wake>::with_user_event().build()?;
    let proxy = event_loop.create_proxy();
    let mut app = App {
        scenario: Some(scenario),
        proxy,
        options,
        window: None,
        error: None,
    };
    event_loop.run_app(&mut app)?;
    match app.error {
        Some(error) => Err(error),
        None => Ok(()),
    }
}

struct App {
    scenario: Option<ValidScenario>,
    proxy: EventLoopProxy<Wake>,
    options: AppOptions,
    window: Option<Box<WindowState>>,
    error: Option<AppError>,
}

impl ApplicationHandler<Wake> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        let Some(scenario) = self.scenario.take() else {
            return;
        };
        match WindowState::new(event_loop, scenario, self.proxy.clone()) {
            Ok(state) => self.window = Some(Box::new(state)),
            Err(error) => {
                self.error = Some(error);
                event_loop.exit();
            }
        }
    }

    fn user_event(&mut self, _event_loop: &ActiveEventLoop, _event: Wake) {
        if let Some(state) = &self.window {
            state.window.request_redraw();
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(state) = self.window.as_mut() else {
            return;
        };
        if matches!(event, WindowEvent::CloseRequested) {
            // Dropping the state sends Shutdown to the simulation and joins it.
            self.window = None;
            event_loop.exit();
            return;
        }
        state.window_event(&event);
        if let Some(max) = self.options.max_frames
            && state.frame_count >= max
        {
            log::info!("closing after {max} frames");
            self.window = None;
            event_loop.exit();
        }
    }
}

/// A drag in progress.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Drag {
    Pan,
    Obstacle(usize),
    Target,
}

/// Everything the open window holds.
struct WindowState {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: GpuContext,
    painter: Painter,
    egui_state: egui_winit::State,
    sim: SimHandle,
    scene: SceneConfig,
    ui: UiState,
    panel_visible: bool,
    camera: Camera,
    trails: Trails,
    range: Option<(FieldMode, u64, [f32; 2])>,
    cursor: Vec2,
    drag: Option<Drag>,
    pending_drag: Option<Vec2>,
    frame_count: u64,
    fps_window: (Instant, u64),
    snapshot: SimSnapshot,
}

impl WindowState {
    fn new(
        event_loop: &ActiveEventLoop,
        scenario: ValidScenario,
        proxy: EventLoopProxy<Wake>,
    ) -> Result<Self, AppError> {
        let attributes = Window::default_attributes()
            .with_title(format!("flockfield — {}", scenario.scenario.scene.name))
            .with_inner_size(winit::dpi::LogicalSize::new(1280.0, 800.0));
        let window = Arc::new(event_loop.create_window(attributes)?);
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(
                Box::new(event_loop.owned_display_handle()),
            ));
        let surface = instance.create_surface(window.clone())?;
        let gpu = GpuContext::new(instance, Some(&surface))?;
        let size = window.inner_size();
        let capabilities = surface.get_capabilities(&gpu.adapter);
        let format = capabilities
            .formats
            .iter()
            .copied()
            .find(wgpu::TextureFormat::is_srgb)
            .or_else(|| capabilities.formats.first().copied())
            .ok_or_else(|| RenderError::SurfaceFormat {
                adapter: gpu.adapter_description(),
                formats: "none".to_owned(),
            })?;
        // The scene writes linear colour through an sRGB view, egui draws
        // through a non-sRGB one where the adapter allows (see `TargetFormats`).
        let formats = gpu.target_formats(format);
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format: formats.storage,
            width: size.width.max(1),
            height: size.height.max(1),
            present_mode: wgpu::PresentMode::AutoVsync,
            desired_maximum_frame_latency: 2,
            alpha_mode: capabilities
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: formats.view_formats(),
            color_space: wgpu::SurfaceColorSpace::default(),
        };
        surface.configure(&gpu.device, &config);
        gpu.check_errors()?;
        let painter = Painter::new(&gpu.device, formats);
        let egui_state = egui_winit::State::new(
            painter.egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.device.limits().max_texture_dimension_2d as usize),
        );
        let scene = scenario.scenario.scene.clone();
        let panel_px = PANEL_WIDTH_POINTS * window.scale_factor() as f32;
        let camera = extract::fit_camera_beside(
            &scenario.model,
            &scenario.initial_state,
            [config.width, config.height],
            &Default::default(),
            panel_px,
        );
        let sim = SimHandle::spawn(
            scenario,
            Box::new(move || {
                proxy.send_event(Wake).ok();
            }),
        )?;
        Ok(Self {
            window,
            surface,
            config,
            gpu,
            painter,
            egui_state,
            sim,
            scene,
            ui: UiState::default(),
            panel_visible: true,
            camera,
            trails: Trails::new(crate::headless::TRAIL_CAPACITY),
            range: None,
            cursor: Vec2::ZERO,
            drag: None,
            pending_drag: None,
            frame_count: 0,
            fps_window: (Instant::now(), 0),
            snapshot: SimSnapshot::default(),
        })
    }

    fn panel_px(&self) -> f32 {
        if self.panel_visible {
            PANEL_WIDTH_POINTS * self.window.scale_factor() as f32
        } else {
            0.0
        }
    }

    fn size(&self) -> Vec2 {
        Vec2::new(self.config.width as f32, self.config.height as f32)
    }

    fn world_under_cursor(&self) -> Vec2 {
        self.camera.world_from_pixel(self.cursor, self.size())
    }

    fn window_event(&mut self, event: &WindowEvent) {
        let response = self.egui_state.on_window_event(&self.window, event);
        if response.repaint {
            self.window.request_redraw();
        }
        match event {
            // Minimised (zero size): nothing to draw until it comes back.
            WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
                self.config.width = size.width;
                self.config.height = size.height;
                self.surface.configure(&self.gpu.device, &self.config);
            }
            WindowEvent::RedrawRequested => self.redraw(),
            WindowEvent::CursorMoved { position, .. } => {
                let cursor = Vec2::new(position.x as f32, position.y as f32);
                let before = self.camera.world_from_pixel(self.cursor, self.size());
                self.cursor = cursor;
                match self.drag {
                    Some(Drag::Pan) => {
                        let after = self.camera.world_from_pixel(cursor, self.size());
                        self.camera.pan(before - after);
                    }
                    Some(Drag::Obstacle(_) | Drag::Target) => {
                        self.pending_drag = Some(self.world_under_cursor())
                    }
                    None => {}
                }
                if self.drag.is_some() {
                    self.window.request_redraw();
                }
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => match state {
                ElementState::Pressed if !response.consumed => self.press(),
                ElementState::Released => {
                    self.drag = None;
                }
                ElementState::Pressed => {}
            },
            WindowEvent::MouseWheel { delta, .. } if !response.consumed => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => *y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                let anchor = self.world_under_cursor();
                self.camera.zoom_about(anchor, 1.15f32.powf(lines));
                self.window.request_redraw();
            }
            WindowEvent::KeyboardInput { event, .. }
                if !response.consumed && event.state == ElementState::Pressed =>
            {
                let command = match &event.logical_key {
                    Key::Named(NamedKey::Space) => {
                        Some(SimCommand::Pause(self.snapshot.mode == RunMode::Running))
                    }
                    Key::Character(c) if c.eq_ignore_ascii_case("s") => Some(SimCommand::StepOnce),
                    Key::Character(c) if c.eq_ignore_ascii_case("r") => Some(SimCommand::Reset),
                    Key::Character(c) if c.eq_ignore_ascii_case("f") => {
                        self.ui.view.field = match self.ui.view.field {
                            FieldMode::Boid(_) => FieldMode::Flock,
                            FieldMode::Flock => FieldMode::Off,
                            FieldMode::Off => FieldMode::Boid(self.ui.selected),
                        };
                        None
                    }
                    Key::Character(c) if c.eq_ignore_ascii_case("h") => {
                        self.panel_visible = !self.panel_visible;
                        None
                    }
                    _ => None,
                };
                if let Some(command) = command {
                    self.send(command);
                }
                self.window.request_redraw();
            }
            _ => {}
        }
    }

    /// A left click on the scene: select a boid, grab an obstacle or the target, or pan.
    fn press(&mut self) {
        let world = self.world_under_cursor();
        let Some(model) = self.snapshot.model.clone() else {
            return;
        };
        let near = |x: f64, y: f64, radius: f64| {
            world.distance(Vec2::new(x as f32, y as f32)) <= radius as f32
        };
        if let Some(index) = self
            .snapshot
            .boids
            .iter()
            .position(|b| near(b.state.x, b.state.y, model.protective_radius))
        {
            self.ui.selected = index;
            if matches!(self.ui.view.field, FieldMode::Boid(_)) {
                self.ui.view.field = FieldMode::Boid(index);
            }
            self.ui.view.highlighted = Some(index);
        } else if let Some(k) = model.obstacles.iter().position(|o| near(o[0], o[1], o[2])) {
            self.drag = Some(Drag::Obstacle(k));
        } else if near(
            model.target[0],
            model.target[1],
            model.target_radius.max(1.0),
        ) {
            self.drag = Some(Drag::Target);
        } else {
            self.drag = Some(Drag::Pan);
        }
    }

    fn send(&mut self, command: SimCommand) {
        if let Err(error) = self.sim.send(command) {
            self.ui.message(error.to_string());
        }
    }

    fn redraw(&mut self) {
        for event in self.sim.drain_events(Duration::from_millis(2)) {
            self.ui.event(&event);
        }
        self.snapshot = self.sim.latest().clone();
        self.ui.sync(&self.snapshot);
        self.ui.view.highlighted = Some(self.ui.selected);
        self.trails.record(&self.snapshot);
        // One drag edit per frame. An obstacle drag stops at the boundary: the
        // obstacle goes as far towards the cursor as keeps every boid outside
        // its ring (the simulation still checks and refuses what is invalid).
        if let (Some(world), Some(drag)) = (self.pending_drag.take(), self.drag) {
            let mut params = self.ui.params.clone();
            let cursor = [f64::from(world.x), f64::from(world.y)];
            match drag {
                Drag::Obstacle(k) => {
                    let state = extract::state_of(&self.snapshot);
                    if let Some(position) =
                        furthest_valid_obstacle_position(&params, &state, k, cursor)
                        && let Some(obstacle) = params.obstacles.get_mut(k)
                    {
                        [obstacle.x, obstacle.y] = position;
                    }
                }
                Drag::Target => {
                    [params.target.x, params.target.y] = cursor;
                }
                Drag::Pan => {}
            }
            if params != self.ui.params {
                self.send(SimCommand::SetParams(Box::new(params)));
            }
        }
        if self.ui.follow_leader
            && let Some(leader) = self.snapshot.boids.first()
        {
            self.camera.center = Vec2::new(leader.state.x as f32, leader.state.y as f32);
        }

        let raw_input = self.egui_state.take_egui_input(&self.window);
        let panel_visible = self.panel_visible;
        let (mut output, actions) =
            self.painter
                .run_ui(raw_input, &mut self.ui, &self.snapshot, panel_visible);
        self.painter.update_textures(&self.gpu, &mut output);
        self.egui_state
            .handle_platform_output(&self.window, output.platform_output.clone());
        for action in actions {
            self.act(action);
        }

        let size = [self.config.width, self.config.height];
        let frame = self.frame_data(size);
        let surface_texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(texture)
            | wgpu::CurrentSurfaceTexture::Suboptimal(texture) => texture,
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => return,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.gpu.device, &self.config);
                self.window.request_redraw();
                return;
            }
            wgpu::CurrentSurfaceTexture::Validation => return,
        };
        let view_of = |format| {
            surface_texture
                .texture
                .create_view(&wgpu::TextureViewDescriptor {
                    format: Some(format),
                    ..Default::default()
                })
        };
        let scene_view = view_of(self.painter.formats.scene);
        let ui_view = view_of(self.painter.formats.ui);
        let pixels_per_point = self.window.scale_factor() as f32;
        self.painter.paint(
            &self.gpu,
            &scene_view,
            &ui_view,
            size,
            &frame,
            output,
            pixels_per_point,
        );
        self.gpu.queue.present(surface_texture);
        // A rejected command leaves the window blank or stale: say so, in the
        // status line and in the log (where a smoke test sees it).
        if let Err(error) = self.gpu.check_errors() {
            log::error!("{error}");
            self.ui.message(error.to_string());
        }

        self.frame_count += 1;
        let (since, frames) = &mut self.fps_window;
        *frames += 1;
        if since.elapsed() >= Duration::from_secs(1) {
            self.ui.frames_per_sec = *frames as f64 / since.elapsed().as_secs_f64();
            *since = Instant::now();
            *frames = 0;
        }
        if self.snapshot.mode == RunMode::Running || self.drag.is_some() {
            self.window.request_redraw();
        }
    }

    fn frame_data(&mut self, size: [u32; 2]) -> FrameData {
        let aspect = size[0] as f32 / size[1].max(1) as f32;
        let key = (self.ui.view.field, self.snapshot.generation);
        let range = match (self.ui.fixed_range, self.range) {
            (Some(range), _) => range,
            (None, Some((mode, generation, range))) if (mode, generation) == key => range,
            _ => {
                let range = extract::auto_field_range(
                    &self.snapshot,
                    self.ui.view.field,
                    &self.camera,
                    aspect,
                );
                self.range = Some((key.0, key.1, range));
                range
            }
        };
        extract::extract(
            &self.snapshot,
            &self.ui.view,
            &self.camera,
            &self.trails,
            size,
            range,
        )
    }

    fn act(&mut self, action: UiAction) {
        match action {
            UiAction::Sim(command) => self.send(command),
            UiAction::Open(path) => match config::load(&path) {
                Ok(valid) => {
                    self.camera = extract::fit_camera_beside(
                        &valid.model,
                        &valid.initial_state,
                        [self.config.width, self.config.height],
                        &self.ui.view,
                        self.panel_px(),
                    );
                    self.scene = valid.scenario.scene.clone();
                    self.window
                        .set_title(&format!("flockfield — {}", valid.scenario.scene.name));
                    self.send(SimCommand::Load(Box::new(valid.scenario)));
                }
                Err(error) => self.ui.message(error.to_string()),
            },
            UiAction::Save(path) => {
                let scenario = Scenario {
                    scene: self.scene.clone(),
                    params: self.snapshot.params.as_deref().cloned().unwrap_or_default(),
                };
                match config::save(&scenario, &path) {
                    Ok(()) => self.ui.message(format!("saved {}", path.display())),
                    Err(error) => self.ui.message(error.to_string()),
                }
            }
            UiAction::Screenshot(path) => {
                let size = [self.config.width, self.config.height];
                let frame = self.frame_data(size);
                match screenshot(&self.gpu, &frame, size, &path) {
                    Ok(()) => self.ui.message(format!("rendered {}", path.display())),
                    Err(error) => self.ui.message(error),
                }
            }
            UiAction::FitCamera => {
                if let Some(model) = self.snapshot.model.as_deref() {
                    let state = extract::state_of(&self.snapshot);
                    self.camera = extract::fit_camera_beside(
                        model,
                        &state,
                        [self.config.width, self.config.height],
                        &self.ui.view,
                        self.panel_px(),
                    );
                }
            }
        }
    }
}

/// Closest a dragged obstacle's ring may come to a boid (length units).
pub const DRAG_MARGIN: f64 = 0.05;

/// The point on the segment from obstacle `k`'s centre towards `cursor` that is
/// closest to the cursor while every boid of `state` stays [`DRAG_MARGIN`]
/// outside the obstacle's ring (bisection on the segment); `None` if even the
/// start is invalid.
pub fn furthest_valid_obstacle_position(
    params: &crate::sim::SimParams,
    state: &[f64],
    k: usize,
    cursor: [f64; 2],
) -> Option<[f64; 2]> {
    let boid_count = state.len() / crate::sim::state::BOID_DIM;
    let start = params.obstacles.get(k).map(|o| [o.x, o.y])?;
    let valid_at = |t: f64| {
        let mut moved = params.clone();
        let position = [
            start[0] + t * (cursor[0] - start[0]),
            start[1] + t * (cursor[1] - start[1]),
        ];
        if let Some(obstacle) = moved.obstacles.get_mut(k) {
            [obstacle.x, obstacle.y] = position;
        }
        // Keep a margin: a boid pressed against a ring makes the field singular there.
        let valid = moved.validate(boid_count).is_ok_and(|model| {
            let ring = model.obstacle_rings.get(k).copied().unwrap_or(0.0);
            model.check_domain(state).is_ok()
                && state.chunks_exact(crate::sim::state::BOID_DIM).all(|boid| {
                    (boid[0] - position[0]).hypot(boid[1] - position[1]) - ring >= DRAG_MARGIN
                })
        });
        (valid, position)
    };
    if let (true, position) = valid_at(1.0) {
        return Some(position);
    }
    if !valid_at(0.0).0 {
        return None;
    }
    let (mut good, mut bad) = (0.0, 1.0);
    for _ in 0..30 {
        let middle = 0.5 * (good + bad);
        if valid_at(middle).0 {
            good = middle;
        } else {
            bad = middle;
        }
    }
    Some(valid_at(good).1)
}

/// Renders the scene (without the panel) to a PNG file.
fn screenshot(
    gpu: &GpuContext,
    frame: &FrameData,
    size: [u32; 2],
    path: &Path,
) -> Result<(), String> {
    let target =
        OffscreenTarget::new(gpu, size[0], size[1], OFFSCREEN_FORMAT).map_err(|e| e.to_string())?;
    // The window's renderer targets the surface format; offscreen needs its own pipelines.
    let mut renderer = SceneRenderer::new(&gpu.device, OFFSCREEN_FORMAT);
    let pixels = target
        .render_and_read(gpu, &mut renderer, frame)
        .map_err(|e| e.to_string())?;
    crate::io::png::write_rgba(path, size[0], size[1], &pixels)
        .map_err(|e| format!("{}: {e}", path.display()))
}

// ---------------------------------------------------------------------------

/// The scene renderer and egui, drawing into one target: the window's
/// surface or an offscreen texture.
pub struct Painter {
    /// The scene's pipelines.
    pub scene: SceneRenderer,
    /// The egui context.
    pub egui_ctx: egui::Context,
    /// The formats of the target's views.
    pub formats: crate::render::TargetFormats,
    egui_renderer: egui_wgpu::Renderer,
}

impl Painter {
    /// Pipelines for a target whose views have `formats`.
    pub fn new(device: &wgpu::Device, formats: crate::render::TargetFormats) -> Self {
        let egui_ctx = egui::Context::default();
        egui_ctx.set_visuals(egui::Visuals::dark());
        Self {
            scene: SceneRenderer::new(device, formats.scene),
            egui_ctx,
            formats,
            egui_renderer: egui_wgpu::Renderer::new(
                device,
                formats.ui,
                egui_wgpu::RendererOptions::PREDICTABLE,
            ),
        }
    }

    /// Runs the panel and the status line; returns egui's output and the panel's actions.
    pub fn run_ui(
        &self,
        raw_input: egui::RawInput,
        state: &mut UiState,
        snapshot: &SimSnapshot,
        panel_visible: bool,
    ) -> (egui::FullOutput, Vec<UiAction>) {
        let mut actions = Vec::new();
        let output = self.egui_ctx.run_ui(raw_input, |ui| {
            egui::Panel::bottom("status")
                .show(ui, |ui| ui::stats_ui::status_ui(ui, state, snapshot));
            if panel_visible {
                egui::Panel::left("panel")
                    .resizable(true)
                    .default_size(PANEL_WIDTH_POINTS - 10.0)
                    .show(ui, |ui| actions = ui::panel_ui(ui, state, snapshot));
            }
        });
        (output, actions)
    }

    /// Draws the scene into `scene_target` (an sRGB view), then egui on top
    /// into `ui_target` (the same texture seen in `formats.ui`), and submits.
    #[allow(clippy::too_many_arguments)] // Two views of one target, and a frame's parts.
    pub fn paint(
        &mut self,
        gpu: &GpuContext,
        scene_target: &wgpu::TextureView,
        ui_target: &wgpu::TextureView,
        size: [u32; 2],
        frame: &FrameData,
        mut output: egui::FullOutput,
        pixels_per_point: f32,
    ) {
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("app/encoder"),
            });
        self.scene
            .render(&gpu.device, &gpu.queue, &mut encoder, scene_target, frame);
        self.update_textures(gpu, &mut output);
        let paint_jobs = self.egui_ctx.tessellate(output.shapes, pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size,
            pixels_per_point,
        };
        let commands = self.egui_renderer.update_buffers(
            &gpu.device,
            &gpu.queue,
            &mut encoder,
            &paint_jobs,
            &screen,
        );
        {
            let pass =
                crate::render::begin_pass(&mut encoder, ui_target, "egui/pass", wgpu::LoadOp::Load);
            self.egui_renderer
                .render(&mut pass.forget_lifetime(), &paint_jobs, &screen);
        }
        gpu.queue
            .submit(commands.into_iter().chain([encoder.finish()]));
    }

    /// Applies egui's texture updates (the font atlas…) at once, so no frame
    /// that is skipped (surface timeout, minimised) loses them.
    pub fn update_textures(&mut self, gpu: &GpuContext, output: &mut egui::FullOutput) {
        let mut textures = std::mem::take(&mut output.textures_delta);
        for (id, deltas) in &textures.set {
            for delta in deltas {
                self.egui_renderer
                    .update_texture(&gpu.device, &gpu.queue, *id, delta);
            }
        }
        for id in &textures.free {
            self.egui_renderer.free_texture(id);
        }
        textures.clear();
    }
}

/// The whole app (scene + panel + status line) drawn offscreen, frame after
/// frame, through the window's drawing code: for tests and screenshots.
pub struct OffscreenApp {
    scene: crate::headless::HeadlessScene,
    painter: Painter,
    target: OffscreenTarget,
    state: UiState,
    size: [u32; 2],
    settled: bool,
}

impl OffscreenApp {
    /// The app on `scenario` at t = 0, drawn into a `size` target.
    pub fn new(
        gpu: &GpuContext,
        scenario: &ValidScenario,
        size: [u32; 2],
    ) -> Result<Self, crate::headless::HeadlessError> {
        let mut scene =
            crate::headless::HeadlessScene::new(gpu, scenario, size, Default::default())?;
        scene.set_camera(extract::fit_camera_beside(
            &scenario.model,
            &scenario.initial_state,
            size,
            &Default::default(),
            PANEL_WIDTH_POINTS,
        ));
        let target = OffscreenTarget::new(gpu, size[0], size[1], OFFSCREEN_FORMAT)?;
        let painter = Painter::new(&gpu.device, target.formats());
        // egui fades new areas in: with animation time 0 they appear at once.
        painter
            .egui_ctx
            .all_styles_mut(|style| style.animation_time = 0.0);
        Ok(Self {
            scene,
            painter,
            target,
            state: UiState::default(),
            size,
            settled: false,
        })
    }

    /// Advances the simulation to `t`.
    pub fn advance_to(&mut self, t: f64) -> Result<(), crate::headless::HeadlessError> {
        self.scene.advance_to(t)
    }

    /// Draws the newest state with the panel and reads it back (RGBA8, sRGB).
    pub fn render(&mut self, gpu: &GpuContext) -> Result<Vec<u8>, crate::headless::HeadlessError> {
        let snapshot = self.scene.snapshot().clone();
        self.state.sync(&snapshot);
        let size = self.size;
        let input = || egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(size[0] as f32, size[1] as f32),
            )),
            time: Some(0.0),
            ..Default::default()
        };
        // egui lays out on its first pass: the first frame runs passes until
        // it settles, keeping every pass's texture updates; later frames run one.
        let passes = if self.settled { 1 } else { 3 };
        self.settled = true;
        let mut output = None;
        for _ in 0..passes {
            let (mut pass_output, _) =
                self.painter
                    .run_ui(input(), &mut self.state, &snapshot, true);
            self.painter.update_textures(gpu, &mut pass_output);
            output = Some(pass_output);
        }
        let Some(output) = output else {
            return Ok(Vec::new());
        };
        let frame = self.scene.frame();
        self.painter.paint(
            gpu,
            self.target.view(),
            self.target.ui_view(),
            size,
            &frame,
            output,
            1.0,
        );
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("app/readback"),
            });
        self.target.copy_to_readback(&mut encoder);
        gpu.queue.submit([encoder.finish()]);
        Ok(self.target.read(gpu)?)
    }
}

/// Renders the whole app offscreen after simulating to `t` (one frame of [`OffscreenApp`]).
pub fn render_app_offscreen(
    gpu: &GpuContext,
    scenario: &ValidScenario,
    t: f64,
    size: [u32; 2],
) -> Result<Vec<u8>, crate::headless::HeadlessError> {
    let mut app = OffscreenApp::new(gpu, scenario, size)?;
    app.advance_to(t)?;
    app.render(gpu)
}
