//! Instanced shapes (rectangles, disks, rings, glyphs, the colour bar): one
//! static six-vertex quad generated in the vertex shader, and an instance
//! buffer (`step_mode: Instance`), drawn with one `draw(0..6, 0..count)`.

use crate::render::FrameData;
use crate::render::gpu::{GrowingBuffer, buffer_entry, texture_entry};
use crate::render::gpu_data::{SHAPE_INSTANCE_ATTRIBUTES, ShapeGlobals, ShapeInstance};
use crate::render::text::{ATLAS_SIZE, TextAtlas};

/// The shape pipeline and its buffers.
pub struct ShapeRenderer {
    pipeline: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    instances: GrowingBuffer,
    instance_count: u32,
    atlas: TextAtlas,
    atlas_texture: wgpu::Texture,
    /// The frame's shapes and its text's glyph quads (reused).
    scratch: Vec<ShapeInstance>,
}

/// The shader source: the colormap helpers, then the shapes.
pub fn shader_source() -> String {
    format!(
        "{}\n{}",
        include_str!("../../shaders/colormap.wgsl"),
        include_str!("../../shaders/shapes.wgsl")
    )
}

/// Vertex attributes of [`ShapeInstance`], without their names.
const ATTRIBUTES: [wgpu::VertexAttribute; SHAPE_INSTANCE_ATTRIBUTES.len()] = {
    let mut attributes = [wgpu::VertexAttribute {
        format: wgpu::VertexFormat::Float32,
        offset: 0,
        shader_location: 0,
    }; SHAPE_INSTANCE_ATTRIBUTES.len()];
    let mut index = 0;
    while index < attributes.len() {
        attributes[index] = SHAPE_INSTANCE_ATTRIBUTES[index].1;
        index += 1;
    }
    attributes
};

impl ShapeRenderer {
    /// Builds the pipeline for targets of `format`, alpha-blended.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shapes/shader"),
            source: wgpu::ShaderSource::Wgsl(shader_source().into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shapes/bind_group_layout"),
            entries: &[
                buffer_entry(
                    0,
                    wgpu::ShaderStages::VERTEX_FRAGMENT,
                    wgpu::BufferBindingType::Uniform,
                ),
                texture_entry(1, false),
            ],
        });
        let pipeline = shapes_pipeline(device, &module, &layout, format);
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shapes/globals"),
            size: std::mem::size_of::<ShapeGlobals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let atlas_texture = atlas_texture(device);
        let atlas_view = atlas_texture.create_view(&wgpu::TextureViewDescriptor::default());
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shapes/bind_group"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: globals.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&atlas_view),
                },
            ],
        });
        Self {
            pipeline,
            globals,
            bind_group,
            instances: GrowingBuffer::new(device, "shapes/instances", wgpu::BufferUsages::VERTEX),
            instance_count: 0,
            atlas: TextAtlas::new(),
            atlas_texture,
            scratch: Vec::new(),
        }
    }

    /// Uploads the frame's shapes, lays out its text (glyph quads drawn
    /// last) and uploads the atlas if new glyphs went into it.
    pub fn prepare(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: &FrameData) {
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&frame.shape_globals));
        self.scratch.clear();
        self.scratch.extend_from_slice(&frame.shapes);
        self.atlas.layout_all(&frame.texts, &mut self.scratch);
        if let Some(texels) = self.atlas.take_changed() {
            queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &self.atlas_texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                texels,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(ATLAS_SIZE),
                    rows_per_image: Some(ATLAS_SIZE),
                },
                wgpu::Extent3d {
                    width: ATLAS_SIZE,
                    height: ATLAS_SIZE,
                    depth_or_array_layers: 1,
                },
            );
        }
        self.instances
            .write(device, queue, bytemuck::cast_slice(&self.scratch));
        self.instance_count = self.scratch.len() as u32;
    }

    /// Draws the shapes (after [`Self::prepare`]).
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        if self.instance_count == 0 {
            return;
        }
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, self.instances.buffer().slice(..));
        pass.draw(0..6, 0..self.instance_count);
    }
}

/// The shapes' pipeline: one instance per shape, alpha-blended over the target.
fn shapes_pipeline(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
    layout: &wgpu::BindGroupLayout,
    format: wgpu::TextureFormat,
) -> wgpu::RenderPipeline {
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("shapes/pipeline_layout"),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("shapes/pipeline"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<ShapeInstance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &ATTRIBUTES,
            })],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("fs_main"),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format,
                blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The glyph atlas: one byte of coverage per texel.
fn atlas_texture(device: &wgpu::Device) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("shapes/text_atlas"),
        size: wgpu::Extent3d {
            width: ATLAS_SIZE,
            height: ATLAS_SIZE,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::R8Unorm,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}
