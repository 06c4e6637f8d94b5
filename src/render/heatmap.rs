//! The heat map of the potential field: a full-screen triangle, no vertex
//! buffer; the fragment shader (shaders/heatmap.wgsl) evaluates the analytic
//! field per pixel from storage arrays of boids and obstacles, so it is sharp
//! at any zoom.
//!
//! # The field, and which code computes it
//!
//! At a point p, boid i at rest (v = ω = 0, θ = t_i3) would feel its own
//! terms of L (paper eq. 4.3):
//! F_i(p) = H_N(|p − t_i|²) + G_i(p) R_i(p), with G_i(p) = ½|p − t_i|² (3.2) and
//! R_i(p) = Σ_k α_ik/W_k(p) (3.3) + Σ_{j≠i} β_ij/V_j(p) (3.4) + Σ_s γ_is/U_is(0) (3.5).
//! Outside the domain of L (some W_k or V_j ≤ 0) it is undefined and drawn as stripes.
//!
//! | WGSL (heatmap.wgsl) | Rust twin (`sim::potential`) | paper |
//! |---|---|---|
//! | `attraction_of` | `Attraction` in `field_at` | H_N, 3.1 (`log`) or H/2 (`quadratic`) |
//! | `add_barrier` | the `W`/`V` terms of `field_at` | α/W (3.3), β/V (3.4) |
//! | `obstacle_terms` | obstacle loop of `field_at` | Σ_k α_ik/W_ik |
//! | `boid_terms` | boid loop of `field_at` | Σ_{j≠i} β_ij/V_ij |
//! | `boid_field`, `field_of` | `field_at` | F_i = H_N + G_i R_i |
//! | `flock_field` | `flock_field_at` | min_i F_i |
//!
//! `tests/gpu_field.rs` renders the raw value (`fs_raw_*`) and compares every
//! pixel with the twin, for both attraction forms, both modes, per-pair gains.
//!
//! Cost: O(pixels × (n + m)) in both modes. The flock mode (a minimum over n
//! boids of O(n + m) sums) would be O(pixels × n (n + m)); with row-uniform
//! gains (every scenario here) the obstacle and boid sums are shared by all
//! boids, so it stays O(pixels × (n + m)).
//!
//! # Pipeline constants, not uniforms, steer the shader (a lavapipe leak)
//!
//! Mesa 22.3's lavapipe (Debian 12's `mesa-vulkan-drivers` 22.3.6, the CI
//! rasterizer) "inlines" uniforms that a fragment shader's branches or loop
//! bounds read: at every draw after a pipeline or descriptor bind it clones
//! the shader's NIR, folds in the uniform values and compiles a new shader,
//! without freeing the previous one (`update_inline_shader_state` in
//! `lvp_execute.c`; later Mesa versions cache the variants). The heat map's
//! loop bounds and mode flags were uniforms, so every frame leaked one compile:
//! ≈ 0.9 MB a frame whatever its size (issue 7: `render` of 1201 frames peaked
//! at 1.14 GB; the window grew by ~7 MB/s). With the uniform moved into a
//! storage buffer the leak stopped but frames drew ~7× slower (no constant
//! folding). So every value that decides control flow is a pipeline-overridable
//! constant ([`FieldPipelineKey`]): the uniform feeds arithmetic only, nothing
//! is inlined, the loops still unroll, and memory stays flat
//! (`tests/issue_7_memory.rs`). A new key (another boid count, the other
//! attraction, contours toggled, another selected boid) builds one pipeline.

use std::collections::HashMap;

use crate::render::extract::FrameData;
use crate::render::gpu::GrowingBuffer;
use crate::render::gpu_data::{FieldParams, FieldPipelineKey, FieldShader};

/// Pipelines kept; the least recently used goes when a new one would exceed it.
const PIPELINE_CACHE_SIZE: usize = 12;

/// What a pipeline writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Output {
    /// Colour, into the renderer's target format.
    Color,
    /// The raw field value into [`RAW_FORMAT`] (tests).
    Raw,
}

/// A built pipeline and when it was last used.
struct CachedPipeline {
    pipeline: wgpu::RenderPipeline,
    last_used: u64,
}

/// The heat map's pipelines and buffers.
pub struct HeatmapRenderer {
    format: wgpu::TextureFormat,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    pipelines: HashMap<(FieldPipelineKey, Output), CachedPipeline>,
    /// The key of the prepared frame; `None` when the heat map is off.
    key: Option<FieldPipelineKey>,
    uses: u64,
    uniforms: wgpu::Buffer,
    boids: GrowingBuffer,
    obstacles: GrowingBuffer,
    tables: GrowingBuffer,
    bind_group: wgpu::BindGroup,
}

/// The shader source: the colormap helpers, then the heat map.
pub fn shader_source() -> String {
    format!(
        "{}\n{}",
        include_str!("../../shaders/colormap.wgsl"),
        include_str!("../../shaders/heatmap.wgsl")
    )
}

/// Format of the raw-value target of [`HeatmapRenderer::paint_raw`]: each
/// pixel holds the f32 field value's bits, little-endian (GL cannot render
/// into R32Float, and every backend renders RGBA8). Decode with [`raw_value`].
pub const RAW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The field value of one read-back pixel of a [`RAW_FORMAT`] target (−1 outside the domain).
pub fn raw_value(pixel: [u8; 4]) -> f32 {
    f32::from_le_bytes(pixel)
}

