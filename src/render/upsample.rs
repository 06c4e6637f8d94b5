//! The heat map at a lower resolution: the window's fallback when it draws
//! fewer than 30 frames/s (headless frames always evaluate every pixel).
//!
//! How it works: the heat map is drawn into a texture 1/s of the target's
//! width and height (its `viewport_px` set to the target's size over s, so
//! the same world lands on it), and a full-screen triangle stretches that
//! texture over the target with bilinear filtering before the shapes, which
//! stay at full resolution. The field costs 1/s² as much.

use bytemuck::{Pod, Zeroable};

use crate::render::gpu::{buffer_entry, fullscreen_vertex, texture_entry};

/// `UpsampleParams` of shaders/upsample.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
struct UpsampleParams {
    uv_from_pixel: [f32; 2],
    padding: [f32; 2],
}

/// The low-resolution target and the pipeline that stretches it.
pub struct Upsampler {
    format: wgpu::TextureFormat,
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    uniforms: wgpu::Buffer,
    /// The texture, its view, its size and the bind group that reads it.
    target: Option<(wgpu::Texture, wgpu::TextureView, [u32; 2], wgpu::BindGroup)>,
}

impl Upsampler {
    /// The pipeline for targets of `format`.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("upsample/shader"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/upsample.wgsl").into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("upsample/bind_group_layout"),
            entries: &[
                buffer_entry(
                    0,
                    wgpu::ShaderStages::FRAGMENT,
                    wgpu::BufferBindingType::Uniform,
                ),
                texture_entry(1, true),
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("upsample/pipeline_layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("upsample/pipeline"),
            layout: Some(&pipeline_layout),
            vertex: fullscreen_vertex(&module),
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("upsample/sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            ..Default::default()
        });
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("upsample/uniforms"),
            size: std::mem::size_of::<UpsampleParams>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self {
            format,
            pipeline,
            layout,
            sampler,
            uniforms,
            target: None,
        }
    }

    /// The texture size for a `size` target at 1/`scale`.
    pub fn low_size(size: [u32; 2], scale: u32) -> [u32; 2] {
        let scale = scale.max(1);
        [
            size[0].div_ceil(scale).max(1),
            size[1].div_ceil(scale).max(1),
        ]
    }

    /// Whether the texture for a `size` target at 1/`scale` exists already (so
    /// what was drawn into it last is still there).
    pub fn has_target(&self, size: [u32; 2], scale: u32) -> bool {
        let low = Self::low_size(size, scale);
        self.target
            .as_ref()
            .is_some_and(|(_, _, have, _)| *have == low)
    }

    /// The low-resolution view for a `size` target at 1/`scale` (made or
    /// remade when the size changes), with the UV mapping uploaded.
    pub fn target(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        size: [u32; 2],
        scale: u32,
    ) -> Option<&wgpu::TextureView> {
        let low = Self::low_size(size, scale);
        if self
            .target
            .as_ref()
            .is_none_or(|(_, _, have, _)| *have != low)
        {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("upsample/field"),
                size: wgpu::Extent3d {
                    width: low[0],
                    height: low[1],
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: self.format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            });
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("upsample/bind_group"),
                layout: &self.layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: self.uniforms.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(&view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::Sampler(&self.sampler),
                    },
                ],
            });
            self.target = Some((texture, view, low, bind_group));
        }
        let scale = scale.max(1) as f32;
        let params = UpsampleParams {
            uv_from_pixel: [1.0 / (scale * low[0] as f32), 1.0 / (scale * low[1] as f32)],
            padding: [0.0; 2],
        };
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&params));
        self.target.as_ref().map(|(_, view, _, _)| view)
    }

    /// Stretches the low-resolution field over the pass's target.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        if let Some((_, _, _, bind_group)) = &self.target {
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}

/// The coarsest heat map drawn (1/16 of the width and height).
pub const MAX_FIELD_SCALE: u32 = 16;

