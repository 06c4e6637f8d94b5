//! The wgpu instance, adapter, device and queue, shared by the window and the
//! headless paths.
//!
//! How it works: the adapter comes from the environment (`WGPU_BACKEND`,
//! `WGPU_ADAPTER_NAME`) or the default; what flockfield needs of it is checked
//! before a device is opened, so a missing capability is refused up front with
//! its name. Validation errors that wgpu reports later are collected (not just
//! logged): every operation that produces a frame calls
//! [`GpuContext::check_errors`] and fails instead of writing a blank picture.

use std::sync::{Arc, Mutex};

use crate::render::RenderError;

/// Storage buffers the heat map's fragment shader binds (boids, obstacles, gain tables).
pub const FRAGMENT_STORAGE_BUFFERS: u32 = 3;

/// Validation errors reported by wgpu and not yet taken (the first few are kept).
#[derive(Clone, Default)]
struct ErrorLog(Arc<Mutex<Vec<String>>>);

/// Errors kept until someone takes them; later ones are counted, not stored.
const KEPT_ERRORS: usize = 8;

impl ErrorLog {
    fn push(&self, message: String) {
        if let Ok(mut errors) = self.0.lock()
            && errors.len() < KEPT_ERRORS
        {
            errors.push(message);
        }
    }

    fn take(&self) -> Vec<String> {
        self.0
            .lock()
            .map(|mut errors| std::mem::take(&mut *errors))
            .unwrap_or_default()
    }
}

/// A device and its queue, with the adapter they came from.
pub struct GpuContext {
    /// The instance.
    pub instance: wgpu::Instance,
    /// The adapter.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    errors: ErrorLog,
}

impl GpuContext {
    /// Picks an adapter (honouring `WGPU_BACKEND`, `WGPU_ADAPTER_NAME`,
    /// `WGPU_POWER_PREF`) compatible with `compatible_surface`, if given,
    /// checks that it can draw flockfield's frames, and opens a device with the
    /// adapter's own texture limits.
    pub fn new(
        instance: wgpu::Instance,
        compatible_surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Self, RenderError> {
        let adapter = pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(
            &instance,
            compatible_surface,
        ))
        .map_err(|error| RenderError::NoAdapter(error.to_string()))?;
        let description = describe(&adapter);
        log::info!("GPU adapter: {description}");
        check_capabilities(&adapter)?;
        // The downlevel defaults cap 2D textures at 2048; take what the adapter has.
        let required_limits = wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits());
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("flockfield/device"),
            required_features: wgpu::Features::empty(),
            required_limits,
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|error| RenderError::Device {
            adapter: description,
            error,
        })?;
        // Validation errors are bugs or missing capabilities: keep them for
        // `check_errors` (which fails the frame) instead of wgpu's default panic.
        let errors = ErrorLog::default();
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |error: wgpu::Error| {
            // Reported once, by whoever checks (`check_errors`).
            log::debug!("wgpu: {error}");
            sink.push(error.to_string());
        }));
        Ok(Self {
            instance,
            adapter,
            device,
            queue,
            errors,
        })
    }

    /// A context without a window (headless rendering, tests), on the
    /// backends `WGPU_BACKEND` names (all by default).
    pub fn headless() -> Result<Self, RenderError> {
        Self::headless_on(wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all()))
    }

    /// A context without a window on exactly `backends` (tests that run on
    /// Vulkan and on GL alike).
    pub fn headless_on(backends: wgpu::Backends) -> Result<Self, RenderError> {
        let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        descriptor.backends = backends;
        Self::new(wgpu::Instance::new(descriptor), None)
    }

    /// A one-line description of the adapter.
    pub fn adapter_description(&self) -> String {
        describe(&self.adapter)
    }

    /// The formats to render into, for an 8-bit RGBA or BGRA target `base`
    /// (sRGB suffix or not), as this adapter allows.
    pub fn target_formats(&self, base: wgpu::TextureFormat) -> TargetFormats {
        TargetFormats::new(base, self.adapter.get_downlevel_capabilities().flags)
    }

    /// Fails with every wgpu validation error reported since the last call.
    pub fn check_errors(&self) -> Result<(), RenderError> {
        let errors = self.errors.take();
        if errors.is_empty() {
            return Ok(());
        }
        Err(RenderError::Validation {
            adapter: self.adapter_description(),
            message: errors.join("\n"),
        })
    }
}

/// "name (backend, device type)".
fn describe(adapter: &wgpu::Adapter) -> String {
    let info = adapter.get_info();
    format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
}

/// Refuses an adapter that lacks what the heat map needs, naming what is missing.
fn check_capabilities(adapter: &wgpu::Adapter) -> Result<(), RenderError> {
    let limits = adapter.limits();
    let mut missing = Vec::new();
    if limits.max_storage_buffers_per_shader_stage < FRAGMENT_STORAGE_BUFFERS {
        missing.push(format!(
            "{FRAGMENT_STORAGE_BUFFERS} read-only storage buffers in a fragment shader \
             (the adapter allows {})",
            limits.max_storage_buffers_per_shader_stage
        ));
    }
    if limits.max_uniform_buffers_per_shader_stage < 1 {
        missing.push("a uniform buffer per shader stage".to_owned());
    }
    if missing.is_empty() {
        return Ok(());
    }
    Err(RenderError::MissingCapability {
        adapter: describe(adapter),
        missing: missing.join("; "),
    })
}

