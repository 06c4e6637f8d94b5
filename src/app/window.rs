//! The open window: its surface, the simulation thread, the panel and the
//! camera, and the frame loop that joins them. Each frame is a list of named
//! steps (see `WindowState::redraw`).

use std::sync::Arc;
use std::time::{Duration, Instant};

use glam::Vec2;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoopProxy};
use winit::window::Window;

use crate::app::focus::FocusRequester;
use crate::app::input::{self, Drag, KeyCommand, SceneDrag};
use crate::app::job::FileJob;
use crate::app::offscreen::screenshot;
use crate::app::painter::{Chrome, Painter};
use crate::app::recording::VideoRecording;
use crate::app::scene_handles::{self, HandleDrag};
use crate::app::surface::{Acquired, WindowSurface};
use crate::app::{AppError, PANEL_WIDTH_POINTS, Wake};
use crate::config;
use crate::render::FrameData;
use crate::render::upsample::FieldScaler;
use crate::render::{CameraController, GpuContext, ScreenRect};
use crate::runner::{RunMode, SimCommand, SimHandle, SimSnapshot};
use crate::scene::{self, FieldMode, Trails};
use crate::sim::{Scenario, SceneConfig, ValidScenario};
use crate::ui::dialogs::{FileDialogs, dialogs_available};
use crate::ui::frame_times::{Stage, StageClock};
use crate::ui::{Level, UiAction, UiState};

#[path = "actions.rs"]
mod actions;

/// Cells a sweep from the panel may have.
const SWEEP_MAX_CELLS: usize = 40_000;

/// How often egui runs and draws while nothing reaches it (the numbers, plots
/// and timeline follow the run at this rate; input is answered in the next
/// frame). In between, its drawing is kept: on a CPU rasterizer egui's panels
/// cost as much as the scene.
const UI_REFRESH: Duration = Duration::from_millis(100);
/// The longest a slow window keeps egui's drawing (see [`ui_refresh`]).
const UI_REFRESH_SLOW: Duration = Duration::from_millis(500);

/// How often egui runs and draws with nothing reaching it, at `frames_per_sec`:
/// [`UI_REFRESH`] from 30 frames/s, and below that on every third frame (at
/// most [`UI_REFRESH_SLOW`]): at 10 frames/s a 100 ms refresh would redraw the
/// panel on every frame, and on a CPU rasterizer that costs as much as the
/// scene (a thousand boids with the panel shown: 9–14 frames/s, 19 hidden).
/// Input still reaches egui in the next frame.
fn ui_refresh(frames_per_sec: f64) -> Duration {
    if !(frames_per_sec.is_finite() && frames_per_sec > 0.0) || frames_per_sec >= 30.0 {
        return UI_REFRESH;
    }
    Duration::from_secs_f64(3.0 / frames_per_sec).clamp(UI_REFRESH, UI_REFRESH_SLOW)
}

/// How often a paused window looks at a running file job (a recording, a report).
const JOB_POLL: Duration = Duration::from_millis(100);

/// Budget for draining the simulation's events each frame.
const EVENT_BUDGET: Duration = Duration::from_millis(2);

/// Frames drawn and the frame rate over the last second.
#[derive(Clone, Copy, Debug)]
struct FrameCounter {
    count: u64,
    window_start: Instant,
    window_frames: u64,
}

impl FrameCounter {
    fn new() -> Self {
        Self {
            count: 0,
            window_start: Instant::now(),
            window_frames: 0,
        }
    }

    /// Counts a frame; returns the frame rate when a second has passed.
    fn tick(&mut self) -> Option<f64> {
        self.count += 1;
        self.window_frames += 1;
        let elapsed = self.window_start.elapsed();
        if elapsed < Duration::from_secs(1) {
            return None;
        }
        let rate = self.window_frames as f64 / elapsed.as_secs_f64();
        self.window_start = Instant::now();
        self.window_frames = 0;
        Some(rate)
    }
}

/// Everything the open window holds.
pub struct WindowState {
    window: Arc<Window>,
    focus: FocusRequester,
    surface: WindowSurface,
    gpu: GpuContext,
    painter: Painter,
    egui_state: egui_winit::State,
    sim: SimHandle,
    scene: SceneConfig,
    ui: UiState,
    panel_visible: bool,
    /// Presentation mode: no panel, status line, timeline or colour bar.
    presentation: bool,
    camera: CameraController,
    /// The pixels the panel and the status line left to the scene last frame.
    scene_rect: ScreenRect,
    /// Fit the camera once egui has laid out the first frame.
    fit_pending: bool,
    drag: SceneDrag,
    /// A scene editor's handle being dragged (`app::scene_handles`).
    handle_drag: Option<HandleDrag>,
    /// Ctrl is held: a scene edit snaps.
    snap: bool,
    /// Shift is held: a drag on empty space draws a wall (scene editor).
    shift: bool,
    cursor: Vec2,
    trails: Trails,
    range: scene::RangeFollower,
    recording: Option<VideoRecording>,
    jobs: Vec<FileJob>,
    /// Wakes the event loop from any thread, so background work (a sweep's
    /// chunk, a dialog's answer) refreshes the panel even while paused.
    proxy: EventLoopProxy<Wake>,
    /// The platform's file dialogs (Open, Save, Render PNG, Record).
    dialogs: FileDialogs,
    snapshot: SimSnapshot,
    /// When to draw, egui's refresh, and the frames' rate and cost.
    pacer: FramePacer,
}