/// Field terms a frame's heat map may sum before it is drawn coarser: each
/// pixel sums one term per boid, disk and wall (four per boid for the flock's
/// field, which measured 3.5× the leader's at n = 1000). The budget keeps the
/// paper's scenarios at every pixel up to 1920×1080; at n = 1000 a term costs
/// ≈ 7.9 ns on lavapipe on 2 cores (`render swarm-1000` at 1280×720 summed
/// 9.2e8 in 7.3 s), so the budget is ≈ 0.4 s of drawing there.
pub const FIELD_TERM_BUDGET: f64 = 5e7;

/// The divisor that keeps a `size` heat map of `terms_per_pixel` within
/// [`FIELD_TERM_BUDGET`]: 1 for the paper's ten boids up to 1920×1080, 2 for
/// a hundred at 1280×720, 5 for a thousand (9 for their flock field).
pub fn budget_scale(size: [u32; 2], terms_per_pixel: usize) -> u32 {
    let cost = f64::from(size[0]) * f64::from(size[1]) * terms_per_pixel as f64;
    ((cost / FIELD_TERM_BUDGET).sqrt().ceil() as u32).clamp(1, MAX_FIELD_SCALE)
}

/// How finely the heat map is drawn: [`budget_scale`]'s choice, or a divisor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FieldScale {
    /// Within the term budget (see [`budget_scale`]).
    #[default]
    Auto,
    /// 1/N of the width and height (1: every pixel).
    Divisor(u32),
}

impl FieldScale {
    /// The divisor for a `size` heat map of `terms_per_pixel`.
    pub fn resolve(self, size: [u32; 2], terms_per_pixel: usize) -> u32 {
        match self {
            Self::Auto => budget_scale(size, terms_per_pixel),
            Self::Divisor(divisor) => divisor.clamp(1, MAX_FIELD_SCALE),
        }
    }
}

impl std::fmt::Display for FieldScale {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Auto => f.write_str("auto"),
            Self::Divisor(divisor) => write!(f, "{divisor}"),
        }
    }
}

impl std::str::FromStr for FieldScale {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        if text == "auto" {
            return Ok(Self::Auto);
        }
        match text.parse::<u32>() {
            Ok(divisor) if (1..=MAX_FIELD_SCALE).contains(&divisor) => Ok(Self::Divisor(divisor)),
            _ => Err(format!(
                "`{text}`: use auto, or a divisor 1..={MAX_FIELD_SCALE} (1: every pixel)"
            )),
        }
    }
}

/// How long (in the scaler's one-second updates) a divisor measured below
/// 30 frames/s is not tried again.
pub const RETRY_AFTER_SECS: u64 = 30;

/// The window's choice of heat-map resolution: every second, from the frame
/// rate. Below 30 frames/s it draws the field coarser, by the factor that
/// rate asks for (√(30 / rate), as the field's cost goes with its pixels). It
/// tries one step finer again at 50 frames/s or more, or where the rates seen
/// at two other divisors fit a frame time a + b / divisor² that predicts 32
/// or more there (a step skipped on the way down), unless that step was
/// seen below 30 in the last [`RETRY_AFTER_SECS`] seconds of this view (size,
/// field), so it never flips between two scales every second, and one slow
/// second does not bar a divisor for as long as the view lasts. A new view starts no finer
/// than the term budget allows ([`budget_scale`]), so that a thousand boids
/// do not open at a frame every few seconds. (A rule that stopped when a
/// step gained little misjudged on this 2-core machine, where one second's
/// rate varies by ±15 % with the prediction thread's load.)
#[derive(Clone, Debug, Default)]
pub struct FieldScaler {
    scale: u32,
    /// The last frame rate seen at each scale (index scale − 1), and when, in
    /// updates (seconds) since the view began.
    seen: [Option<(f64, u64)>; MAX_FIELD_SCALE as usize],
    /// Updates since the view began.
    updates: u64,
    /// What the rates were measured for (the target size and the field).
    view: Option<([u32; 2], String)>,
}

