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
/// the target is not tried again, and a rate seen is fitted.
pub const RETRY_AFTER_SECS: u64 = 30;

/// How long (in updates) a rate seen is fitted (it was seen under the load of
/// its moment).
pub const FIT_WINDOW_SECS: u64 = 5;

/// A field that takes less than this share of the rest of the frame is not
/// drawn coarser to go faster.
pub const MINOR_FIELD_SHARE: f64 = 0.1;

/// Two rates this close (a share of the larger) differ by the load's noise,
/// not by the field (one second's rate varies by about ±15 % here, with the
/// prediction thread's load).
pub const RATE_NOISE: f64 = 0.15;

/// The frame rate the heat-map scaler aims at.
pub const TARGET_FRAMES_PER_SEC: f64 = 30.0;

/// A finer divisor is taken where the fit predicts this much of the target.
pub const FINER_MARGIN: f64 = 32.0 / 30.0;

/// The window's choice of heat-map resolution: every second, from the frame
/// rate, aiming at [`TARGET_FRAMES_PER_SEC`]. Below it the field is drawn
/// coarser (see `coarser`: by the factor that rate asks for, √(target /
/// rate), as the field's cost goes with its pixels, or as far as the fitted
/// frame time below says helps). At or above it the field steps finer:
/// to the finest divisor where a frame time a + b / divisor² (the rest of the
/// frame, and the field's pixels), fitted to the rates seen lately at two
/// divisors, predicts [`FINER_MARGIN`] × the target or more, at most halving the
/// divisor in one second; with one rate alone it tries one step finer. A fit
/// that finds no cost for the field (a coarse field costs nothing next to the
/// panel on a CPU rasterizer, and the rates only vary with the load) predicts
/// the same rate finer, so a window running at the target never stays coarse.
/// A step finer that turns out below the target bars that divisor and
/// everything finer for [`RETRY_AFTER_SECS`] seconds of this view (size,
/// field), so the scale never flips between two divisors every second, and one
/// slow try does not bar a divisor for as long as the view lasts (slow seconds
/// on the way down bar nothing: they are the load, not the field); rates older
/// than [`FIT_WINDOW_SECS`] are not fitted.
/// A new view starts no finer than the term budget allows ([`budget_scale`]),
/// so that a thousand boids do not open at a frame every few seconds.
#[derive(Clone, Debug, Default)]
pub struct FieldScaler {
    scale: u32,
    /// The last frame rate seen at each scale (index scale − 1), and when, in
    /// updates (seconds) since the view began.
    seen: [Option<(f64, u64)>; MAX_FIELD_SCALE as usize],
    /// Updates since the view began.
    updates: u64,
    /// The divisor last stepped finer to (a try), until it has been measured.
    trying: Option<u32>,
    /// Until which update each divisor is barred (a try of it was slow).
    barred_until: [u64; MAX_FIELD_SCALE as usize],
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
        let floor = floor.clamp(1, MAX_FIELD_SCALE);
        let view = (size, field.to_owned());
        if self.view.as_ref() != Some(&view) {
            self.view = Some(view);
            self.seen = Default::default();
            self.barred_until = Default::default();
            self.trying = None;
            self.updates = 0;
            self.scale = self.scale().max(floor);
        }
        let scale = self.scale();
        self.updates += 1;
        self.seen[(scale - 1) as usize] = Some((frames_per_sec, self.updates));
        let slow = frames_per_sec < TARGET_FRAMES_PER_SEC;
        if self.trying.take() == Some(scale) && slow {
            self.barred_until[(scale - 1) as usize] = self.updates + RETRY_AFTER_SECS;
        }
        self.scale = if slow && scale < MAX_FIELD_SCALE {
            self.coarser(scale, frames_per_sec)
        } else if !slow && scale > 1 {
            let finer = self.finer(scale, frames_per_sec);
            self.trying = (finer < scale).then_some(finer);
            finer
        } else {
            scale
        };
        self.scale
    }

    /// Whether a try of `divisor` was slow lately.
    fn barred(&self, divisor: u32) -> bool {
        self.barred_until[(divisor - 1) as usize] > self.updates
    }

    /// The rate seen at `divisor` in the last [`FIT_WINDOW_SECS`] seconds.
    fn fresh(&self, divisor: u32) -> Option<f64> {
        let (rate, at) = (*self.seen.get(divisor.checked_sub(1)? as usize)?)?;
        (self.updates - at < FIT_WINDOW_SECS && rate > 0.0).then_some(rate)
    }

    /// The divisor to fall back to from `scale`, running below the target at
    /// `rate`: by the factor the rate asks for while the field's share of the
    /// frame is not known; where the fit knows it, to the divisor that reaches
    /// the target, or (where the rest of the frame alone misses it) that makes
    /// the field a tenth of the rest, and not at all where the field is less
    /// than that already or the last finer field was as fast (a coarser field
    /// would not be faster, only blockier).
    fn coarser(&self, scale: u32, rate: f64) -> u32 {
        // The finer field drawn last (in the last RETRY_AFTER_SECS) was as
        // fast: the field is not what is slow.
        let last_finer = self.seen[..(scale - 1) as usize]
            .iter()
            .flatten()
            .max_by_key(|(_, at)| *at)
            .filter(|(_, at)| self.updates - at < RETRY_AFTER_SECS);
        if last_finer.is_some_and(|(finer_rate, _)| *finer_rate >= rate * (1.0 - RATE_NOISE)) {
            return scale;
        }
        let frame = 1.0 / TARGET_FRAMES_PER_SEC;
        let wanted = match self.fit(scale, rate) {
            None => f64::from(scale) * (TARGET_FRAMES_PER_SEC / rate.max(0.01)).sqrt(),
            Some((rest, field)) => {
                let share = field / f64::from(scale * scale);
                if share < MINOR_FIELD_SHARE * rest {
                    return scale;
                }
                let allowed = if rest < frame * (1.0 - MINOR_FIELD_SHARE) {
                    frame - rest
                } else {
                    MINOR_FIELD_SHARE * rest
                };
                (field / allowed).sqrt()
            }
        };
        (wanted.ceil() as u32).clamp(scale + 1, MAX_FIELD_SCALE)
    }

    /// The divisor to try from `scale`, running at `rate` (see the type's docs).
    fn finer(&self, scale: u32, rate: f64) -> u32 {
        // Never past a divisor seen slow lately, nor below half the scale.
        let reachable = (scale.div_ceil(2)..scale)
            .rev()
            .take_while(|divisor| !self.barred(*divisor))
            .last();
        let Some(finest) = reachable else {
            return scale;
        };
        let Some((rest, field)) = self.fit(scale, rate) else {
            return scale - 1;
        };
        let predicted = |divisor: u32| 1.0 / (rest + field / f64::from(divisor * divisor));
        (finest..scale)
            .find(|divisor| predicted(*divisor) >= FINER_MARGIN * TARGET_FRAMES_PER_SEC)
            .unwrap_or(scale)
    }

    /// The frame time's rest and full-resolution field cost (s) fitted to the
    /// rate at `scale` and the newest fresh one at another divisor (seen under
    /// the load of the moment, as the one before a step); `None` with none. A
    /// fit that is not a cost (from noise, or a field too cheap to measure)
    /// is the nearest cost that is: no field cost, or no rest.
    fn fit(&self, scale: u32, rate: f64) -> Option<(f64, f64)> {
        let (other, other_rate) = (1..=MAX_FIELD_SCALE)
            .filter(|divisor| *divisor != scale)
            .filter_map(|divisor| Some((divisor, self.fresh(divisor)?)))
            .max_by_key(|(divisor, _)| self.seen[(*divisor - 1) as usize].map(|(_, at)| at))?;
        if (rate - other_rate).abs() < RATE_NOISE * rate.max(other_rate) {
            // Within a second's noise: no cost of the field that can be measured.
            return Some((1.0 / rate, 0.0));
        }
        let pixels = |divisor: u32| 1.0 / f64::from(divisor * divisor);
        let field = (1.0 / rate - 1.0 / other_rate) / (pixels(scale) - pixels(other));
        let rest = 1.0 / rate - field * pixels(scale);
        Some(if field <= 0.0 {
            (1.0 / rate, 0.0)
        } else if rest < 0.0 {
            (0.0, 1.0 / rate / pixels(scale))
        } else {
            (rest, field)
        })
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

    /// The window's rate in one second at `divisor` for a frame of `rest`
    /// seconds plus a full-resolution field of `field` seconds.
    fn rate_of(rest: f64, field: f64, divisor: u32) -> f64 {
        1.0 / (rest + field / f64::from(divisor * divisor))
    }

    #[test]
    fn bug_the_heat_map_stayed_coarse_at_forty_frames_a_second() {
        let (size, field) = ([1280, 800], Some("leader"));
        // A few slow seconds (the first frames, a prediction on the same cores)
        // drive the field to 1/16.
        let mut scaler = FieldScaler::default();
        for rate in [4.0, 6.0, 9.0, 12.0] {
            scaler.update(rate, size, field, 1);
        }
        assert!(scaler.scale() >= 8, "{scaler:?}");
        // Then the frame costs 25 ms whatever the field's divisor (the panel and
        // the rest of the frame dominate a coarse field): 40 frames/s.
        // Within the seconds the slow rates are fitted, it is finer than 1/4.
        let mut scales = Vec::new();
        for _ in 0..12 {
            scales.push(scaler.update(40.0, size, field, 1));
        }
        assert!(
            scales[FIT_WINDOW_SECS as usize + 2..]
                .iter()
                .all(|scale| *scale <= 4),
            "40 frames/s and the field still coarser than 1/4: {scales:?}"
        );
        assert_eq!(scaler.scale(), 1, "{scales:?}");
        // A field that does cost: 20 ms of the rest and 30 ms for every pixel
        // (20 frames/s at 1/1, 36 at 1/2). From 1/16 it settles at 1/2, trying
        // 1/1 at most once per RETRY_AFTER_SECS.
        let mut scaler = FieldScaler::default();
        for rate in [4.0, 6.0, 9.0, 12.0] {
            scaler.update(rate, size, field, 1);
        }
        let mut scales = Vec::new();
        for _ in 0..120 {
            let rate = rate_of(0.020, 0.030, scaler.scale());
            scales.push(scaler.update(rate, size, field, 1));
        }
        assert!(scales[10..].iter().all(|scale| *scale <= 2), "{scales:?}");
        let at_one = scales[10..].iter().filter(|scale| **scale == 1).count();
        assert!(
            at_one <= 4,
            "{at_one} slow seconds at 1/1 in 110: {scales:?}"
        );
        // Below the target where the field is not the cost (24 frames/s at any
        // divisor: a hundred boids, the sim on the same cores), a coarser field
        // gains nothing, and it stays sharp: one step per RETRY_AFTER_SECS at most.
        let mut scaler = FieldScaler::default();
        let scales: Vec<u32> = (0..60)
            .map(|_| scaler.update(24.0, size, field, 5))
            .collect();
        assert!(scales.iter().all(|scale| *scale <= 7), "{scales:?}");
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
        // Slow: coarser by what the rate asks for (2 frames/s at 1/1 → 1/4), then
        // as far as the frame time fitted to the last two rates says it helps
        // (7 at 1/4 after 2 at 1/1 → 1/6 …), never coarser than 1/16; the field
        // off is always full resolution.
        let steps: Vec<u32> = [2.0, 7.0, 14.0, 24.0, 25.0]
            .iter()
            .map(|rate| scaler.update(*rate, size, Some("flock"), 1))
            .collect();
        assert_eq!(steps, [4, 6, 11, 16, 16]);
        assert_eq!(scaler.scale(), MAX_FIELD_SCALE);
        assert_eq!(scaler.update(2.0, size, None, 1), 1);
        // A new view starts at its budget's divisor (and at 40 frames/s, tries
        // one step finer a second later).
        assert_eq!(scaler.update(40.0, [1280, 800], Some("leader"), 7), 6);
        assert_eq!(Upsampler::low_size([1280, 801], 2), [640, 401]);
    }

    #[test]
    fn the_scale_steps_finer_on_a_prediction_and_once_a_slow_try_has_aged() {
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
        // 31 at 1/4 and 35 at 1/5 predict 24.9 at 1/3: it stays.
        assert_eq!(scaler.update(31.0, size, field, 3), 4);
        // 60 frames/s at 1/4 (a rise no field cost explains) tries 1/2, which
        // runs at 20 and is barred; back through 1/3 (25: the fit with 1/2 puts
        // the rest of the frame at 32 ms, so it goes to where the field is a
        // tenth of that, 1/5), then finer again at 55, down to 1/3 and no
        // further until the bar on 1/2 ends.
        assert_eq!(scaler.update(60.0, size, field, 3), 2);
        assert_eq!(scaler.update(20.0, size, field, 3), 3);
        assert_eq!(scaler.update(25.0, size, field, 3), 5);
        let barred_until = scaler.barred_until[1];
        let mut scales = Vec::new();
        while scaler.updates + 1 < barred_until {
            scales.push(scaler.update(55.0, size, field, 3));
        }
        assert_eq!(scales[..3], [4, 3, 3], "{scales:?}");
        assert!(scales.iter().all(|scale| *scale >= 3), "{scales:?}");
        assert_eq!(scaler.update(55.0, size, field, 3), 2);
        // 26 at 1/3 and 33 at 1/5 predict 30.4 at 1/4: not enough, it stays.
        // (29 and 33 would differ by the load's noise only: no cost, finer.)
        let mut scaler = at_five_after_three(26.0);
        assert_eq!(scaler.update(33.0, size, field, 3), 5);
        // A coarser divisor measured slower than a finer one is no cost for the
        // field: the same rate is predicted finer, at most half the divisor.
        let mut scaler = at_five_after_three(36.0);
        assert_eq!(scaler.update(34.0, size, field, 3), 3);
        // One rate alone (a new view) tries one step finer.
        let mut scaler = FieldScaler::default();
        assert_eq!(scaler.update(40.0, size, field, 3), 2);
        assert_eq!(scaler.update(49.0, size, field, 3), 1);
    }
}
