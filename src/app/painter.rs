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
    /// egui's last drawing, kept to be copied into frames that do not redraw
    /// egui (see [`Painter::paint_with_kept_ui`]).
    ui_layer: Option<UiLayer>,
}

/// A texture the size of the target holding egui's last drawing.
struct UiLayer {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    size: [u32; 2],
}

/// The window's egui: the status line and the timeline at the bottom, the
/// panel on the left (as `chrome` shows them). Returns what the user asked
/// for and the rectangle left to the scene (points). The same function runs
/// in the window and in the tests that drive it.
pub fn window_ui(
    ui: &mut egui::Ui,
    state: &mut UiState,
    snapshot: &SimSnapshot,
    chrome: Chrome,
) -> (Vec<ui::UiAction>, egui::Rect) {
    let mut actions = Vec::new();
    if chrome.status {
        // A fixed height: the scene does not move when a message comes or goes.
        let mut status = egui::Panel::bottom("status").resizable(false);
        if !ui::status_ui::unfolded(state) {
            status = status.exact_size(ui::status_ui::status_height(
                ui.style(),
                state.status_rows.1,
            ));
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
    let ctx = ui.ctx().clone();
    ui::help_ui::help_window(&ctx, state);
    ui::help_ui::hint_ui(&ctx, state);
    (actions, ui.available_rect_before_wrap())
}

impl Painter {
    /// Pipelines for a target whose views have `formats`.
    pub fn new(device: &wgpu::Device, formats: TargetFormats) -> Self {
        let egui_ctx = egui::Context::default();
        egui_ctx.set_visuals(egui::Visuals::dark());
        crate::ui::install_fonts(&egui_ctx);
        Self {
            scene: SceneRenderer::new(device, formats.scene),
            egui_ctx,
            formats,
            egui_renderer: egui_wgpu::Renderer::new(
                device,
                formats.ui,
                egui_wgpu::RendererOptions::PREDICTABLE,
            ),
            ui_layer: None,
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
            let (asked, scene) = window_ui(ui, state, snapshot, chrome);
            actions.extend(asked);
            scene_points = scene;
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
        output: egui::FullOutput,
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
        let commands = self.draw_egui(
            gpu,
            &mut encoder,
            (ui_target, "egui/pass", wgpu::LoadOp::Load),
            output,
            (size, pixels_per_point),
        );
        clock.lap(Stage::Egui);
        gpu.queue
            .submit(commands.into_iter().chain([encoder.finish()]));
    }

    /// Draws the scene into `scene_target` and shows egui's panels by copying
    /// them from the kept layer into `texture` (the target itself), and submits.
    /// With `ui` (a fresh egui pass) the layer is redrawn first. On a CPU
    /// rasterizer egui's drawing costs as much as the scene; kept, it costs a
    /// copy of the `panels` rectangles (x, y, width, height), which egui's
    /// opaque panels cover wholly. The target needs `COPY_DST`.
    #[allow(clippy::too_many_arguments)] // The target three ways, and a frame's parts.
    pub fn paint_with_kept_ui(
        &mut self,
        gpu: &GpuContext,
        texture: &wgpu::Texture,
        scene_target: &wgpu::TextureView,
        frame: &FrameData,
        ui: Option<(egui::FullOutput, f32)>,
        panels: &[[u32; 4]],
        clock: &mut StageClock,
    ) {
        let size = [texture.width(), texture.height()];
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("app/encoder (kept egui)"),
            });
        self.scene
            .render(&gpu.device, &gpu.queue, &mut encoder, scene_target, frame);
        clock.lap(Stage::Scene);
        let mut commands = Vec::new();
        let fresh = ui.is_some()
            || self
                .ui_layer
                .as_ref()
                .is_none_or(|layer| layer.size != size);
        if let Some((output, pixels_per_point)) = ui.filter(|_| fresh) {
            let view = self.ui_layer(gpu, size, texture.format()).view.clone();
            commands = self.draw_egui(
                gpu,
                &mut encoder,
                (
                    &view,
                    "egui/layer_pass",
                    wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                ),
                output,
                (size, pixels_per_point),
            );
        }
        if let Some(layer) = &self.ui_layer {
            for &[x, y, width, height] in panels {
                let (width, height) = (
                    width.min(size[0] - x.min(size[0])),
                    height.min(size[1] - y.min(size[1])),
                );
                if width == 0 || height == 0 {
                    continue;
                }
                let at = wgpu::Origin3d { x, y, z: 0 };
                encoder.copy_texture_to_texture(
                    wgpu::TexelCopyTextureInfo {
                        texture: &layer.texture,
                        mip_level: 0,
                        origin: at,
                        aspect: wgpu::TextureAspect::All,
                    },
                    wgpu::TexelCopyTextureInfo {
                        texture,
                        mip_level: 0,
                        origin: at,
                        aspect: wgpu::TextureAspect::All,
                    },
                    wgpu::Extent3d {
                        width,
                        height,
                        depth_or_array_layers: 1,
                    },
                );
            }
        }
        clock.lap(Stage::Egui);
        gpu.queue
            .submit(commands.into_iter().chain([encoder.finish()]));
    }

    /// Forgets the kept egui layer (the next kept frame draws egui again).
    pub fn drop_kept_ui(&mut self) {
        self.ui_layer = None;
    }

    /// The kept layer for a `size` target of `format`, made when missing or resized.
    fn ui_layer(
        &mut self,
        gpu: &GpuContext,
        size: [u32; 2],
        format: wgpu::TextureFormat,
    ) -> &UiLayer {
        if self
            .ui_layer
            .as_ref()
            .is_some_and(|layer| layer.size != size)
        {
            self.ui_layer = None;
        }
        let formats = self.formats;
        self.ui_layer.get_or_insert_with(|| {
            let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("app/egui_layer"),
                size: wgpu::Extent3d {
                    width: size[0].max(1),
                    height: size[1].max(1),
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &formats.view_formats(),
            });
            let view = texture.create_view(&wgpu::TextureViewDescriptor {
                format: Some(formats.ui),
                ..Default::default()
            });
            UiLayer {
                texture,
                view,
                size,
            }
        })
    }

    /// Tessellates egui's `output` and records its drawing into `target` (a
    /// view, the pass's label, how it loads) at (size in pixels, pixels per
    /// point); returns egui's own command buffers, to submit before `encoder`.
    fn draw_egui(
        &mut self,
        gpu: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        (target, label, load): (&wgpu::TextureView, &str, wgpu::LoadOp<wgpu::Color>),
        mut output: egui::FullOutput,
        (size, pixels_per_point): ([u32; 2], f32),
    ) -> Vec<wgpu::CommandBuffer> {
        self.update_textures(gpu, &mut output);
        let paint_jobs = self.egui_ctx.tessellate(output.shapes, pixels_per_point);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size,
            pixels_per_point,
        };
        let commands = self.egui_renderer.update_buffers(
            &gpu.device,
            &gpu.queue,
            encoder,
            &paint_jobs,
            &screen,
        );
        let pass = crate::render::begin_pass(encoder, target, label, load);
        self.egui_renderer
            .render(&mut pass.forget_lifetime(), &paint_jobs, &screen);
        commands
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