/// When the window draws and what each frame costs: the frame rate, the heat
/// map's scale, egui's refresh and the wake-ups (the frame loop's pacing).
struct FramePacer {
    frames: FrameCounter,
    field_scaler: FieldScaler,
    /// A frame was drawn at rest since the last frame-rate second (see `count_frame`).
    rested: bool,
    /// The field terms per pixel of the last frame (for the scaler's budget).
    field_terms: usize,
    /// Times the stages of each frame (the status line's breakdown).
    clock: StageClock,
    /// egui must run and draw this frame (input reached it, it animates, the
    /// view changed); otherwise its kept drawing is shown (see `UI_REFRESH`).
    ui_due: bool,
    /// When egui last ran.
    last_ui: Instant,
    /// When egui's own timer (a tooltip's delay, a message to expire) wants it to run.
    egui_wake: Option<Instant>,
    /// When the window must draw again with no input or snapshot to wake it
    /// (egui's own timers, a message to expire, a job to poll); `None`: not
    /// until something happens.
    wake_at: Option<Instant>,
}

impl FramePacer {
    fn new() -> Self {
        Self {
            frames: FrameCounter::new(),
            field_scaler: FieldScaler::default(),
            rested: false,
            field_terms: 0,
            clock: StageClock::default(),
            ui_due: true,
            last_ui: Instant::now(),
            egui_wake: None,
            wake_at: None,
        }
    }
}

