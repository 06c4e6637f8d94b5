//! The wgpu renderer: draws a [`FrameData`] (made by the `scene` module from a snapshot) into
//! any texture view: the window's surface or an offscreen texture.
//!
//! How it works: [`SceneRenderer`] owns the long-lived pipelines of the heat
//! map and of the instanced shapes; each frame, `prepare` uploads a
//! [`FrameData`] and `paint` draws into a render pass, so the same code runs in
//! its own pass (here), inside an egui paint callback, or offscreen.

pub mod camera;
pub mod colormap;
pub mod frame;
pub mod gpu;
pub mod gpu_data;
pub mod heatmap;
pub mod instances;
pub mod offscreen;
pub mod text;
pub mod upsample;

pub use camera::{Camera, CameraController, ScreenRect};
pub use frame::FrameData;
pub use gpu::{GpuContext, TargetFormats};
pub use offscreen::{OFFSCREEN_FORMAT, OffscreenTarget};

/// Rendering errors.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No GPU adapter (or no software one) is available.
    #[error(
        "no GPU adapter found ({0}). Install a Vulkan driver; without a GPU, Mesa's CPU driver lavapipe works: \
         `apt-get install mesa-vulkan-drivers libvulkan1` (set WGPU_BACKEND=vulkan or gl to choose a backend)"
    )]
    NoAdapter(String),
    /// The adapter lacks something flockfield needs.
    #[error(
        "the GPU adapter {adapter} cannot draw flockfield's frames: it lacks {missing}. \
         Choose another adapter with WGPU_BACKEND=vulkan (or WGPU_ADAPTER_NAME=…); \
         without a GPU, Mesa's lavapipe works: `apt-get install mesa-vulkan-drivers libvulkan1`"
    )]
    MissingCapability {
        /// The adapter.
        adapter: String,
        /// What it lacks.
        missing: String,
    },
    /// The device could not be opened.
    #[error("cannot open a device on the GPU adapter {adapter}: {error}")]
    Device {
        /// The adapter.
        adapter: String,
        /// Why.
        error: wgpu::RequestDeviceError,
    },
    /// The window's surface offers nothing to draw into.
    #[error(
        "the window's surface offers no usable format on the GPU adapter {adapter} \
         (formats offered: {formats}); try another backend with WGPU_BACKEND=vulkan or gl"
    )]
    SurfaceFormat {
        /// The adapter.
        adapter: String,
        /// What the surface offers.
        formats: String,
    },
    /// wgpu reported validation errors while a frame was made: the frame is not written.
    #[error(
        "the GPU adapter {adapter} rejected the drawing commands, so no frame was written:\n{message}"
    )]
    Validation {
        /// The adapter.
        adapter: String,
        /// wgpu's messages.
        message: String,
    },
    /// A bad target size.
    #[error("{0}")]
    Size(String),
    /// Reading the image back failed.
    #[error("reading the frame back from the GPU failed: {0}")]
    Readback(String),
}

/// The background without a heat map: sRGB (0.06, 0.065, 0.08), as linear colour.
pub const BACKGROUND: wgpu::Color = wgpu::Color {
    r: 0.004_9,
    g: 0.005_4,
    b: 0.007_1,
    a: 1.0,
};

/// The colour `frame` is cleared to (its style's; [`BACKGROUND`] if unset).
fn background_of(frame: &FrameData) -> wgpu::Color {
    match frame.background {
        [r, g, b, a] if a > 0.0 => wgpu::Color { r, g, b, a },
        _ => BACKGROUND,
    }
}

/// The scene's pipelines: heat map, then shapes on top.
pub struct SceneRenderer {
    heatmap: heatmap::HeatmapRenderer,
    shapes: instances::ShapeRenderer,
    upsampler: upsample::Upsampler,
    /// Keep the heat map drawn while its inputs stay the same (the window;
    /// see [`SceneRenderer::keep_field`]).
    keep_field: bool,
    /// The last frame's field inputs, and whether the upsampler's texture
    /// holds the field drawn from them.
    kept: Option<(FieldInputs, bool)>,
}

/// Everything the heat map's pixels depend on: equal inputs, equal pixels.
#[derive(Clone, Debug, PartialEq)]
struct FieldInputs {
    key: gpu_data::FieldPipelineKey,
    params: gpu_data::FieldParams,
    boids: Vec<gpu_data::FieldBoid>,
    obstacles: Vec<gpu_data::FieldObstacle>,
    walls: Vec<gpu_data::FieldWall>,
    gain_tables: Vec<f32>,
    viewport: [u32; 2],
    scale: u32,
    area: Option<[u32; 4]>,
}

impl FieldInputs {
    fn of(frame: &FrameData, key: gpu_data::FieldPipelineKey, scale: u32) -> Self {
        Self {
            key,
            params: frame.field_params,
            boids: frame.field_boids.clone(),
            obstacles: frame.field_obstacles.clone(),
            walls: frame.field_walls.clone(),
            gain_tables: frame.gain_tables.clone(),
            viewport: frame.viewport,
            scale,
            area: frame.field_area,
        }
    }
}