impl FieldScaler {
    /// The current divisor (1: every pixel).
    pub fn scale(&self) -> u32 {
        self.scale.max(1)
    }

    /// Takes one second's frame rate for a `size` target showing `field`
    /// (any label of the field mode; `None` when the heat map is off) whose
    /// budget divisor is `floor`, and returns the divisor for the next second.
    pub fn update(
        &mut self,
        frames_per_sec: f64,
        size: [u32; 2],
        field: Option<&str>,
        floor: u32,
    ) -> u32 {
        let Some(field) = field else {
            self.scale = 1;
            return 1;
        };
        let view = (size, field.to_owned());
        if self.view.as_ref() != Some(&view) {
            self.view = Some(view);
            self.seen = Default::default();
            self.updates = 0;
            self.scale = self.scale().max(floor.clamp(1, MAX_FIELD_SCALE));
        }
        let scale = self.scale();
        self.updates += 1;
        self.seen[(scale - 1) as usize] = Some((frames_per_sec, self.updates));
        let finer_was_slow = scale > 1
            && self.seen[(scale - 2) as usize]
                .is_some_and(|(rate, at)| rate < 30.0 && self.updates - at < RETRY_AFTER_SECS);
        self.scale = if frames_per_sec < 30.0 && scale < MAX_FIELD_SCALE {
            let wanted = f64::from(scale) * (30.0 / frames_per_sec.max(0.01)).sqrt();
            (wanted.ceil() as u32).clamp(scale + 1, MAX_FIELD_SCALE)
        } else if scale > 1
            && !finer_was_slow
            && (frames_per_sec >= 50.0
                || self
                    .predicted_rate(scale - 1)
                    .is_some_and(|rate| rate >= 32.0))
        {
            scale - 1
        } else {
            scale
        };
        self.scale
    }