impl WindowState {
    /// Opens the window on `scenario` and starts its simulation thread.
    pub fn new(
        event_loop: &ActiveEventLoop,
        scenario: ValidScenario,
        proxy: EventLoopProxy<Wake>,
        options: &crate::app::AppOptions,
    ) -> Result<Self, AppError> {
        let attributes = Window::default_attributes()
            .with_title(format!("flockfield — {}", scenario.scenario.scene.name))
            .with_inner_size(winit::dpi::LogicalSize::new(1280.0, 800.0));
        let window = Arc::new(event_loop.create_window(attributes)?);
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(
                Box::new(event_loop.owned_display_handle()),
            ));
        let raw_surface = instance.create_surface(window.clone())?;
        let gpu = GpuContext::new(instance, Some(&raw_surface))?;
        let size = window.inner_size();
        let surface = WindowSurface::new(&gpu, raw_surface, [size.width, size.height])?;
        let mut painter = Painter::new(&gpu.device, surface.formats());
        // Redrawn for the panel while paused, the field is drawn once.
        painter.scene.keep_field(true);
        let egui_state = egui_winit::State::new(
            painter.egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.device.limits().max_texture_dimension_2d as usize),
        );
        let scene = scenario.scenario.scene.clone();
        let (scene_rect, camera) = initial_view(&window, &surface, &scenario);
        let focus = FocusRequester::new(&window);
        let mut ui = UiState::default();
        ui.window.file_dialogs = dialogs_available();
        for note in &scenario.defaults_taken {
            ui.message(note.clone(), Level::Note);
        }
        let dialog_proxy = proxy.clone();
        let dialogs = FileDialogs::new(Arc::new(move || {
            dialog_proxy.send_event(Wake).ok();
        }));
        let sim = spawn_simulation(scenario, proxy.clone(), options)?;
        let mut state = Self {
            proxy,
            window,
            focus,
            surface,
            gpu,
            painter,
            egui_state,
            sim,
            scene,
            ui,
            panel_visible: true,
            presentation: options.presentation,
            camera,
            scene_rect,
            fit_pending: true,
            drag: SceneDrag::default(),
            handle_drag: None,
            snap: false,
            shift: false,
            cursor: Vec2::ZERO,
            trails: Trails::new(crate::headless::TRAIL_CAPACITY),
            range: scene::RangeFollower::default(),
            recording: None,
            jobs: Vec::new(),
            dialogs,
            snapshot: SimSnapshot::default(),
            pacer: FramePacer::new(),
        };
        if state.presentation {
            // `--presentation`: the hint says how it is left, as P's does.
            state.set_presentation(true);
        }
        Ok(state)
    }

    /// The scene (the initial flock) in force: the runner's, as it loaded
    /// it (a scene edit from the panel is a load), else the one opened.
    fn scene_in_force(&self) -> SceneConfig {
        self.snapshot
            .values
            .scenario
            .as_ref()
            .map_or_else(|| self.scene.clone(), |scenario| scenario.scene.clone())
    }

    /// Frames drawn so far.
    pub fn frame_count(&self) -> u64 {
        self.pacer.frames.count
    }

    /// Asks for a redraw (the simulation published a state, a prediction or a
    /// job moved on); paused, egui runs too, so the panel shows it at once.
    pub fn request_redraw(&mut self) {
        log::trace!("woken by the simulation");
        if self.snapshot.status.mode != RunMode::Running {
            self.pacer.ui_due = true;
        }
        self.window.request_redraw();
    }

    /// Paused with no drag going on: frames come on input and changes only.
    fn at_rest(&self) -> bool {
        self.snapshot.status.mode != RunMode::Running && self.drag.current().is_none()
    }

    /// When the window wants to draw again by itself (see `wake_at`).
    pub fn wake_at(&self) -> Option<Instant> {
        self.pacer.wake_at
    }

    /// The time it asked for came: draw.
    pub fn woken(&mut self) {
        self.pacer.wake_at = None;
        self.pacer.ui_due = true;
        self.window.request_redraw();
    }

    fn size(&self) -> Vec2 {
        let [width, height] = self.surface.size();
        Vec2::new(width as f32, height as f32)
    }

    /// Handles one window event: egui first, then the scene gets what egui did not use.
    pub fn window_event(&mut self, event: &WindowEvent) {
        let response = self.egui_state.on_window_event(&self.window, event);
        if response.repaint && !matches!(event, WindowEvent::RedrawRequested) {
            log::trace!("egui repaints for {event:?}");
            self.pacer.ui_due = true;
            self.window.request_redraw();
        }
        match event {
            WindowEvent::Resized(size) => self.resized([size.width, size.height]),
            WindowEvent::ModifiersChanged(modifiers) => {
                self.snap = modifiers.state().control_key();
                self.shift = modifiers.state().shift_key();
                self.note_pointer_place();
            }
            WindowEvent::RedrawRequested => self.redraw(),
            WindowEvent::CursorMoved { position, .. } => {
                self.cursor = Vec2::new(position.x as f32, position.y as f32);
                self.pointer_moved();
            }
            // Pointer buttons and the wheel go by where the pointer is now,
            // not by what egui wanted last frame (it lags a move between
            // the panel and the scene by one frame).
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => match state {
                ElementState::Pressed if !self.pointer_over_ui() => {
                    self.focus.request(&self.window);
                    self.press();
                }
                ElementState::Released => {
                    self.handle_drag = None;
                    self.drag.release();
                    self.camera.end_pan();
                }
                ElementState::Pressed => {}
            },
            WindowEvent::MouseWheel { delta, .. } if !self.pointer_over_ui() => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => *y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                self.camera.zoom_at(self.cursor, self.size(), lines);
                self.window.request_redraw();
            }
            WindowEvent::KeyboardInput { event, .. }
                if !response.consumed && event.state == ElementState::Pressed =>
            {
                if let Some(command) = input::key_command(&event.logical_key) {
                    self.key(command);
                }
                self.window.request_redraw();
            }
            _ => {}
        }
    }

    /// Whether egui is under the pointer: the panel or the status line (outside
    /// the rectangle they left to the scene last frame), or a window, menu or
    /// tooltip of egui over the scene (any layer above the background, where
    /// the panels themselves live).
    fn pointer_over_ui(&self) -> bool {
        let points = self.cursor / self.window.scale_factor() as f32;
        let floating = self
            .painter
            .egui_ctx
            .layer_id_at(egui::pos2(points.x, points.y))
            .is_some_and(|layer| layer.order != egui::Order::Background);
        floating || !self.scene_rect.contains(self.cursor)
    }

    /// The window's new size: the view keeps its centre and scale.
    fn resized(&mut self, size: [u32; 2]) {
        let old_size = self.size();
        let old_scene = self.visible_scene();
        self.surface.resize(&self.gpu, size);
        let new_size = self.size();
        // The panel keeps its width and the status line its height.
        self.scene_rect = ScreenRect {
            min: self.scene_rect.min,
            max: self.scene_rect.max + (new_size - old_size),
        };
        let new_scene = self.visible_scene();
        self.camera
            .resized(old_size, old_scene, new_size, new_scene);
    }

    /// The part of the window where the scene shows (not under a panel or the colour bar).
    fn visible_scene(&self) -> ScreenRect {
        scene::visible_scene(self.surface.size(), self.scene_rect, &self.ui.view)
    }

    fn pointer_moved(&mut self) {
        let size = self.size();
        self.camera.pointer_moved(self.cursor, size);
        let world_per_pixel = f64::from(self.camera.camera.world_per_pixel(size.y));
        self.drag
            .moved(pixel_f64(self.cursor), world_per_pixel, self.snap);
        if let Some(drag) = &mut self.handle_drag {
            let world = self.camera.camera.world_from_pixel(self.cursor, size);
            drag.moved(
                [f64::from(world.x), f64::from(world.y)],
                world_per_pixel,
                self.snap,
            );
            self.window.request_redraw();
        }
        if self.drag.current().is_some() {
            self.window.request_redraw();
        }
        self.note_pointer_place();
    }

    /// Keeps the status line's pointer reading (scene editor) up to date.
    fn note_pointer_place(&mut self) {
        let place = (self.ui.view.scene_handles && !self.pointer_over_ui()).then(|| {
            let size = self.size();
            let world = self.camera.camera.world_from_pixel(self.cursor, size);
            let world_per_pixel = f64::from(self.camera.camera.world_per_pixel(size.y));
            scene_handles::place(
                [f64::from(world.x), f64::from(world.y)],
                world_per_pixel,
                self.snap,
            )
        });
        if place != self.ui.window.pointer_place {
            self.ui.window.pointer_place = place;
            self.window.request_redraw();
        }
    }

    /// A left click on the scene: select a boid, grab an obstacle or the target, or pan.
    fn press(&mut self) {
        let world = self
            .camera
            .camera
            .world_from_pixel(self.cursor, self.size());
        if self.ui.view.scene_handles
            && let Some(drag) = self.press_handle([f64::from(world.x), f64::from(world.y)])
        {
            self.handle_drag = Some(drag);
            self.ui.begin_scene_drag();
            return;
        }
        let picked = input::pick(world, &self.snapshot);
        if let input::Pick::Boid(index) = picked {
            self.ui.selected = index;
            if matches!(self.ui.view.field, FieldMode::Boid(_)) {
                self.ui.view.field = FieldMode::Boid(index);
            }
        }
        let on_target = input::target_under(world, &self.snapshot);
        let pixel = pixel_f64(self.cursor);
        if self.drag.press(picked, on_target, pixel, &self.snapshot) == Some(Drag::Pan) {
            self.camera.begin_pan(self.cursor);
        }
    }

    /// The scene editor's handle under `world`, grabbed (with Shift on
    /// empty space, a new wall).
    fn press_handle(&mut self, world: [f64; 2]) -> Option<HandleDrag> {
        let scenario = &self.snapshot.values.scenario_in_force()?;
        let model = self.snapshot.values.model.as_deref()?;
        let handles =
            crate::sim::scene_edit::handles(scenario, &model.offsets, model.protective_radius);
        let world_per_pixel = f64::from(self.camera.camera.world_per_pixel(self.size().y));
        let grab = 8.0 * world_per_pixel;
        let handle = scene_handles::pick(world, &handles, model.protective_radius, grab)
            .or_else(|| scene_handles::pick_rim(world, scenario, grab))
            .or_else(|| scene_handles::pick_velocity(world, scenario, grab))
            // Shift on empty space draws a wall (the values in force have `walls`).
            .or_else(|| {
                let walls = self.ui.params.walls.len();
                self.shift
                    .then_some(scene_handles::Handle::NewWall { walls })
            })?;
        if let scene_handles::Handle::Start(i) | scene_handles::Handle::Heading(i) = handle {
            self.ui.selected = i;
        }
        Some(HandleDrag::press(handle, world, &handles))
    }

    /// A scene edit from the view: the scenario in force edited by `edit`,
    /// loaded (validated, one undo step).
    fn edit_scene(
        &mut self,
        dragging: bool,
        edit: impl FnOnce(&crate::sim::Scenario, &crate::sim::Model) -> Option<crate::sim::Scenario>,
    ) {
        let Some(model) = self.snapshot.values.model.clone() else {
            return;
        };
        let Some(scenario) =
            crate::ui::scene_ui::scenario_in_force(&self.snapshot, &self.ui.params)
        else {
            return;
        };
        let Some(edited) = edit(&scenario, &model) else {
            return;
        };
        let mut actions = Vec::new();
        crate::ui::scene_ui::load_edit_of(&mut self.ui, edited, dragging, &mut actions);
        for action in actions {
            self.act(action);
        }
    }

    fn key(&mut self, command: KeyCommand) {
        match command {
            KeyCommand::PlayPause => {
                self.send(SimCommand::Pause(
                    self.snapshot.status.mode == RunMode::Running,
                ));
            }
            KeyCommand::Step => self.send(SimCommand::StepOnce),
            KeyCommand::Reset => self.send(SimCommand::Reset),
            KeyCommand::CycleField => {
                self.ui.view.field = match self.ui.view.field {
                    FieldMode::Boid(_) => FieldMode::Flock,
                    FieldMode::Flock => FieldMode::Off,
                    FieldMode::Off => FieldMode::Boid(self.ui.selected),
                };
            }
            KeyCommand::TogglePanel => self.panel_visible = !self.panel_visible,
            KeyCommand::Presentation => self.set_presentation(!self.presentation),
            KeyCommand::Handover => self.send(SimCommand::Handover(self.ui.selected)),
            KeyCommand::EditScene => {
                self.ui.view.scene_handles = !self.ui.view.scene_handles;
                self.note_pointer_place();
            }
            KeyCommand::AddBoid => {
                let world = self
                    .camera
                    .camera
                    .world_from_pixel(self.cursor, self.size());
                let world_per_pixel = f64::from(self.camera.camera.world_per_pixel(self.size().y));
                let snap = self.snap;
                self.edit_scene(false, |scenario, model| {
                    let p = [f64::from(world.x), f64::from(world.y)];
                    let [x, y] = scene_handles::place(p, world_per_pixel, snap);
                    let heading = scenario
                        .scene
                        .boids
                        .get(model.leader)
                        .map_or(0.0, |leader| leader.theta);
                    Some(crate::sim::scene_edit::add_boid(
                        scenario,
                        crate::sim::state::BoidState {
                            x,
                            y,
                            theta: heading,
                            v: 0.0,
                            omega: 0.0,
                        },
                    ))
                });
            }
            KeyCommand::RemoveBoid => {
                let selected = self.ui.selected;
                let mut refused = false;
                self.edit_scene(false, |scenario, _| {
                    let edited = crate::sim::scene_edit::remove_boid(scenario, selected);
                    refused = edited.is_none();
                    edited
                });
                if refused {
                    self.ui.message(
                        format!(
                            "boid {} was not removed: a leader stays (hand the lead on first), and so does the last boid",
                            selected + 1
                        ),
                        crate::ui::Level::Refusal,
                    );
                }
            }
        }
    }

    /// Presentation mode on or off; on, a hint says how it is left.
    fn set_presentation(&mut self, on: bool) {
        self.presentation = on;
        if on {
            let now = self.painter.egui_ctx.input(|input| input.time);
            self.ui.show_hint(
                crate::ui::help_ui::PRESENTATION_HINT,
                now,
                crate::ui::help_ui::PRESENTATION_HINT_SECS,
            );
        } else {
            self.ui.hint = None;
        }
        self.pacer.ui_due = true;
        self.window.request_redraw();
    }

    fn send(&mut self, command: SimCommand) {
        if let Err(error) = self.sim.send(command) {
            self.ui.message(error.to_string(), Level::Error);
        }
    }

    /// One frame, step by step. Paused and at rest it asks for no other: the
    /// next comes with input, a snapshot, a job's progress or a timer of egui's.
    fn redraw(&mut self) {
        self.pacer.clock.start_frame();
        self.receive_simulation();
        self.apply_drag();
        self.follow_leader();
        self.pacer.clock.lap(Stage::Receive);
        let fresh_ui = self.pacer.ui_due
            || self.pacer.last_ui.elapsed() >= ui_refresh(self.ui.window.frames_per_sec)
            || !self.surface.can_copy_into();
        let output = fresh_ui.then(|| self.run_panel());
        let repaint = output
            .as_ref()
            .and_then(|output| output.viewport_output.get(&egui::ViewportId::ROOT))
            .map_or(Duration::MAX, |viewport| viewport.repaint_delay);
        if fresh_ui {
            self.pacer.last_ui = Instant::now();
            // egui animates (a hover fading in): it runs again next frame.
            self.pacer.ui_due = repaint.is_zero();
            self.pacer.egui_wake = (repaint < Duration::MAX)
                .then(|| Instant::now().checked_add(repaint))
                .flatten();
        }
        self.pacer.clock.lap(Stage::Panel);
        let mut frame = self.frame_data();
        // A large flock's field on every k-th drawn frame only (a screenshot,
        // which builds its own frame, always draws it).
        frame.field_hold = self.ui.window.field_every > 1
            && !self
                .pacer
                .frames
                .count
                .is_multiple_of(u64::from(self.ui.window.field_every));
        self.pacer.clock.lap(Stage::Extract);
        self.draw(&frame, output);
        self.pacer.clock.end_frame();
        self.count_frame();
        // A job or a dialog that finished left a message or a change: the
        // panel shows it next frame, paused or not.
        if self.poll_jobs() | self.poll_dialogs() {
            self.pacer.ui_due = true;
            self.window.request_redraw();
        }
        log::trace!(
            "redraw: mode {:?}, drag {}, egui repaint in {repaint:?}",
            self.snapshot.status.mode,
            self.drag.current().is_some()
        );
        if self.snapshot.status.mode == RunMode::Running
            || self.drag.current().is_some()
            || repaint.is_zero()
        {
            self.pacer.wake_at = None;
            self.window.request_redraw();
        } else {
            self.pacer.wake_at = self.next_wake();
        }
    }

    /// When to draw again with nothing else to wake the window: egui's timer,
    /// and a running file job polled every [`JOB_POLL`].
    fn next_wake(&self) -> Option<Instant> {
        let jobs = (!self.jobs.is_empty() || self.recording.is_some())
            .then(|| Instant::now().checked_add(JOB_POLL))
            .flatten();
        [self.pacer.egui_wake, jobs].into_iter().flatten().min()
    }

    /// The simulation's events and newest snapshot, into the panel and the
    /// trails; a reset or a load (not a scene edit) fits the camera to the
    /// restarted flock.
    fn receive_simulation(&mut self) {
        for event in self.sim.drain_events(EVENT_BUDGET) {
            self.ui.event(&event);
        }
        let generation = self.snapshot.frame.generation;
        self.snapshot = self.sim.latest().clone();
        if self.snapshot.status.prediction_settings.enabled {
            self.snapshot.status.prediction = self.sim.prediction();
        }
        // A scene edit is a load too, but the person is pointing into the
        // view: the camera stays where it is.
        if self.snapshot.frame.generation != generation && !self.ui.scene_edit_in_flight() {
            self.fit_pending = true;
        }
        self.ui.sync(&self.snapshot);
        self.ui.view.highlighted = Some(self.ui.selected);
        self.trails.record(&self.snapshot);
    }

    /// One drag edit per frame (the simulation still checks and refuses what is invalid).
    fn apply_drag(&mut self) {
        if let Some(mut drag) = self.handle_drag.take() {
            self.edit_scene(true, |scenario, model| drag.take_edit(scenario, model));
            self.handle_drag = Some(drag);
            return;
        }
        let state = scene::state_of(&self.snapshot);
        if let Some(params) = self.drag.take_edit(&self.ui.params, &state) {
            self.send(SimCommand::SetParams(Box::new(params)));
        }
    }

    fn follow_leader(&mut self) {
        self.camera.follow = self.ui.follow_leader;
        let (size, visible) = (self.size(), self.visible_scene());
        self.camera.follow_point(
            scene::boid_position(&self.snapshot, self.snapshot.leader()),
            size,
            visible,
        );
    }

    /// Runs egui (the panel and the status line), notes the part it leaves to
    /// the scene, and applies what the panel asked for.
    fn run_panel(&mut self) -> egui::FullOutput {
        let raw_input = self.egui_state.take_egui_input(&self.window);
        if !raw_input.events.is_empty() {
            log::trace!("egui input: {:?}", raw_input.events);
        }
        // Keys typed in the frame of a click reach their field first.
        let (raw_input, click) = input::split_before_click(raw_input);
        let chrome = if self.presentation {
            Chrome::NONE
        } else {
            Chrome {
                panel: self.panel_visible,
                ..Chrome::ALL
            }
        };
        let mut frame = self
            .painter
            .run_ui(raw_input, &mut self.ui, &self.snapshot, chrome);
        if let Some(click) = click {
            let later = self
                .painter
                .run_ui(click, &mut self.ui, &self.snapshot, chrome);
            frame.output.append(later.output);
            frame.actions.extend(later.actions);
            frame.scene = later.scene;
        }
        if frame.scene != self.scene_rect && !self.fit_pending {
            // The panel was shown, hidden or resized: keep the scene's centre in view.
            let old_visible = self.visible_scene();
            self.scene_rect = frame.scene;
            let new_visible = self.visible_scene();
            self.camera.recentred(self.size(), old_visible, new_visible);
            self.scene_rect = frame.scene;
            // The pointer may be over the panel now, or over another world point.
            self.note_pointer_place();
        }
        self.scene_rect = frame.scene;
        if std::mem::take(&mut self.fit_pending) {
            self.fit_camera();
        }
        if self.pacer.frames.count == 0 {
            // Keys reach the app at once, with or without a window manager.
            self.focus.request(&self.window);
        }
        self.painter.update_textures(&self.gpu, &mut frame.output);
        self.egui_state
            .handle_platform_output(&self.window, frame.output.platform_output.clone());
        for action in frame.actions {
            self.act(action);
        }
        frame.output
    }

    /// Draws the scene and the panel into the surface and presents it.
    fn draw(&mut self, frame: &FrameData, output: Option<egui::FullOutput>) {
        let surface_frame = match self.surface.acquire(&self.gpu) {
            Acquired::Frame(frame) => frame,
            Acquired::Skip => return,
            Acquired::Retry => {
                self.pacer.ui_due = true;
                self.window.request_redraw();
                return;
            }
        };
        self.pacer.clock.lap(Stage::Acquire);
        let pixels_per_point = self.window.scale_factor() as f32;
        let scene_points = egui::Rect::from_min_max(
            egui::pos2(self.scene_rect.min.x, self.scene_rect.min.y) / pixels_per_point,
            egui::pos2(self.scene_rect.max.x, self.scene_rect.max.y) / pixels_per_point,
        );
        let over_scene = output
            .as_ref()
            .is_some_and(|output| draws_over(&output.shapes, scene_points));
        match output {
            Some(output) if over_scene || !self.surface.can_copy_into() => {
                // A tooltip, a menu or a window over the scene: egui is drawn
                // straight into the frame, and runs again next frame.
                self.painter.drop_kept_ui();
                self.pacer.ui_due = true;
                self.painter.paint(
                    &self.gpu,
                    &surface_frame.scene_view,
                    &surface_frame.ui_view,
                    self.surface.size(),
                    frame,
                    output,
                    pixels_per_point,
                    &mut self.pacer.clock,
                );
            }
            output => {
                let panels = panel_pixels(self.scene_rect, self.surface.size());
                self.painter.paint_with_kept_ui(
                    &self.gpu,
                    &surface_frame.texture.texture,
                    &surface_frame.scene_view,
                    frame,
                    output.map(|output| (output, pixels_per_point)),
                    &panels,
                    &mut self.pacer.clock,
                );
            }
        }
        self.gpu.queue.present(surface_frame.texture);
        self.pacer.clock.lap(Stage::Present);
        // A rejected command leaves the window blank or stale: say so, in the
        // status line and in the log (where a smoke test sees it).
        if let Err(error) = self.gpu.check_errors() {
            log::error!("{error}");
            self.ui.message(error.to_string(), Level::Error);
        }
    }

    fn count_frame(&mut self) {
        if let Some(rate) = self.pacer.frames.tick() {
            self.ui.window.frames_per_sec = rate;
            let breakdown = self.pacer.clock.take();
            log::debug!(
                "frame breakdown: {}",
                breakdown.describe().replace('\n', "; ")
            );
            self.ui.window.frame_breakdown = Some(breakdown);
            // Frames at rest come on input only and draw the field at its
            // budget's resolution: they say nothing of the running pace, nor
            // does the first second after them (it slept between frames).
            if self.at_rest() {
                self.pacer.rested = true;
                return;
            }
            if std::mem::take(&mut self.pacer.rested) {
                return;
            }
            let field = match self.ui.view.field {
                scene::FieldMode::Off => None,
                mode => Some(format!("{mode:?}")),
            };
            // The budget's divisor for this view: a thousand boids start coarse.
            let floor =
                crate::render::upsample::budget_scale(self.surface.size(), self.pacer.field_terms);
            self.ui.window.field_scale =
                self.pacer
                    .field_scaler
                    .update(rate, self.surface.size(), field.as_deref(), floor);
            self.ui.window.field_every =
                field_every(self.ui.window.field_every, self.ui.window.field_scale, rate);
            let stats = self.sim.prediction_stats();
            let load = |counter: &std::sync::atomic::AtomicU64| {
                counter.load(std::sync::atomic::Ordering::Relaxed)
            };
            log::debug!(
                "{rate:.1} frames/s (field 1/{}); predictions so far: {} started, {} finished, {} cancelled; t = {:.2} s",
                self.ui.window.field_scale,
                load(&stats.started),
                load(&stats.finished),
                load(&stats.cancelled),
                self.snapshot.frame.sim_time_secs
            );
        }
    }

    /// The frame to draw: the snapshot through the camera, with the colour
    /// range following the field (`RangeFollower`) unless fixed.
    fn frame_data(&mut self) -> FrameData {
        let size = self.surface.size();
        let aspect = size[0] as f32 / size[1].max(1) as f32;
        let range = match self.ui.fixed_range {
            Some(range) => range,
            None => self.range.update(
                &self.snapshot,
                self.ui.view.field,
                &self.camera.camera,
                aspect,
            ),
        };
        // The colour bar and the legend go inside the part no panel covers.
        let view = if self.presentation {
            scene::ViewSettings {
                colorbar: false,
                ..self.ui.view.clone()
            }
        } else {
            scene::ViewSettings {
                chrome_area: Some(self.scene_rect),
                ..self.ui.view.clone()
            }
        };
        let mut frame = scene::extract(
            &self.snapshot,
            &view,
            &self.camera.camera,
            &self.trails,
            scene::PathOverlay {
                prediction: self.snapshot.status.prediction.as_deref(),
                pinned: self.ui.pinned.as_deref(),
            },
            size,
            range,
        );
        self.pacer.field_terms = frame.field_key.map_or(0, |key| key.terms_per_pixel());
        if self.at_rest() {
            // Paused and untouched, a frame is drawn once per change: the
            // heat map as fine as its budget allows, whatever the running
            // window's frame rate asked for.
            self.ui.window.field_scale =
                crate::render::upsample::budget_scale(size, self.pacer.field_terms);
            self.ui.window.field_every = 1;
        }
        frame.field_scale = self.ui.window.field_scale;
        if !self.presentation {
            // The panels are opaque: the heat map is drawn where the scene shows only.
            frame.field_area = Some(crate::app::painter::scene_pixels(self.scene_rect, size));
        }
        frame
    }

    /// Fits the camera to the flock as it is, its targets and the obstacles, in the visible scene.
    fn fit_camera(&mut self) {
        if let Some(model) = self.snapshot.values.model.as_deref() {
            let state = scene::state_of(&self.snapshot);
            self.camera.fit_to(scene::fit_camera_in(
                model,
                &state,
                self.surface.size(),
                &self.ui.view,
                self.scene_rect,
            ));
        }
    }

    /// The window's camera as seen by a target the size of the scene's
    /// rectangle (the part the panel, timeline and status line leave): the
    /// same world point at its centre, the same world per pixel.
    fn scene_camera(&self) -> crate::render::Camera {
        let camera = self.camera.camera;
        let size = self.surface.size();
        let surface = Vec2::new(size[0].max(1) as f32, size[1].max(1) as f32);
        let pixel = 2.0 * camera.half_height / surface.y;
        let rect_center = 0.5 * (self.scene_rect.min + self.scene_rect.max);
        let offset = rect_center - 0.5 * surface;
        crate::render::Camera {
            center: camera.center + Vec2::new(offset.x * pixel, -offset.y * pixel),
            half_height: 0.5 * pixel * self.scene_rect.size().y.max(1.0),
        }
    }

    /// Acts on the file the dialog chose: the path goes into its field and
    /// the field's button is pressed. A cancelled dialog changes nothing.
    fn poll_dialogs(&mut self) -> bool {
        let Some(answer) = self.dialogs.poll() else {
            return false;
        };
        self.ui.window.dialog_open = None;
        let Some(path) = answer.path else {
            self.ui.message(
                format!("{}: no file chosen", answer.purpose.title()),
                Level::Info,
            );
            return true;
        };
        *self.ui.path_field(answer.purpose) = path.display().to_string();
        self.act(answer.purpose.action(path));
        true
    }

    /// Reports background jobs (recordings, reports) that finished; whether any did.
    fn poll_jobs(&mut self) -> bool {
        let mut done = Vec::new();
        self.jobs.retain_mut(|job| match job.poll() {
            Some(result) => {
                done.push(result);
                false
            }
            None => true,
        });
        let finished = !done.is_empty();
        for result in done {
            match result {
                Ok(message) => self.ui.message(message, Level::Info),
                Err(message) => self.ui.message(message, Level::Error),
            }
        }
        finished
    }
}