impl SceneRenderer {
    /// Pipelines for targets of `format`.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        Self {
            heatmap: heatmap::HeatmapRenderer::new(device, format),
            shapes: instances::ShapeRenderer::new(device, format),
            upsampler: upsample::Upsampler::new(device, format),
            keep_field: false,
            kept: None,
        }
    }

    /// Draws the heat map once for as long as its inputs stay the same (a
    /// paused window redrawn for the panel): from the second frame with the
    /// same inputs it is kept in a texture and only copied, so each frame costs
    /// a copy instead of the field's O(n + m) per pixel. A frame whose field
    /// changed draws it directly, as without.
    pub fn keep_field(&mut self, keep: bool) {
        self.keep_field = keep;
        self.kept = None;
    }

    /// Whether the texture holds a field drawn for this view: the same
    /// pipeline, scale, size and area (the state may have moved since).
    fn holds_view_of(&self, inputs: &FieldInputs) -> bool {
        self.kept.as_ref().is_some_and(|(kept, drawn)| {
            *drawn
                && kept.key == inputs.key
                && kept.scale == inputs.scale
                && kept.viewport == inputs.viewport
                && kept.area == inputs.area
        }) && self.upsampler.has_target(inputs.viewport, inputs.scale)
    }

    /// Records this frame's field inputs; returns (the texture holds this very
    /// field already, the inputs repeat).
    fn keep_inputs(&mut self, inputs: FieldInputs) -> (bool, bool) {
        let scale = inputs.scale;
        let same = self.kept.as_ref().is_some_and(|(kept, _)| *kept == inputs);
        let drawn = same
            && self.kept.as_ref().is_some_and(|(_, drawn)| *drawn)
            && self.upsampler.has_target(inputs.viewport, scale);
        // Drawn into the texture this frame: at a coarser scale always, at
        // full scale once the inputs repeat.
        self.kept = Some((inputs, same || scale > 1));
        (drawn, same)
    }

    /// Uploads a frame.
    pub fn prepare(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: &FrameData) {
        self.heatmap.prepare(device, queue, frame);
        self.shapes.prepare(device, queue, frame);
    }

    /// Draws the prepared frame into a pass.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.heatmap.paint(pass);
        self.shapes.paint(pass);
    }

    /// The single entry point: uploads `frame` and draws it into `target`,
    /// clearing it. With `frame.field_scale` s > 1 the heat map is drawn at
    /// 1/s of the resolution and stretched (see [`upsample`]).
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        frame: &FrameData,
    ) {
        let scale = frame.field_scale.max(1);
        let Some(key) = frame.field_key else {
            self.kept = None;
            return self.render_direct(device, queue, encoder, target, frame);
        };
        // Whether the texture holds this very field already, or should now.
        let (reuse, keep) = if self.keep_field {
            let inputs = FieldInputs::of(frame, key, scale);
            if frame.field_hold && scale > 1 && self.holds_view_of(&inputs) {
                // The field of an earlier frame of this view, as asked.
                (true, false)
            } else {
                self.keep_inputs(inputs)
            }
        } else {
            (false, false)
        };
        if scale == 1 && !keep {
            return self.render_direct(device, queue, encoder, target, frame);
        }
        // The same world on a target 1/s as large (s = 1: as large, kept).
        let [width, height] = frame.viewport;
        if !reuse {
            let mut params = frame.field_params;
            params.viewport_px = [
                width.max(1) as f32 / scale as f32,
                height.max(1) as f32 / scale as f32,
            ];
            self.heatmap.prepare_with(device, queue, frame, params);
        }
        self.shapes.prepare(device, queue, frame);
        encoder.push_debug_group("scene (field in a texture)");
        let low = self.upsampler.target(device, queue, [width, height], scale);
        if let (false, Some(low)) = (reuse, low) {
            let mut pass = begin_pass(
                encoder,
                low,
                "scene/field_pass",
                wgpu::LoadOp::Clear(background_of(frame)),
            );
            self.heatmap.paint(&mut pass);
        }
        {
            let mut pass = begin_pass(
                encoder,
                target,
                "scene/pass",
                wgpu::LoadOp::Clear(background_of(frame)),
            );
            self.upsampler.paint(&mut pass);
            self.shapes.paint(&mut pass);
        }
        encoder.pop_debug_group();
    }

    /// The field (if any) and the shapes straight into `target`.
    fn render_direct(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        frame: &FrameData,
    ) {
        self.prepare(device, queue, frame);
        encoder.push_debug_group("scene");
        {
            let mut pass = begin_pass(
                encoder,
                target,
                "scene/pass",
                wgpu::LoadOp::Clear(background_of(frame)),
            );
            self.paint(&mut pass);
        }
        encoder.pop_debug_group();
    }

    /// Draws the raw heat-map value of `frame` into a `heatmap::RAW_FORMAT`
    /// `target` (the GPU = CPU field test).
    #[cfg(test)]
    pub fn render_raw_field(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        frame: &FrameData,
    ) {
        self.heatmap.prepare_raw(device, queue, frame);
        let mut pass = begin_pass(
            encoder,
            target,
            "heatmap/raw_pass",
            wgpu::LoadOp::Clear(wgpu::Color::BLACK),
        );
        self.heatmap.paint_raw(&mut pass);
    }
}

/// A render pass with one colour attachment, no depth.
pub fn begin_pass<'encoder>(
    encoder: &'encoder mut wgpu::CommandEncoder,
    target: &wgpu::TextureView,
    label: &str,
    load: wgpu::LoadOp<wgpu::Color>,
) -> wgpu::RenderPass<'encoder> {
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load,
                store: wgpu::StoreOp::Store,
            },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}
