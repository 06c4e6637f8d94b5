//! The scene renderer and egui drawing into one target, the same way for the
//! window's surface and for an offscreen texture: the scene first, then the
//! panel and the status line on top with `LoadOp::Load`.

use crate::app::PANEL_WIDTH_POINTS;
use glam::Vec2;

use crate::render::{FrameData, GpuContext, SceneRenderer, ScreenRect, TargetFormats};
use crate::runner::SimSnapshot;
use crate::ui::frame_times::{Stage, StageClock};
use crate::ui::{self, UiAction, UiState};

/// Which parts of egui show around the scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Chrome {
    /// The side panel.
    pub panel: bool,
    /// The status line.
    pub status: bool,
    /// The timeline above the status line.
    pub timeline: bool,
}

impl Chrome {
    /// Everything shown.
    pub const ALL: Self = Self {
        panel: true,
        status: true,
        timeline: true,
    };
    /// Presentation mode: the scene alone.
    pub const NONE: Self = Self {
        panel: false,
        status: false,
        timeline: false,
    };
}

/// The whole pixels of a `size` target that `rect` (the part egui's opaque
/// panels leave to the scene) covers: (x, y, width, height).
pub fn scene_pixels(rect: ScreenRect, [width, height]: [u32; 2]) -> [u32; 4] {
    let min = rect.min.max(Vec2::ZERO);
    let x = (min.x.floor() as u32).min(width);
    let y = (min.y.floor() as u32).min(height);
    [
        x,
        y,
        (rect.max.x.ceil() as u32).min(width).saturating_sub(x),
        (rect.max.y.ceil() as u32).min(height).saturating_sub(y),
    ]
}

/// One pass of egui.
pub struct UiFrame {
    /// egui's output (shapes, textures, platform output).
    pub output: egui::FullOutput,
    /// What the panel asked for.
    pub actions: Vec<UiAction>,
    /// The pixels that the panel and the status line leave to the scene.
    pub scene: ScreenRect,
}

/// The scene renderer and egui, drawing into one target: the window's
/// surface or an offscreen texture.
pub struct Painter {
    /// The scene's pipelines.
    pub scene: SceneRenderer,
    /// The egui context.
    pub egui_ctx: egui::Context,
    /// The formats of the target's views.
    pub formats: TargetFormats,
    egui_renderer: egui_wgpu::Renderer,
}

impl Painter {
    /// Pipelines for a target whose views have `formats`.
    pub fn new(device: &wgpu::Device, formats: TargetFormats) -> Self {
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

    /// Runs the panel and the status line: egui's output, the panel's
    /// actions, and the part of the target that egui leaves to the scene.
    pub fn run_ui(
        &self,
        raw_input: egui::RawInput,
        state: &mut UiState,
        snapshot: &SimSnapshot,
        chrome: Chrome,
    ) -> UiFrame {
        let mut actions = Vec::new();
        let mut scene_points = egui::Rect::NOTHING;
        let output = self.egui_ctx.run_ui(raw_input, |ui| {
            if chrome.status {
                // A fixed height: the scene does not move when a message comes or goes.
                let mut status = egui::Panel::bottom("status").resizable(false);
                if !ui::status_ui::unfolded(state) {
                    status = status.exact_size(ui::status_ui::status_height(ui.style()));
                }
                status.show(ui, |ui| ui::status_ui::status_ui(ui, state, snapshot));
            }
            if chrome.timeline {
                egui::Panel::bottom("timeline").show(ui, |ui| {
                    actions.extend(ui::timeline_ui::timeline_ui(ui, state, snapshot))
                });
            }
            if chrome.panel {
                egui::Panel::left("panel")
                    .resizable(true)
                    .default_size(PANEL_WIDTH_POINTS - 10.0)
                    .show(ui, |ui| actions.extend(ui::panel_ui(ui, state, snapshot)));
            }
            scene_points = ui.available_rect_before_wrap();
        });
        UiFrame {
            scene: ScreenRect {
                min: Vec2::new(scene_points.min.x, scene_points.min.y) * output.pixels_per_point,
                max: Vec2::new(scene_points.max.x, scene_points.max.y) * output.pixels_per_point,
            },
            output,
            actions,
        }
    }

    /// Draws the scene into `scene_target` (an sRGB view), then egui on top
    /// into `ui_target` (the same texture seen in `formats.ui`), and submits;
    /// `clock` times the scene's and egui's parts.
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
        clock: &mut StageClock,
    ) {
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("app/encoder"),
            });
        self.scene
            .render(&gpu.device, &gpu.queue, &mut encoder, scene_target, frame);
        clock.lap(Stage::Scene);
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
        clock.lap(Stage::Egui);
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