impl HeatmapRenderer {
    /// The shader, layouts and buffers for targets of `format`; pipelines are
    /// built by [`Self::prepare`] for the constants a frame needs.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("heatmap/shader"),
            source: wgpu::ShaderSource::Wgsl(shader_source().into()),
        });
        let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let storage = wgpu::BufferBindingType::Storage { read_only: true };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("heatmap/bind_group_layout"),
            entries: &[
                entry(0, wgpu::BufferBindingType::Uniform),
                entry(1, storage),
                entry(2, storage),
                entry(3, storage),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("heatmap/pipeline_layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("heatmap/uniforms"),
            size: std::mem::size_of::<FieldParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let storage_usage = wgpu::BufferUsages::STORAGE;
        let boids = GrowingBuffer::new(device, "heatmap/boids", storage_usage);
        let obstacles = GrowingBuffer::new(device, "heatmap/obstacles", storage_usage);
        let tables = GrowingBuffer::new(device, "heatmap/tables", storage_usage);
        let bind_group =
            Self::bind_group(device, &layout, &uniforms, [&boids, &obstacles, &tables]);
        Self {
            format,
            layout,
            pipeline_layout,
            module,
            pipelines: HashMap::new(),
            key: None,
            uses: 0,
            uniforms,
            boids,
            obstacles,
            tables,
            bind_group,
        }
    }

    fn build_pipeline(
        &self,
        device: &wgpu::Device,
        key: &FieldPipelineKey,
        output: Output,
    ) -> wgpu::RenderPipeline {
        let (entry, format, label) = match (key.shader, output) {
            (FieldShader::Boid, Output::Color) => ("fs_boid", self.format, "heatmap/boid_pipeline"),
            (FieldShader::Flock, Output::Color) => {
                ("fs_flock", self.format, "heatmap/flock_pipeline")
            }
            (FieldShader::Boid, Output::Raw) => {
                ("fs_raw_boid", RAW_FORMAT, "heatmap/raw_boid_pipeline")
            }
            (FieldShader::Flock, Output::Raw) => {
                ("fs_raw_flock", RAW_FORMAT, "heatmap/raw_flock_pipeline")
            }
        };
        let constants = key.constants();
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(&self.pipeline_layout),
            vertex: wgpu::VertexState {
                module: &self.module,
                entry_point: Some("vs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &self.module,
                entry_point: Some(entry),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants: &constants,
                    ..Default::default()
                },
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
    }

    /// Makes sure the pipeline for (`key`, `output`) exists, evicting the
    /// least recently used one beyond [`PIPELINE_CACHE_SIZE`].
    fn ensure_pipeline(&mut self, device: &wgpu::Device, key: FieldPipelineKey, output: Output) {
        self.uses += 1;
        let uses = self.uses;
        if let Some(cached) = self.pipelines.get_mut(&(key, output)) {
            cached.last_used = uses;
            return;
        }
        if self.pipelines.len() >= PIPELINE_CACHE_SIZE
            && let Some(oldest) = self
                .pipelines
                .iter()
                .min_by_key(|(_, cached)| cached.last_used)
                .map(|(key, _)| *key)
        {
            self.pipelines.remove(&oldest);
        }
        let pipeline = self.build_pipeline(device, &key, output);
        self.pipelines.insert(
            (key, output),
            CachedPipeline {
                pipeline,
                last_used: uses,
            },
        );
    }

    fn bind_group(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        uniforms: &wgpu::Buffer,
        storage: [&GrowingBuffer; 3],
    ) -> wgpu::BindGroup {
        let mut entries = vec![wgpu::BindGroupEntry {
            binding: 0,
            resource: uniforms.as_entire_binding(),
        }];
        for (index, buffer) in storage.iter().enumerate() {
            entries.push(wgpu::BindGroupEntry {
                binding: index as u32 + 1,
                resource: buffer.buffer().as_entire_binding(),
            });
        }
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("heatmap/bind_group"),
            layout,
            entries: &entries,
        })
    }

    /// Uploads the frame's field data and builds its pipeline if it is new.
    pub fn prepare(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: &FrameData) {
        self.key = frame.field_key;
        let Some(key) = frame.field_key else {
            return;
        };
        self.ensure_pipeline(device, key, Output::Color);
        self.upload(device, queue, frame);
    }

    fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: &FrameData) {
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&frame.field_params));
        let mut grown = false;
        grown |= self
            .boids
            .write(device, queue, bytemuck::cast_slice(&frame.field_boids));
        grown |= self
            .obstacles
            .write(device, queue, bytemuck::cast_slice(&frame.field_obstacles));
        grown |= self
            .tables
            .write(device, queue, bytemuck::cast_slice(&frame.gain_tables));
        if grown {
            self.bind_group = Self::bind_group(
                device,
                &self.layout,
                &self.uniforms,
                [&self.boids, &self.obstacles, &self.tables],
            );
        }
    }

    /// Draws the heat map (after [`Self::prepare`]); nothing when it is off.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.draw(pass, Output::Color);
    }

    fn draw(&self, pass: &mut wgpu::RenderPass<'_>, output: Output) {
        let Some(key) = self.key else {
            return;
        };
        let Some(cached) = self.pipelines.get(&(key, output)) else {
            return;
        };
        pass.set_pipeline(&cached.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }

    /// Uploads `frame` and builds its raw-value pipeline (for tests).
    pub fn prepare_raw(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: &FrameData) {
        self.key = frame.field_key;
        let Some(key) = frame.field_key else {
            return;
        };
        self.ensure_pipeline(device, key, Output::Raw);
        self.upload(device, queue, frame);
    }

    /// Draws the raw field value into a [`RAW_FORMAT`] target (−1 outside the
    /// domain), after [`Self::prepare_raw`].
    pub fn paint_raw(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.draw(pass, Output::Raw);
    }
}
