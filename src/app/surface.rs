//! The window's surface: its formats, configuration, and frame acquisition
//! with wgpu's transient failures handled (as wgpu's example framework's
//! `SurfaceWrapper`): `Timeout`/`Occluded` skip a frame, `Outdated`/`Lost`
//! reconfigure and ask for another, a zero size is skipped.

use crate::render::{GpuContext, RenderError, TargetFormats};

/// A frame to draw into: the surface texture and its two views.
pub struct SurfaceFrame {
    /// The texture to present.
    pub texture: wgpu::SurfaceTexture,
    /// The view the scene draws through (sRGB).
    pub scene_view: wgpu::TextureView,
    /// The view egui draws through (see `TargetFormats`).
    pub ui_view: wgpu::TextureView,
}

/// What [`WindowSurface::acquire`] got.
pub enum Acquired {
    /// A frame to draw.
    Frame(Box<SurfaceFrame>),
    /// Nothing to draw this time (timeout, occluded, minimised).
    Skip,
    /// The surface was reconfigured; draw again.
    Retry,
}

/// The window's surface and its configuration.
pub struct WindowSurface {
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    formats: TargetFormats,
}

impl WindowSurface {
    /// Configures `surface` for a `size` window on `gpu`.
    pub fn new(
        gpu: &GpuContext,
        surface: wgpu::Surface<'static>,
        size: [u32; 2],
    ) -> Result<Self, RenderError> {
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
        // Copies into frames let the window keep egui's drawing (`Painter::paint_with_kept_ui`).
        let copy = capabilities.usages.contains(wgpu::TextureUsages::COPY_DST);
        let usage = if copy {
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_DST
        } else {
            wgpu::TextureUsages::RENDER_ATTACHMENT
        };
        let config = wgpu::SurfaceConfiguration {
            usage,
            format: formats.storage,
            width: size[0].max(1),
            height: size[1].max(1),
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
        Ok(Self {
            surface,
            config,
            formats,
        })
    }

    /// Whether frames can be copied into (to keep egui's drawing between frames).
    pub fn can_copy_into(&self) -> bool {
        self.config.usage.contains(wgpu::TextureUsages::COPY_DST)
    }

    /// The formats of the frames' views.
    pub fn formats(&self) -> TargetFormats {
        self.formats
    }

    /// The surface's size in pixels.
    pub fn size(&self) -> [u32; 2] {
        [self.config.width, self.config.height]
    }

    /// Follows a window resize; a zero size (minimised) keeps the old one.
    pub fn resize(&mut self, gpu: &GpuContext, size: [u32; 2]) {
        if size[0] == 0 || size[1] == 0 {
            return;
        }
        self.config.width = size[0];
        self.config.height = size[1];
        self.surface.configure(&gpu.device, &self.config);
    }

    /// The next frame, or why there is none.
    pub fn acquire(&mut self, gpu: &GpuContext) -> Acquired {
        let texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(texture)
            | wgpu::CurrentSurfaceTexture::Suboptimal(texture) => texture,
            wgpu::CurrentSurfaceTexture::Timeout
            | wgpu::CurrentSurfaceTexture::Occluded
            | wgpu::CurrentSurfaceTexture::Validation => return Acquired::Skip,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&gpu.device, &self.config);
                return Acquired::Retry;
            }
        };
        let view_of = |format| {
            texture.texture.create_view(&wgpu::TextureViewDescriptor {
                format: Some(format),
                ..Default::default()
            })
        };
        let scene_view = view_of(self.formats.scene);
        let ui_view = view_of(self.formats.ui);
        Acquired::Frame(Box::new(SurfaceFrame {
            texture,
            scene_view,
            ui_view,
        }))
    }
}
