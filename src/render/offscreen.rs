//! An offscreen colour target and its read-back: rows padded to wgpu's
//! 256-byte copy alignment, one buffer reused across frames.

use crate::render::{GpuContext, RenderError, TargetFormats};

/// Format the scene draws offscreen targets in: the shaders write linear
/// colour, the view encodes sRGB, so the read-back bytes are ready for a PNG.
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// An offscreen texture with its read-back buffer.
pub struct OffscreenTarget {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    ui_view: wgpu::TextureView,
    formats: TargetFormats,
    readback: wgpu::Buffer,
    width: u32,
    height: u32,
    bytes_per_pixel: u32,
    padded_row_bytes: u32,
}

impl OffscreenTarget {
    /// A `width × height` target of `format` on `gpu` (an sRGB colour format, or
    /// any other, e.g. [`crate::render::heatmap::RAW_FORMAT`]).
    pub fn new(
        gpu: &GpuContext,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
    ) -> Result<Self, RenderError> {
        let device = &gpu.device;
        let limit = device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > limit || height > limit {
            return Err(RenderError::Size(format!(
                "{width}x{height} is not a valid target size: each side must be 1..={limit} on this adapter"
            )));
        }
        let bytes_per_pixel = format
            .block_copy_size(None)
            .ok_or_else(|| RenderError::Size(format!("{format:?} cannot be read back")))?;
        let padded_row_bytes =
            (width * bytes_per_pixel).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        // An sRGB colour target gets an sRGB view for the scene and, where the
        // adapter allows, a non-sRGB view for egui (see `TargetFormats`);
        // any other format is drawn as it is.
        let formats = if format.is_srgb() {
            gpu.target_formats(format)
        } else {
            TargetFormats {
                storage: format,
                scene: format,
                ui: format,
            }
        };
        let view_formats = formats.view_formats();
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen/texture"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: formats.storage,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &view_formats,
        });
        let view_of = |format| {
            texture.create_view(&wgpu::TextureViewDescriptor {
                format: Some(format),
                ..Default::default()
            })
        };
        let view = view_of(formats.scene);
        let ui_view = view_of(formats.ui);
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("offscreen/readback"),
            size: u64::from(padded_row_bytes) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        gpu.check_errors()?;
        Ok(Self {
            texture,
            view,
            ui_view,
            formats,
            readback,
            width,
            height,
            bytes_per_pixel,
            padded_row_bytes,
        })
    }

    /// The view to render into.
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// The view egui draws through (non-sRGB where the adapter allows; see `TargetFormats`).
    pub fn ui_view(&self) -> &wgpu::TextureView {
        &self.ui_view
    }

    /// The formats of the views.
    pub fn formats(&self) -> TargetFormats {
        self.formats
    }

    /// (width, height) in pixels.
    pub fn size(&self) -> [u32; 2] {
        [self.width, self.height]
    }

    /// Renders `frame` with `renderer` into this target and reads it back (RGBA8, from the top).
    pub fn render_and_read(
        &self,
        gpu: &crate::render::GpuContext,
        renderer: &mut crate::render::SceneRenderer,
        frame: &crate::render::FrameData,
    ) -> Result<Vec<u8>, RenderError> {
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("offscreen/encoder"),
            });
        renderer.render(&gpu.device, &gpu.queue, &mut encoder, self.view(), frame);
        self.copy_to_readback(&mut encoder);
        gpu.queue.submit([encoder.finish()]);
        self.read(gpu)
    }

    /// Records the copy of the texture into the read-back buffer.
    pub fn copy_to_readback(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row_bytes),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width,
                height: self.height,
                depth_or_array_layers: 1,
            },
        );
    }

    /// Waits for the copy and returns the pixels, tightly packed, row by row
    /// from the top; fails if wgpu reported a validation error since the last check.
    pub fn read(&self, gpu: &GpuContext) -> Result<Vec<u8>, RenderError> {
        let device = &gpu.device;
        let slice = self.readback.slice(..);
        let (sender, receiver) = std::sync::mpsc::sync_channel(1);
        slice.map_async(wgpu::MapMode::Read, move |result| {
            sender.send(result).ok();
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|error| RenderError::Readback(error.to_string()))?;
        receiver
            .recv()
            .map_err(|error| RenderError::Readback(error.to_string()))?
            .map_err(|error| RenderError::Readback(error.to_string()))?;
        let row_bytes = (self.width * self.bytes_per_pixel) as usize;
        let mut pixels = Vec::with_capacity(row_bytes * self.height as usize);
        {
            let mapped = slice
                .get_mapped_range()
                .map_err(|error| RenderError::Readback(error.to_string()))?;
            for row in mapped.chunks_exact(self.padded_row_bytes as usize) {
                pixels.extend_from_slice(&row[..row_bytes]);
            }
        }
        self.readback.unmap();
        gpu.check_errors()?;
        Ok(pixels)
    }
}
