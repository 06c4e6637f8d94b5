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
//! The unit tests below render the raw value (`fs_raw_*`) and compares every
//! pixel with the twin, for both attraction forms, both modes, per-pair gains.
//!
//! Cost: O(pixels × (n + m)) in both modes. The flock mode (a minimum over n
//! boids of O(n + m) sums) would be O(pixels × n (n + m)); with row-uniform
//! gains (every scenario here) the obstacle and boid sums are shared by all
//! boids, so it stays O(pixels × (n + m)).
//!
//! # Pipeline constants, not uniforms, steer the shader
//!
//! Mesa 22.3's lavapipe (the CI rasterizer) recompiles a fragment shader whose
//! branches or loop bounds read a uniform at every draw, and keeps the old
//! compile (≈ 0.9 MB a frame). So every value that decides control flow is a
//! pipeline-overridable constant ([`FieldPipelineKey`], one cached pipeline per
//! key); the uniform feeds arithmetic only. `tests/memory_while_drawing.rs`
//! guards it.
//!
//! # The flock in uniform memory (3–5× faster on lavapipe)
//!
//! The boids and obstacles are uploaded twice: as storage arrays and as
//! fixed-size uniform copies (up to [`UNIFORM_BOIDS_MAX`] boids and
//! [`UNIFORM_OBSTACLES_MAX`] obstacles, `UNIFORM_SCENE` set; a boid's position
//! and target in one array of vec4, its gains in another, each 16 KiB, the
//! downlevel limit of a uniform binding, so the largest flock, 1000, fits). lavapipe loads a
//! storage array element separately for every pixel lane, but a uniform
//! element once for all of them, and those loads were half of the field's
//! cost. Measured at 1280×720 on this 2-core machine (the arrowhead, idle): the
//! leader's field went from 101 to 30 ms a frame, the flock's from 237 to 48;
//! the values, and so the goldens, are bit for bit the same. At 1000 boids
//! (`render swarm-1000`, 1280×720, leader field at 1/5), which read the storage
//! arrays while the copy held 512: 317 → 87 ms a frame, 2.7 → 6.9 frames/s. The uniform copies
//! only feed arithmetic (no branch reads them), so nothing is inlined (see
//! above). Larger flocks read the storage arrays, which a test also checks
//! against the CPU field.

use std::collections::HashMap;

use crate::render::FrameData;
use crate::render::gpu::{GrowingBuffer, buffer_entry, fullscreen_vertex};
use crate::render::gpu_data::{
    FieldObstacle, FieldParams, FieldPipelineKey, FieldShader, UNIFORM_BOIDS_MAX,
    UNIFORM_OBSTACLES_MAX,
};

/// Pipelines kept; the least recently used goes when a new one would exceed it.
const PIPELINE_CACHE_SIZE: usize = 12;

/// What a pipeline writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Output {
    /// Colour, into the renderer's target format.
    Color,
    /// The raw field value into [`RAW_FORMAT`] (the GPU = CPU test).
    #[cfg_attr(not(test), allow(dead_code))]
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
    walls: GrowingBuffer,
    /// The boids and obstacles again, in uniform memory (`UNIFORM_SCENE`):
    /// the boids' (position, target) and their gains as two arrays of vec4.
    uniform_places: wgpu::Buffer,
    uniform_gains: wgpu::Buffer,
    uniform_obstacles: wgpu::Buffer,
    /// The two halves of the uniform boid copy as they are written, kept so
    /// that a frame does not allocate them.
    staged: (Vec<[f32; 4]>, Vec<[f32; 4]>),
    bind_group: wgpu::BindGroup,
    /// The prepared frame's `field_area` in the pixels of the target drawn
    /// into (a coarser target's, scaled), with that target's size.
    scissor: Option<([u32; 4], [u32; 2])>,
}

/// `frame.field_area` in a target of `viewport_px` (the frame's own, or a
/// coarser one's): whole pixels that cover the area, inside the target; `None`
/// for the whole target or an empty area.
fn scissor_in(frame: &FrameData, viewport_px: [f32; 2]) -> Option<([u32; 4], [u32; 2])> {
    let [x, y, width, height] = frame.field_area?;
    let target = [viewport_px[0].ceil() as u32, viewport_px[1].ceil() as u32];
    let scale = f64::from(frame.viewport[0].max(1)) / f64::from(viewport_px[0].max(1.0));
    let low = |value: u32| (f64::from(value) / scale).floor() as u32;
    let high = |value: u32| (f64::from(value) / scale).ceil() as u32;
    let (x0, y0) = (low(x).min(target[0]), low(y).min(target[1]));
    let (x1, y1) = (
        high(x + width).min(target[0]),
        high(y + height).min(target[1]),
    );
    (x1 > x0 && y1 > y0).then_some(([x0, y0, x1 - x0, y1 - y0], target))
}

