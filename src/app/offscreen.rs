//! The whole app drawn offscreen through the window's drawing code (for
//! tests and screenshots), and the scene alone to a PNG (the panel's
//! "render PNG").

use std::path::Path;

use crate::app::painter::{Chrome, Painter};
use crate::headless::{HeadlessError, HeadlessScene};
use crate::render::{
    FrameData, GpuContext, OFFSCREEN_FORMAT, OffscreenTarget, RenderError, SceneRenderer,
    ScreenRect,
};
use crate::scene;
use crate::sim::ValidScenario;
use crate::ui::UiState;

/// The whole app (scene + panel + status line) drawn offscreen, frame after
/// frame, through the window's drawing code: for tests and screenshots.
pub struct OffscreenApp {
    scene: HeadlessScene,
    /// The scenario at t = 0: the window fits its camera to that on opening.
    start: ValidScenario,
    painter: Painter,
    target: OffscreenTarget,
    state: UiState,
    size: [u32; 2],
    settled: bool,
    chrome: Chrome,
}

impl OffscreenApp {
    /// The app on `scenario` at t = 0, drawn into a `size` target.
    pub fn new(
        gpu: &GpuContext,
        scenario: &ValidScenario,
        size: [u32; 2],
    ) -> Result<Self, HeadlessError> {
        let scene = HeadlessScene::new(gpu, scenario, size, Default::default())?;
        let target = OffscreenTarget::new(gpu, size[0], size[1], OFFSCREEN_FORMAT)?;
        let painter = Painter::new(&gpu.device, target.formats());
        // egui fades new areas in: with animation time 0 they appear at once.
        painter
            .egui_ctx
            .all_styles_mut(|style| style.animation_time = 0.0);
        Ok(Self {
            scene,
            start: scenario.clone(),
            painter,
            target,
            state: UiState::default(),
            size,
            settled: false,
            chrome: Chrome::ALL,
        })
    }

    /// Which parts of egui are drawn around the scene (all by default).
    pub fn set_chrome(&mut self, chrome: Chrome) {
        self.chrome = chrome;
    }

    /// Advances the simulation to `t`.
    pub fn advance_to(&mut self, t: f64) -> Result<(), HeadlessError> {
        self.scene.advance_to(t)
    }

    /// The panel's state (to pin a run, as a click on "Pin B as A" does).
    pub fn ui_state(&mut self) -> &mut UiState {
        &mut self.state
    }

    /// The scene and its lockstep runner.
    pub fn scene(&mut self) -> &mut HeadlessScene {
        &mut self.scene
    }

    /// Draws the newest state with the panel and reads it back (RGBA8, sRGB);
    /// as in the window, the prediction from that state shows (unless it is off).
    pub fn render(&mut self, gpu: &GpuContext) -> Result<Vec<u8>, HeadlessError> {
        if self.scene.snapshot().status.prediction_settings.enabled
            && self.scene.prediction().is_none()
        {
            self.scene.predict();
        }
        self.scene.set_pinned(self.state.pinned.clone());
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
        let mut frame = None;
        for _ in 0..passes {
            let mut pass = self
                .painter
                .run_ui(input(), &mut self.state, &snapshot, self.chrome);
            self.painter.update_textures(gpu, &mut pass.output);
            frame = Some(pass);
        }
        let Some(frame) = frame else {
            return Ok(Vec::new());
        };
        if passes > 1 {
            // Fit the scene at t = 0 into the part egui left for it, as the window does.
            self.scene.set_camera(scene::fit_camera_in(
                &self.start.model,
                &self.start.initial_state,
                size,
                &self.state.view,
                frame.scene,
            ));
        }
        let output = frame.output;
        let scene_rect = frame.scene;
        let mut frame = self.scene.frame();
        if self.chrome != Chrome::NONE {
            // As the window: the heat map where the scene shows (the panels are opaque).
            frame.field_area = Some(crate::app::painter::scene_pixels(scene_rect, size));
        }
        self.painter.paint(
            gpu,
            self.target.view(),
            self.target.ui_view(),
            size,
            &frame,
            output,
            1.0,
            &mut crate::ui::frame_times::StageClock::default(),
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
) -> Result<Vec<u8>, HeadlessError> {
    let mut app = OffscreenApp::new(gpu, scenario, size)?;
    app.advance_to(t)?;
    app.render(gpu)
}

/// The whole pixels of `area` in a target of `size`: `[x, y, width, height]`,
/// at least one pixel, inside the target.
pub fn pixel_rect(area: ScreenRect, size: [u32; 2]) -> [u32; 4] {
    let clamp = |v: f32, end: u32| (v.round().max(0.0) as u32).min(end);
    let (x0, y0) = (clamp(area.min.x, size[0]), clamp(area.min.y, size[1]));
    let (x1, y1) = (clamp(area.max.x, size[0]), clamp(area.max.y, size[1]));
    let x0 = x0.min(size[0].saturating_sub(1));
    let y0 = y0.min(size[1].saturating_sub(1));
    [x0, y0, (x1.max(x0 + 1) - x0), (y1.max(y0 + 1) - y0)]
}

/// The RGBA pixels of `[x, y, width, height]` in an image `size` wide and high.
pub fn crop_rgba(pixels: &[u8], size: [u32; 2], [x, y, width, height]: [u32; 4]) -> Vec<u8> {
    let row = size[0] as usize * 4;
    (y..y + height)
        .flat_map(|line| {
            let start = line as usize * row + x as usize * 4;
            pixels[start..start + width as usize * 4].iter().copied()
        })
        .collect()
}

/// Renders the scene of `frame` (a target of `size`) and writes the part of
/// it the window shows the scene in, `area` (the panel, the status line and
/// the timeline left out), to a PNG file of that part's size. Returns its size.
pub fn screenshot(
    gpu: &GpuContext,
    frame: &FrameData,
    size: [u32; 2],
    area: ScreenRect,
    path: &Path,
) -> Result<[u32; 2], ScreenshotError> {
    let target = OffscreenTarget::new(gpu, size[0], size[1], OFFSCREEN_FORMAT)?;
    // The window's renderer targets the surface's format; offscreen needs its own pipelines.
    let mut renderer = SceneRenderer::new(&gpu.device, OFFSCREEN_FORMAT);
    let pixels = target.render_and_read(gpu, &mut renderer, frame)?;
    let rect = pixel_rect(area, size);
    let part = crop_rgba(&pixels, size, rect);
    crate::io::png::write_rgba(path, rect[2], rect[3], &part).map_err(|error| {
        ScreenshotError::Write {
            path: path.to_owned(),
            error,
        }
    })?;
    Ok([rect[2], rect[3]])
}

/// Why a screenshot was not written.
#[derive(Debug, thiserror::Error)]
pub enum ScreenshotError {
    /// The GPU side failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The file could not be written.
    #[error("{path}: cannot write the PNG: {error}{}", crate::io::write_hint(.error))]
    Write {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        error: std::io::Error,
    },
}