/// Until egui has laid out the panel, the scene is the window less the panel's
/// default width; the camera fits the flock at its start into it.
fn initial_view(
    window: &Window,
    surface: &WindowSurface,
    scenario: &ValidScenario,
) -> (ScreenRect, CameraController) {
    let [width, height] = surface.size();
    let full = Vec2::new(width as f32, height as f32);
    let scene_rect = ScreenRect {
        min: Vec2::new(PANEL_WIDTH_POINTS * window.scale_factor() as f32, 0.0),
        max: full,
    };
    let camera = CameraController::new(scene::fit_camera_in(
        &scenario.model,
        &scenario.initial_state,
        surface.size(),
        &Default::default(),
        scene_rect,
    ));
    (scene_rect, camera)
}

/// Starts the simulation thread on `scenario` (its waker asks the window for a
/// redraw) with the options the window opened with.
fn spawn_simulation(
    scenario: ValidScenario,
    proxy: EventLoopProxy<Wake>,
    options: &crate::app::AppOptions,
) -> Result<SimHandle, AppError> {
    let sim = SimHandle::spawn(
        scenario,
        Box::new(move || {
            proxy.send_event(Wake).ok();
        }),
    )?;
    if !options.prediction {
        sim.send(SimCommand::SetPrediction(
            crate::runner::PredictionSettings {
                enabled: false,
                ..Default::default()
            },
        ))?;
    }
    if options.pacing {
        sim.send(SimCommand::SetPacing(true))?;
    }
    if options.speed != crate::runner::DEFAULT_SPEED {
        sim.send(SimCommand::SetSpeed(options.speed))?;
    }
    if options.paused {
        sim.send(SimCommand::Pause(true))?;
    }
    Ok(sim)
}

