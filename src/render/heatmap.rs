//! The heat map of the potential field: a full-screen triangle, no vertex
//! buffer; the fragment shader (shaders/heatmap.wgsl) evaluates the analytic
//! field per pixel from storage arrays of boids, gains and obstacles, so it is
//! sharp at any zoom. Its CPU twin is `sim::potential::field_at`.
//!
//! Cost: O(pixels × (n + m)) in both modes. The flock mode (a minimum over n
//! boids of O(n + m) sums) would be O(pixels × n (n + m)); with row-uniform
//! gains (every scenario here) the obstacle and boid sums are shared by all
//! boids, so it stays O(pixels × (n + m)).

use crate::render::extract::FrameData;
use crate::render::gpu::GrowingBuffer;
use crate::render::gpu_data::FieldParams;

/// The heat map's pipelines and buffers.
pub struct HeatmapRenderer {
    /// The boid and the flock pipelines, indexed by [`mode_index`].
    pipelines: [wgpu::RenderPipeline; 2],
    raw_pipelines: [Option<wgpu::RenderPipeline>; 2],
    mode: u32,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    module: wgpu::ShaderModule,
    uniforms: wgpu::Buffer,
    boids: GrowingBuffer,
    gains: GrowingBuffer,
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

/// Format of the raw-value target of [`HeatmapRenderer::paint_raw`].
pub const RAW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

impl HeatmapRenderer {
    /// Builds the pipeline for targets of `format`.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("heatmap/shader"),
            source: wgpu::ShaderSource::Wgsl(shader_source().into()),
        });
        let storage = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("heatmap/bind_group_layout"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                storage(1),
                storage(2),
                storage(3),
                storage(4),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("heatmap/pipeline_layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipelines = [
            Self::pipeline(
                device,
                &pipeline_layout,
                &module,
                format,
                "fs_boid",
                "heatmap/boid_pipeline",
            ),
            Self::pipeline(
                device,
                &pipeline_layout,
                &module,
                format,
                "fs_flock",
                "heatmap/flock_pipeline",
            ),
        ];
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("heatmap/uniforms"),
            size: std::mem::size_of::<FieldParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let storage_usage = wgpu::BufferUsages::STORAGE;
        let boids = GrowingBuffer::new(device, "heatmap/boids", storage_usage);
        let gains = GrowingBuffer::new(device, "heatmap/gains", storage_usage);
        let obstacles = GrowingBuffer::new(device, "heatmap/obstacles", storage_usage);
        let tables = GrowingBuffer::new(device, "heatmap/tables", storage_usage);
        let bind_group = Self::bind_group(
            device,
            &layout,
            &uniforms,
            [&boids, &gains, &obstacles, &tables],
        );
        Self {
            pipelines,
            raw_pipelines: [None, None],
            mode: 0,
            layout,
            pipeline_layout,
            module,
            uniforms,
            boids,
            gains,
            obstacles,
            tables,
            bind_group,
        }
    }

    fn pipeline(
        device: &wgpu::Device,
        layout: &wgpu::PipelineLayout,
        module: &wgpu::ShaderModule,
        format: wgpu::TextureFormat,
        fragment_entry: &str,
        label: &str,
    ) -> wgpu::RenderPipeline {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module,
                entry_point: Some("vs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module,
                entry_point: Some(fragment_entry),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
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

    fn bind_group(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        uniforms: &wgpu::Buffer,
        storage: [&GrowingBuffer; 4],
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

    /// Uploads the frame's field data.
    pub fn prepare(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: &FrameData) {
        self.mode = frame.field_params.counts[2];
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&frame.field_params));
        let mut grown = false;
        grown |= self
            .boids
            .write(device, queue, bytemuck::cast_slice(&frame.field_boids));
        grown |= self
            .gains
            .write(device, queue, bytemuck::cast_slice(&frame.field_gains));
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
                [&self.boids, &self.gains, &self.obstacles, &self.tables],
            );
        }
    }

    /// Draws the heat map (after [`Self::prepare`]); nothing when the mode is off.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        let Some(index) = mode_index(self.mode) else {
            return;
        };
        pass.set_pipeline(&self.pipelines[index]);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }

    /// Draws the raw field value into a [`RAW_FORMAT`] target (−1 outside the domain).
    pub fn paint_raw(&mut self, device: &wgpu::Device, pass: &mut wgpu::RenderPass<'_>) {
        let Some(index) = mode_index(self.mode) else {
            return;
        };
        let (entry, label) = [
            ("fs_raw_boid", "heatmap/raw_boid_pipeline"),
            ("fs_raw_flock", "heatmap/raw_flock_pipeline"),
        ][index];
        let pipeline = self.raw_pipelines[index].get_or_insert_with(|| {
            Self::pipeline(
                device,
                &self.pipeline_layout,
                &self.module,
                RAW_FORMAT,
                entry,
                label,
            )
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.draw(0..3, 0..1);
    }
}

/// The pipeline of a mode (`FieldParams::counts[2]`): 1 boid, 2 flock, else off.
fn mode_index(mode: u32) -> Option<usize> {
    match mode {
        1 => Some(0),
        2 => Some(1),
        _ => None,
    }
}