/// Bytes of each half of the uniform boid copy: `array<vec4<f32>, UNIFORM_BOIDS_MAX>`
/// (16 KiB, the downlevel limit of a uniform binding).
const UNIFORM_BOIDS_BYTES: u64 = (UNIFORM_BOIDS_MAX * std::mem::size_of::<[f32; 4]>()) as u64;
/// Bytes of the uniform obstacle copy: `array<FieldObstacle, UNIFORM_OBSTACLES_MAX>`.
const UNIFORM_OBSTACLES_BYTES: u64 =
    (UNIFORM_OBSTACLES_MAX * std::mem::size_of::<FieldObstacle>()) as u64;

/// The shader source: the colormap helpers, then the heat map.
pub fn shader_source() -> String {
    format!(
        "{}\n{}",
        include_str!("../../shaders/colormap.wgsl"),
        include_str!("../../shaders/heatmap.wgsl")
    )
}

/// Format of the raw-value target of `HeatmapRenderer::paint_raw`: each
/// pixel holds the f32 field value's bits, little-endian (GL cannot render
/// into R32Float, and every backend renders RGBA8). Decode with `raw_value`.
pub const RAW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The field value of one read-back pixel of a [`RAW_FORMAT`] target (−1 outside the domain).
#[cfg(test)]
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
        let entry = |binding, ty| buffer_entry(binding, wgpu::ShaderStages::FRAGMENT, ty);
        let storage = wgpu::BufferBindingType::Storage { read_only: true };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("heatmap/bind_group_layout"),
            entries: &[
                entry(0, wgpu::BufferBindingType::Uniform),
                entry(1, storage),
                entry(2, storage),
                entry(3, storage),
                entry(4, wgpu::BufferBindingType::Uniform),
                entry(5, wgpu::BufferBindingType::Uniform),
                entry(6, storage),
                entry(7, wgpu::BufferBindingType::Uniform),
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
        let walls = GrowingBuffer::new(device, "heatmap/walls", storage_usage);
        let uniform_copy = |label, size| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let uniform_places = uniform_copy("heatmap/uniform_places", UNIFORM_BOIDS_BYTES);
        let uniform_gains = uniform_copy("heatmap/uniform_gains", UNIFORM_BOIDS_BYTES);
        let uniform_obstacles = uniform_copy("heatmap/uniform_obstacles", UNIFORM_OBSTACLES_BYTES);
        let bind_group = Self::bind_group(
            device,
            &layout,
            [
                &uniforms,
                &uniform_places,
                &uniform_obstacles,
                &uniform_gains,
            ],
            [&boids, &obstacles, &tables, &walls],
        );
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
            walls,
            uniform_places,
            uniform_gains,
            uniform_obstacles,
            staged: (Vec::new(), Vec::new()),
            bind_group,
            scissor: None,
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
            vertex: fullscreen_vertex(&self.module),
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
        [uniforms, uniform_places, uniform_obstacles, uniform_gains]: [&wgpu::Buffer; 4],
        storage: [&GrowingBuffer; 4],
    ) -> wgpu::BindGroup {
        let mut entries = vec![
            wgpu::BindGroupEntry {
                binding: 0,
                resource: uniforms.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 4,
                resource: uniform_places.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 5,
                resource: uniform_obstacles.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 7,
                resource: uniform_gains.as_entire_binding(),
            },
        ];
        // Bindings 1, 2, 3 and 6: the boids, obstacles, tables and walls.
        for (binding, buffer) in [1, 2, 3, 6].into_iter().zip(storage) {
            entries.push(wgpu::BindGroupEntry {
                binding,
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
        self.prepare_with(device, queue, frame, frame.field_params);
    }

    /// [`Self::prepare`] with other uniforms (a lower-resolution target's).
    pub fn prepare_with(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &FrameData,
        params: FieldParams,
    ) {
        self.key = frame.field_key;
        self.scissor = scissor_in(frame, params.viewport_px);
        let Some(key) = frame.field_key else {
            return;
        };
        self.ensure_pipeline(device, key, Output::Color);
        self.upload(device, queue, frame, params);
    }

    fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        frame: &FrameData,
        params: FieldParams,
    ) {
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&params));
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
        grown |= self
            .walls
            .write(device, queue, bytemuck::cast_slice(&frame.field_walls));
        if frame.field_key.is_some_and(|key| key.uniform_scene) {
            if !frame.field_boids.is_empty() {
                let (places, gains) = &mut self.staged;
                places.clear();
                gains.clear();
                for b in &frame.field_boids {
                    let ([x, y], [tx, ty]) = (b.position, b.target);
                    places.push([x, y, tx, ty]);
                    gains.push([b.alpha, b.beta, b.speed_terms, b.alpha_wall]);
                }
                queue.write_buffer(&self.uniform_places, 0, bytemuck::cast_slice(places));
                queue.write_buffer(&self.uniform_gains, 0, bytemuck::cast_slice(gains));
            }
            if !frame.field_obstacles.is_empty() {
                let obstacles = bytemuck::cast_slice(&frame.field_obstacles);
                queue.write_buffer(&self.uniform_obstacles, 0, obstacles);
            }
        }
        if grown {
            self.bind_group = Self::bind_group(
                device,
                &self.layout,
                [
                    &self.uniforms,
                    &self.uniform_places,
                    &self.uniform_obstacles,
                    &self.uniform_gains,
                ],
                [&self.boids, &self.obstacles, &self.tables, &self.walls],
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
        if let Some(([x, y, width, height], [target_width, target_height])) = self.scissor {
            pass.set_scissor_rect(x, y, width, height);
            pass.draw(0..3, 0..1);
            pass.set_scissor_rect(0, 0, target_width, target_height);
        } else {
            pass.draw(0..3, 0..1);
        }
    }

    /// Uploads `frame` and builds its raw-value pipeline (for tests).
    #[cfg(test)]
    pub fn prepare_raw(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: &FrameData) {
        self.key = frame.field_key;
        let Some(key) = frame.field_key else {
            return;
        };
        self.ensure_pipeline(device, key, Output::Raw);
        self.upload(device, queue, frame, frame.field_params);
    }

    /// Draws the raw field value into a [`RAW_FORMAT`] target (−1 outside the
    /// domain), after [`Self::prepare_raw`].
    #[cfg(test)]
    pub fn paint_raw(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.draw(pass, Output::Raw);
    }
}

#[cfg(test)]
mod tests {
    //! The heat map on the GPU equals the CPU field function of the simulation
    //! core, pixel by pixel, on every backend of the CPU rasterizers.

    use super::*;
    use crate::headless::HeadlessScene;
    use crate::render::{GpuContext, OFFSCREEN_FORMAT, OffscreenTarget, SceneRenderer};
    use crate::scene::{FieldMode, ViewSettings};
    use crate::sim::ValidScenario;
    use crate::sim::params::PerPair;
    use crate::sim::potential::{field_at, flock_field_at};
    use crate::sim::state::BOID_DIM;

    fn builtin(name: &str) -> ValidScenario {
        crate::config::builtin(name).unwrap().unwrap()
    }

    /// lavapipe (Vulkan) and llvmpipe (GL): with `CI` set both must exist.
    fn gpus() -> Vec<(&'static str, GpuContext)> {
        let mut found = Vec::new();
        for (name, backends) in [
            ("vulkan", wgpu::Backends::VULKAN),
            ("gl", wgpu::Backends::GL),
        ] {
            match GpuContext::headless_on(backends) {
                Ok(gpu) => found.push((name, gpu)),
                Err(error) if std::env::var_os("CI").is_some() => {
                    panic!("CI is set but there is no {name} adapter: {error}")
                }
                Err(error) => eprintln!("warning: skipping the {name} backend: {error}"),
            }
        }
        found
    }

    const SIZE: [u32; 2] = [256, 144];

    /// Renders the raw field of `scene` and compares every pixel with the CPU twin.
    fn compare(gpu: &GpuContext, scenario: &ValidScenario, t: f64, mode: FieldMode) {
        compare_with(gpu, scenario, t, mode, true);
    }

    /// With `uniform_scene` false the shader reads the storage arrays (the
    /// path of flocks too large for the uniform copies).
    fn compare_with(
        gpu: &GpuContext,
        scenario: &ValidScenario,
        t: f64,
        mode: FieldMode,
        uniform_scene: bool,
    ) {
        let view = ViewSettings {
            field: mode,
            ..ViewSettings::default()
        };
        let mut scene = HeadlessScene::new(gpu, scenario, SIZE, view).unwrap();
        scene.advance_to(t).unwrap();
        let mut frame = scene.frame();
        let key = frame.field_key.as_mut().unwrap();
        assert!(key.uniform_scene, "the flock fits the uniform copies");
        key.uniform_scene = uniform_scene;
        let target = OffscreenTarget::new(gpu, SIZE[0], SIZE[1], RAW_FORMAT).unwrap();
        let mut renderer = SceneRenderer::new(&gpu.device, OFFSCREEN_FORMAT);
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        renderer.render_raw_field(&gpu.device, &gpu.queue, &mut encoder, target.view(), &frame);
        target.copy_to_readback(&mut encoder);
        gpu.queue.submit([encoder.finish()]);
        let bytes = target.read(gpu).unwrap();
        let values: Vec<f32> = bytes
            .chunks_exact(4)
            .map(|b| raw_value([b[0], b[1], b[2], b[3]]))
            .collect();

        let snapshot = scene.snapshot();
        let model = snapshot.values.model.as_deref().unwrap();
        let state = crate::scene::state_of(snapshot);
        let [sx, sy] = frame.field_params.world_from_ndc_scale.map(f64::from);
        let [ox, oy] = frame.field_params.world_from_ndc_offset.map(f64::from);
        // Distance from p to the nearest ring edge that counts for this mode.
        let ring_distance = |p: [f64; 2]| {
            let mut nearest = f64::INFINITY;
            for (o, ring) in model
                .obstacles_at(snapshot.frame.sim_time_secs)
                .iter()
                .zip(&model.obstacle_rings)
            {
                nearest = nearest.min(((p[0] - o[0]).hypot(p[1] - o[1]) - ring).abs());
            }
            for (wall, ring) in model
                .walls_at(snapshot.frame.sim_time_secs)
                .iter()
                .zip(&model.wall_rings)
            {
                let [qx, qy] = crate::sim::wall::offset(wall, p);
                nearest = nearest.min((qx.hypot(qy) - ring).abs());
            }
            for (j, block) in state.chunks_exact(BOID_DIM).enumerate() {
                if mode == FieldMode::Boid(j) {
                    continue;
                }
                nearest = nearest.min(
                    ((p[0] - block[0]).hypot(p[1] - block[1]) - 2.0 * model.protective_radius)
                        .abs(),
                );
            }
            nearest
        };
        let (mut compared, mut outside, mut worst) = (0, 0, 0.0f64);
        for py in 0..SIZE[1] {
            for px in 0..SIZE[0] {
                let ndc_x = (f64::from(px) + 0.5) / f64::from(SIZE[0]) * 2.0 - 1.0;
                let ndc_y = 1.0 - (f64::from(py) + 0.5) / f64::from(SIZE[1]) * 2.0;
                let p = [ndc_x * sx + ox, ndc_y * sy + oy];
                let cpu = match mode {
                    FieldMode::Boid(i) => field_at(model, &state, i, p),
                    FieldMode::Flock => flock_field_at(model, &state, p),
                    FieldMode::Off => unreachable!(),
                };
                let gpu_value = f64::from(values[(py * SIZE[0] + px) as usize]);
                // f32 rounding of 1/W is amplified next to a ring: leave a 0.05 margin.
                if ring_distance(p) < 0.05 {
                    continue;
                }
                match cpu {
                    Some(cpu) => {
                        let error = (gpu_value - cpu).abs() / cpu.abs();
                        worst = worst.max(error);
                        assert!(
                            error <= 1e-3,
                            "{mode:?} at t = {t}, pixel ({px}, {py}) = world {p:?}: GPU {gpu_value} vs CPU {cpu}"
                        );
                        compared += 1;
                    }
                    None => {
                        assert_eq!(
                            gpu_value, -1.0,
                            "{mode:?}: pixel ({px}, {py}) is outside the domain on the CPU"
                        );
                        outside += 1;
                    }
                }
            }
        }
        assert!(compared >= 1000, "only {compared} pixels compared");
        eprintln!(
            "{mode:?} t = {t}: {compared} pixels compared, {outside} outside, worst relative error {worst:.2e}"
        );
    }

    #[test]
    fn gpu_field_equals_cpu_field_for_both_attraction_forms_and_all_modes() {
        for (backend, gpu) in gpus() {
            eprintln!("backend {backend}");
            for name in ["arrowhead", "arrowhead-log", "circular"] {
                let scenario = builtin(name);
                for mode in [FieldMode::Boid(0), FieldMode::Boid(3), FieldMode::Flock] {
                    compare(&gpu, &scenario, 0.0, mode);
                    compare(&gpu, &scenario, 20.0, mode);
                }
            }
        }
    }

    #[test]
    fn gpu_field_equals_cpu_field_from_the_storage_arrays_too() {
        for (backend, gpu) in gpus() {
            eprintln!("backend {backend}");
            let scenario = builtin("arrowhead-log");
            for mode in [FieldMode::Boid(0), FieldMode::Flock] {
                compare_with(&gpu, &scenario, 20.0, mode, false);
            }
        }
    }

    /// A thousand boids (the most a scenario may hold) fit the uniform copies.
    #[test]
    fn gpu_field_equals_cpu_field_for_a_thousand_boids_from_the_uniform_copies() {
        for (backend, gpu) in gpus() {
            eprintln!("backend {backend}");
            let scenario = builtin("swarm-1000");
            assert_eq!(scenario.model.boid_count, 1000);
            compare(&gpu, &scenario, 0.0, FieldMode::Boid(0));
        }
    }

    #[test]
    fn gpu_field_equals_cpu_field_with_per_pair_gains() {
        let gpus = gpus();
        let mut scenario = builtin("arrowhead").scenario;
        let n = scenario.boid_count();
        scenario.params.gains.alpha =
            PerPair::Each((0..n).map(|i| vec![0.3 + 0.05 * i as f64, 0.9]).collect());
        scenario.params.gains.beta = PerPair::Each(
            (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| 0.005 + 0.001 * ((i * 7 + j) % 5) as f64)
                        .collect()
                })
                .collect(),
        );
        let scenario = scenario.validate().unwrap();
        for (backend, gpu) in &gpus {
            eprintln!("backend {backend}");
            for mode in [FieldMode::Boid(0), FieldMode::Boid(6), FieldMode::Flock] {
                compare(gpu, &scenario, 15.0, mode);
            }
        }
    }

    /// Table 1 with two walls (one across the flock's way, one crossing the
    /// view diagonally, its end caps in the picture), uniform and per-pair wall gains.
    #[test]
    fn gpu_field_equals_cpu_field_with_walls() {
        use crate::sim::params::Wall;
        let gpus = gpus();
        let mut scenario = builtin("arrowhead").scenario;
        let n = scenario.boid_count();
        scenario.params.walls = vec![
            Wall::fixed([30.0, 26.0], [40.0, 26.0], 0.25),
            Wall::fixed([14.0, 10.0], [20.0, 16.0], 0.5),
        ];
        let uniform = scenario.validate().unwrap();
        scenario.params.gains.alpha_wall =
            PerPair::Each((0..n).map(|i| vec![0.02 + 0.01 * i as f64, 0.08]).collect());
        let per_pair = scenario.validate().unwrap();
        for (backend, gpu) in &gpus {
            eprintln!("backend {backend}");
            for scenario in [&uniform, &per_pair] {
                for mode in [FieldMode::Boid(0), FieldMode::Boid(6), FieldMode::Flock] {
                    compare(gpu, scenario, 15.0, mode);
                }
            }
            compare_with(gpu, &uniform, 15.0, FieldMode::Flock, false);
        }
    }

    /// `crossing` (and a moving wall) at t = 20 and 30: the moving disk and
    /// wall where they are then, in the GPU field as in the CPU's.
    #[test]
    fn gpu_field_equals_cpu_field_with_a_moving_obstacle() {
        use crate::sim::params::Wall;
        // And a wall sliding down across the view.
        let mut crossing = builtin("crossing").scenario;
        crossing.params.walls.push(Wall {
            velocity: Some([0.0, -0.5]),
            ..Wall::fixed([36.0, 40.0], [44.0, 42.0], 0.3)
        });
        let scenario = crossing.validate().unwrap();
        assert!(scenario.model.moving());
        for (backend, gpu) in gpus() {
            eprintln!("backend {backend}");
            for t in [20.0, 30.0] {
                for mode in [FieldMode::Boid(0), FieldMode::Flock] {
                    compare(&gpu, &scenario, t, mode);
                }
            }
        }
    }

    /// `lane-merge` at t = 15: two flocks (boid 8's ghost target around boid
    /// 6) among four walls, in the GPU field as in the CPU's.
    #[test]
    fn gpu_field_equals_cpu_field_with_several_flocks() {
        let scenario = builtin("lane-merge");
        assert_eq!(scenario.model.flock_count(), 2);
        for (backend, gpu) in gpus() {
            eprintln!("backend {backend}");
            for mode in [FieldMode::Boid(0), FieldMode::Boid(7), FieldMode::Flock] {
                compare(&gpu, &scenario, 15.0, mode);
            }
        }
    }
}