/// Whether any of egui's shapes may paint inside `scene` (points): anything but
/// the panels around it (which clip to their own rectangles).
fn draws_over(shapes: &[egui::epaint::ClippedShape], scene: egui::Rect) -> bool {
    let inside = scene.shrink(1.0);
    shapes.iter().any(|shape| {
        let visible = shape
            .clip_rect
            .intersect(shape.shape.visual_bounding_rect());
        visible.intersects(inside) && visible.intersect(inside).area() > 0.0
    })
}

/// The pixels of a `size` target around the scene's rectangle (egui's panels):
/// up to four rectangles (x, y, width, height), left, right, above and below.
fn panel_pixels(scene: ScreenRect, size: [u32; 2]) -> Vec<[u32; 4]> {
    let [x, y, width, height] = crate::app::painter::scene_pixels(scene, size);
    let (right, bottom) = (x + width, y + height);
    [
        [0, 0, x, size[1]],
        [right, 0, size[0].saturating_sub(right), size[1]],
        [x, 0, width, y],
        [x, bottom, width, size[1].saturating_sub(bottom)],
    ]
    .into_iter()
    .filter(|[_, _, width, height]| *width > 0 && *height > 0)
    .collect()
}

/// A pointer position in f64 (exact: the window's pixels are f32).
fn pixel_f64(pixel: Vec2) -> [f64; 2] {
    [f64::from(pixel.x), f64::from(pixel.y)]
}

/// On how many frames the heat map is drawn once: 4 when even at its coarsest
/// ([`MAX_FIELD_SCALE`](crate::render::upsample::MAX_FIELD_SCALE)) the window
/// ran below 15 frames/s, kept until it reaches 25, else every frame.
fn field_every(every: u32, scale: u32, frames_per_sec: f64) -> u32 {
    let coarsest = scale >= crate::render::upsample::MAX_FIELD_SCALE;
    if coarsest && frames_per_sec < 15.0 {
        4
    } else if coarsest && every > 1 && frames_per_sec < 25.0 {
        every
    } else {
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_slow_window_redraws_its_panel_on_every_third_frame() {
        assert_eq!(ui_refresh(60.0), UI_REFRESH);
        assert_eq!(ui_refresh(30.0), UI_REFRESH);
        assert_eq!(ui_refresh(0.0), UI_REFRESH, "no rate measured yet");
        assert_eq!(ui_refresh(f64::NAN), UI_REFRESH);
        assert_eq!(ui_refresh(20.0), Duration::from_millis(150));
        assert_eq!(ui_refresh(10.0), Duration::from_millis(300));
        assert_eq!(ui_refresh(2.0), UI_REFRESH_SLOW);
    }
}
