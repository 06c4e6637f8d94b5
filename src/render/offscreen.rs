//! An offscreen colour target and its read-back: rows padded to wgpu's
//! 256-byte copy alignment, one buffer reused across frames.

use crate::render::RenderError;

/// Format of offscreen targets: the shaders write linear colour, the target
/// encodes sRGB, so the read-back bytes are ready for a PNG.
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// An offscreen texture with its read-back buffer.
pub struct OffscreenTarget {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    linear_view: wgpu::TextureView,
    readback: wgpu::Buffer,
    width: u32,
    height: u32,
    bytes_per_pixel: u32,
    padded_row_bytes: u32,
}

impl OffscreenTarget {
    /// A `width × height` target of `format` (RGBA8 or R32Float).
    pub fn new(
        device: &wgpu::Device,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
    ) -> Result<Self, RenderError> {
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
        // An sRGB target is stored non-sRGB with an sRGB view, so that egui
        // (which blends in gamma space) can draw through the plain view.
        let storage_format = format.remove_srgb_suffix();
        let view_formats = [format];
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
            format: storage_format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: if storage_format == format {
                &[]
            } else {
                &view_formats
            },
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            format: Some(format),
            ..Default::default()
        });
        let linear_view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("offscreen/readback"),
            size: u64::from(padded_row_bytes) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Ok(Self {
            texture,
            view,
            linear_view,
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

    /// A non-sRGB view of the same texture (for egui).
    pub fn linear_view(&self) -> &wgpu::TextureView {
        &self.linear_view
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
        self.read(&gpu.device)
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

    /// Waits for the copy and returns the pixels, tightly packed, row by row from the top.
    pub fn read(&self, device: &wgpu::Device) -> Result<Vec<u8>, RenderError> {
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
        Ok(pixels)
    }
}
