//! The interactive app: a winit window, the simulation thread, the wgpu scene
//! renderer into the window's surface, and the egui panel on top.
//!
//! How it works: the main thread runs the winit loop (`App`, wiring only).
//! Each frame [`window::WindowState`] drains the simulation's events (under a
//! 2 ms budget), reads the newest snapshot from the triple buffer (never
//! waiting), runs the egui panel, sends the panel's commands, extracts the
//! frame and draws the scene, then egui with `LoadOp::Load` ([`painter`]).
//! The simulation thread's waker asks for a redraw through an
//! `EventLoopProxy`. Events egui uses do not reach the scene; the rest go to
//! [`input`] (what a click picks, what a drag edits) and the camera
//! (`render::CameraController`). [`surface`] owns the window's surface. The
//! same drawing code renders offscreen for tests and screenshots ([`offscreen`]).

pub mod focus;
pub mod input;
pub mod job;
pub mod offscreen;
pub mod painter;
pub mod recording;
pub mod scene_handles;
pub mod surface;
pub mod window;

use winit::application::ApplicationHandler;
use winit::event::{StartCause, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop, EventLoopProxy};
use winit::window::WindowId;

pub use offscreen::{OffscreenApp, render_app_offscreen};
pub use painter::Painter;

use crate::render::RenderError;
use crate::sim::ValidScenario;
use window::WindowState;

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
pub const PANEL_WIDTH_POINTS: f32 = 340.0;

/// The simulation thread asks for a redraw.
#[derive(Clone, Copy, Debug)]
pub struct Wake;

/// Options of the window.
#[derive(Clone, Debug)]
pub struct AppOptions {
    /// Close by itself after this many frames (smoke tests).
    pub max_frames: Option<u64>,
    /// Predict after every change.
    pub prediction: bool,
    /// Presenter pacing.
    pub pacing: bool,
    /// Start in presentation mode.
    pub presentation: bool,
    /// Simulation speed at the start (sim-seconds per second).
    pub speed: f64,
    /// Open paused.
    pub paused: bool,
}

impl Default for AppOptions {
    fn default() -> Self {
        Self {
            max_frames: None,
            prediction: true,
            // The split and the rejoin at 1× (a quarter of the speed), the
            // rest at 4×: a first run shows them, instead of the split
            // coming 3 s after the window opens.
            pacing: true,
            presentation: false,
            speed: crate::runner::DEFAULT_SPEED,
            paused: false,
        }
    }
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

/// The winit application: opens the window on the first resume and routes events to it.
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
        match WindowState::new(event_loop, scenario, self.proxy.clone(), &self.options) {
            Ok(state) => self.window = Some(Box::new(state)),
            Err(error) => {
                self.error = Some(error);
                event_loop.exit();
            }
        }
    }

    fn new_events(&mut self, _event_loop: &ActiveEventLoop, cause: StartCause) {
        if let (StartCause::ResumeTimeReached { .. }, Some(state)) = (cause, self.window.as_mut()) {
            state.woken();
        }
    }

    /// Sleeps until an event, or until the time the window asked for: a paused
    /// window at rest draws nothing and uses no CPU.
    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let flow = match self.window.as_ref().and_then(|state| state.wake_at()) {
            Some(at) => ControlFlow::WaitUntil(at),
            None => ControlFlow::Wait,
        };
        event_loop.set_control_flow(flow);
    }

    fn user_event(&mut self, _event_loop: &ActiveEventLoop, _event: Wake) {
        if let Some(state) = self.window.as_mut() {
            state.request_redraw();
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
            && state.frame_count() >= max
        {
            log::info!("closing after {max} frames");
            self.window = None;
            event_loop.exit();
        }
    }
}