/// Which formats a frame is drawn in. The scene's shaders write linear colour
/// into an sRGB view; egui (which blends in gamma space) draws through a
/// non-sRGB view of the same texture when the adapter can view one texture in
/// two formats (`DownlevelFlags::VIEW_FORMATS`: Vulkan, Metal, DX12). Without
/// it (OpenGL, e.g. llvmpipe GL) the texture is sRGB itself, and egui draws
/// into it as an sRGB target (egui-wgpu then writes linear colour, so its
/// translucent edges blend in linear space: a slightly different look).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TargetFormats {
    /// The texture's own format.
    pub storage: wgpu::TextureFormat,
    /// The view the scene draws through (sRGB).
    pub scene: wgpu::TextureFormat,
    /// The view egui draws through.
    pub ui: wgpu::TextureFormat,
}

impl TargetFormats {
    /// The formats for `base` on an adapter with these downlevel `flags`.
    pub fn new(base: wgpu::TextureFormat, flags: wgpu::DownlevelFlags) -> Self {
        let scene = base.add_srgb_suffix();
        if flags.contains(wgpu::DownlevelFlags::VIEW_FORMATS) {
            let linear = base.remove_srgb_suffix();
            Self {
                storage: linear,
                scene,
                ui: linear,
            }
        } else {
            Self {
                storage: scene,
                scene,
                ui: scene,
            }
        }
    }

    /// The extra view formats the texture (or surface) must be created with.
    pub fn view_formats(&self) -> Vec<wgpu::TextureFormat> {
        [self.scene, self.ui]
            .into_iter()
            .filter(|format| *format != self.storage)
            .collect()
    }
}

/// A GPU buffer that grows to fit what is written into it (never shrinks).
pub struct GrowingBuffer {
    label: &'static str,
    usage: wgpu::BufferUsages,
    buffer: wgpu::Buffer,
}

impl GrowingBuffer {
    /// An empty buffer of at least 16 bytes (bindings may not be empty).
    pub fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> Self {
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        Self {
            label,
            usage,
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 256,
                usage,
                mapped_at_creation: false,
            }),
        }
    }

    /// Uploads `bytes`; returns `true` if the buffer was replaced (bind groups must be rebuilt).
    pub fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) -> bool {
        let needed = (bytes.len() as u64).max(16).next_multiple_of(16);
        let grown = needed > self.buffer.size();
        if grown {
            self.buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(self.label),
                size: needed.next_power_of_two(),
                usage: self.usage,
                mapped_at_creation: false,
            });
        }
        if !bytes.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
        grown
    }

    /// The buffer.
    pub fn buffer(&self) -> &wgpu::Buffer {
        &self.buffer
    }
}

/// A bind group layout entry of a buffer (`ty`: uniform or storage) seen by `visibility`.
pub fn buffer_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    ty: wgpu::BufferBindingType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A bind group layout entry of a 2D float texture read by the fragment stage.
pub fn texture_entry(binding: u32, filterable: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

/// The vertex stage of a full-screen triangle: `vs_main` of `module`, no buffers.
pub fn fullscreen_vertex(module: &wgpu::ShaderModule) -> wgpu::VertexState<'_> {
    wgpu::VertexState {
        module,
        entry_point: Some("vs_main"),
        compilation_options: wgpu::PipelineCompilationOptions::default(),
        buffers: &[],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_view_formats_the_texture_is_srgb_itself() {
        let base = wgpu::TextureFormat::Rgba8UnormSrgb;
        let gl = TargetFormats::new(base, wgpu::DownlevelFlags::empty());
        assert_eq!(gl.storage, wgpu::TextureFormat::Rgba8UnormSrgb);
        assert_eq!(gl.scene, gl.storage);
        assert_eq!(gl.ui, gl.storage);
        assert!(gl.view_formats().is_empty(), "GL has no view formats");

        let vulkan = TargetFormats::new(base, wgpu::DownlevelFlags::all());
        assert_eq!(vulkan.storage, wgpu::TextureFormat::Rgba8Unorm);
        assert_eq!(vulkan.scene, wgpu::TextureFormat::Rgba8UnormSrgb);
        assert_eq!(vulkan.ui, wgpu::TextureFormat::Rgba8Unorm);
        assert_eq!(vulkan.view_formats(), [wgpu::TextureFormat::Rgba8UnormSrgb]);

        // A surface that offers only BGRA keeps its channel order.
        let surface =
            TargetFormats::new(wgpu::TextureFormat::Bgra8Unorm, wgpu::DownlevelFlags::all());
        assert_eq!(surface.scene, wgpu::TextureFormat::Bgra8UnormSrgb);
        assert_eq!(surface.storage, wgpu::TextureFormat::Bgra8Unorm);
    }
}