    /// The frame rate at divisor `scale` that the two rates last seen at the
    /// nearest other divisors predict, from a frame time a + b / divisor² (the
    /// rest of the frame, and the field's pixels); `None` with fewer than two
    /// rates seen or a fit that is not a cost (a or b negative, from noise).
    fn predicted_rate(&self, scale: u32) -> Option<f64> {
        let mut seen = self
            .seen
            .iter()
            .enumerate()
            .filter_map(|(index, seen)| Some((index as u32 + 1, (*seen)?.0)))
            .filter(|(divisor, rate)| *divisor != scale && *rate > 0.0)
            .collect::<Vec<_>>();
        seen.sort_by_key(|(divisor, _)| divisor.abs_diff(scale));
        let [(s1, r1), (s2, r2)] = [*seen.first()?, *seen.get(1)?];
        let pixels = |divisor: u32| 1.0 / f64::from(divisor * divisor);
        let field = (1.0 / r1 - 1.0 / r2) / (pixels(s1) - pixels(s2));
        let rest = 1.0 / r1 - field * pixels(s1);
        (field > 0.0 && rest >= 0.0).then(|| 1.0 / (rest + field * pixels(scale)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_budget_keeps_the_paper_at_every_pixel_and_draws_a_thousand_boids_coarser() {
        // Ten boids and two disks: every pixel up to 1920×1080.
        assert_eq!(budget_scale([1920, 1080], 12), 1);
        assert_eq!(budget_scale([1280, 720], 102), 2);
        assert_eq!(budget_scale([1280, 720], 1002), 5);
        assert_eq!(budget_scale([1280, 720], 4 * 1002), 9);
        assert_eq!(FieldScale::Divisor(40).resolve([8, 8], 1), MAX_FIELD_SCALE);
        assert_eq!("auto".parse::<FieldScale>(), Ok(FieldScale::Auto));
        assert_eq!("4".parse::<FieldScale>(), Ok(FieldScale::Divisor(4)));
        let error = "0".parse::<FieldScale>().unwrap_err();
        assert!(error.contains("auto, or a divisor 1..=16"), "{error}");
    }

    #[test]
    fn the_scale_falls_back_when_slow_and_does_not_flip() {
        let mut scaler = FieldScaler::default();
        let size = [1280, 800];
        assert_eq!(scaler.scale(), 1);
        // 9 frames/s at full resolution: one step coarser each second.
        assert_eq!(scaler.update(9.0, size, Some("leader"), 1), 2);
        assert_eq!(scaler.update(28.0, size, Some("leader"), 1), 3);
        // Fast enough at 1/3: 1/2 was seen at 28, so it stays.
        assert_eq!(scaler.update(60.0, size, Some("leader"), 1), 3);
        assert_eq!(scaler.update(60.0, size, Some("leader"), 1), 3);
        // A new view forgets what was seen: it tries finer again.
        assert_eq!(scaler.update(60.0, size, Some("flock"), 1), 2);
        assert_eq!(scaler.update(55.0, size, Some("flock"), 1), 1);
        assert_eq!(scaler.update(59.0, size, Some("flock"), 1), 1);
        // Slow: coarser by what the rate asks for (2 frames/s at 1/1 → 1/4,
        // 7 at 1/4 → 1/9 …), never coarser than 1/16; the field off is always
        // full resolution.
        let steps: Vec<u32> = [2.0, 7.0, 14.0, 24.0, 25.0]
            .iter()
            .map(|rate| scaler.update(*rate, size, Some("flock"), 1))
            .collect();
        assert_eq!(steps, [4, 9, 14, 16, 16]);
        assert_eq!(scaler.scale(), MAX_FIELD_SCALE);
        assert_eq!(scaler.update(2.0, size, None, 1), 1);
        // A new view starts at its budget's divisor.
        assert_eq!(scaler.update(40.0, [1280, 800], Some("leader"), 7), 7);
        assert_eq!(Upsampler::low_size([1280, 801], 2), [640, 401]);
    }

    #[test]
    fn the_scale_steps_finer_on_a_prediction_and_once_a_slow_second_has_aged() {
        let (size, field) = ([1280, 800], Some("leader"));
        let at_five_after_three = |rate_at_three: f64| FieldScaler {
            scale: 5,
            seen: std::array::from_fn(|index| (index == 2).then_some((rate_at_three, 0))),
            view: Some((size, "leader".to_owned())),
            ..FieldScaler::default()
        };
        // 28 frames/s at 1/3 and 35 at 1/5 fit a frame of 24.6 ms + 0.100 s / divisor²:
        // 32.4 at the skipped 1/4, so it is tried; kept at 31, and 1/3 (seen at 28) is
        // not tried again.
        let mut scaler = at_five_after_three(28.0);
        assert_eq!(scaler.update(35.0, size, field, 3), 4);
        assert_eq!(scaler.update(31.0, size, field, 3), 4);
        assert_eq!(scaler.update(45.0, size, field, 3), 4);
        // One slow second bars its divisor for RETRY_AFTER_SECS seconds only:
        // 28 at 1/3, then 55 at 1/4 tries 1/3 again 30 s later.
        let mut scaler = FieldScaler::default();
        assert_eq!(scaler.update(28.0, size, field, 3), 4);
        for _ in 1..RETRY_AFTER_SECS {
            assert_eq!(scaler.update(55.0, size, field, 3), 4);
        }
        assert_eq!(scaler.update(55.0, size, field, 3), 3);
        // 29 at 1/3 and 33 at 1/5 predict 31.6 at 1/4: not enough, it stays.
        let mut scaler = at_five_after_three(29.0);
        assert_eq!(scaler.update(33.0, size, field, 3), 5);
        // A coarser divisor measured slower than a finer one is noise, not a cost:
        // no prediction, and below 50 frames/s it stays.
        let mut scaler = at_five_after_three(36.0);
        assert_eq!(scaler.update(34.0, size, field, 3), 5);
        // One rate alone (a new view) predicts nothing below 50 frames/s.
        let mut scaler = FieldScaler::default();
        assert_eq!(scaler.update(40.0, size, field, 3), 3);
        assert_eq!(scaler.update(49.0, size, field, 3), 3);
    }
}
