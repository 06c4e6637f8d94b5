//! `SimSnapshot` → [`FrameData`]: the only place where simulation data (f64,
//! nalgebra-free plain structs) turns into GPU data (f32, glam, bytemuck).
//!
//! How it works: the heat map gets the boids, their (ghost) targets, the
//! obstacles and the per-boid gains as storage arrays; everything else is a
//! list of instanced shapes in world or pixel space, drawn in order: obstacle
//! disks and rings, the target, trails, ghost-target lines, protective
//! circles, bodies with a front mark, then the colour bar.

use std::collections::VecDeque;

use glam::Vec2;

use crate::render::camera::{Camera, ScreenRect};
use crate::render::colormap::{Colormap, linear_rgba};
use crate::render::font;
use crate::render::gpu_data::{
    AttractionCode, FieldBoid, FieldObstacle, FieldParams, FieldPipelineKey, FieldShader,
    ShapeGlobals, ShapeInstance, ShapeKind, Space, UNIFORM_BOIDS_MAX, UNIFORM_OBSTACLES_MAX,
};
use crate::render::text::{self, Align, TextRun};
use crate::runner::{Prediction, SimSnapshot};
use crate::sim::model::{BetaTable, Motion};
use crate::sim::potential::{field_at, flock_field_at};
use crate::sim::state::BOID_DIM;
use crate::sim::{Attraction, Model};

/// What the heat map shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FieldMode {
    /// No heat map.
    Off,
    /// The field felt by one boid (0-based; 0, the leader, is the default).
    Boid(usize),
    /// The minimum over the flock (every valley, like the paper's Fig. 3).
    Flock,
}

/// How a frame is drawn (the UI's View section edits these).
#[derive(Clone, Debug, PartialEq)]
pub struct ViewSettings {
    /// Heat-map mode.
    pub field: FieldMode,
    /// log10 of the colour range's ends; `None`: chosen from the first frame.
    pub field_log10_range: Option<[f32; 2]>,
    /// Iso-contour lines.
    pub contours: bool,
    /// Contour lines per decade.
    pub contours_per_decade: f32,
    /// Past positions.
    pub trails: bool,
    /// The protective circles r_v.
    pub protective_circles: bool,
    /// Ghost targets and the lines to them.
    pub ghost_targets: bool,
    /// The colour bar with its scale.
    pub colorbar: bool,
    /// The boid drawn highlighted (0-based), if any.
    pub highlighted: Option<usize>,
    /// The predicted paths and their markers (and the pinned run's).
    pub predicted_paths: bool,
    /// The heat map's colour map (the paper style uses light greys instead).
    pub colormap: Colormap,
    /// Dark (the window's) or paper (white, dark lines, for figures).
    pub style: Style,
    /// Outside the domain of L as saturated stripes instead of a faint tint.
    pub hatch_outside: bool,
    /// Each boid's number next to it.
    pub labels: bool,
    /// The simulated time at the top left (headless frames and videos).
    pub timestamp: bool,
    /// Added to the time shown (a recording starts its run at 0 from a later state).
    pub timestamp_offset_secs: f64,
    /// A legend at the bottom left.
    pub legend: bool,
    /// The part of the target left visible by the window's panels (pixels):
    /// the colour bar and the legend are laid out inside it. `None`: the
    /// whole target (headless frames and videos).
    pub chrome_area: Option<ScreenRect>,
}

/// The look of a frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Style {
    /// Dark background, the colour map at full strength (the window's).
    #[default]
    Dark,
    /// White background, light-grey field, dark lines: like the paper's Figs. 4 and 6.
    Paper,
}

impl Style {
    /// The name in the CLI and the panel.
    pub fn name(self) -> &'static str {
        match self {
            Self::Dark => "dark",
            Self::Paper => "paper",
        }
    }

    /// Parses `dark` or `paper`.
    pub fn parse(text: &str) -> Result<Self, String> {
        [Self::Dark, Self::Paper]
            .into_iter()
            .find(|style| style.name() == text)
            .ok_or_else(|| format!("unknown style `{text}`: use dark or paper"))
    }

    /// The colour the frame is cleared to (linear).
    pub fn background(self) -> [f64; 4] {
        match self {
            // sRGB (0.06, 0.065, 0.08).
            Self::Dark => [0.004_9, 0.005_4, 0.007_1, 1.0],
            Self::Paper => [1.0, 1.0, 1.0, 1.0],
        }
    }
}

impl ViewSettings {
    /// The colour map the heat map uses (the paper style's own greys).
    pub fn effective_colormap(&self) -> Colormap {
        match self.style {
            Style::Dark => self.colormap,
            Style::Paper => Colormap::Paper,
        }
    }
}

impl Default for ViewSettings {
    fn default() -> Self {
        Self {
            field: FieldMode::Boid(0),
            field_log10_range: None,
            contours: true,
            contours_per_decade: 4.0,
            trails: true,
            protective_circles: false,
            ghost_targets: true,
            colorbar: true,
            highlighted: None,
            predicted_paths: true,
            colormap: Colormap::Viridis,
            style: Style::Dark,
            hatch_outside: false,
            labels: false,
            timestamp: false,
            timestamp_offset_secs: 0.0,
            legend: false,
            chrome_area: None,
        }
    }
}

/// The runs drawn as paths over the scene: the prediction from the state
/// shown (B), the pinned run (A, dimmed).
#[derive(Clone, Copy, Debug, Default)]
pub struct PathOverlay<'a> {
    /// The newest prediction.
    pub prediction: Option<&'a Prediction>,
    /// The pinned run.
    pub pinned: Option<&'a Prediction>,
}

/// Colours of the overlay's markers (sRGB), also the panel's legend.
pub mod marker_colors {
    /// The predicted split.
    pub const SPLIT: [u8; 3] = [255, 80, 220];
    /// The predicted rejoin.
    pub const REJOIN: [u8; 3] = [90, 240, 120];
    /// The leader's predicted arrival.
    pub const ARRIVAL: [u8; 3] = [255, 225, 60];
    /// The tightest predicted approach to an obstacle.
    pub const OBSTACLE_APPROACH: [u8; 3] = [255, 60, 60];
    /// The tightest predicted approach of two boids.
    pub const BOID_APPROACH: [u8; 3] = [255, 150, 40];
    /// The pinned run's paths.
    pub const PINNED: [u8; 3] = [140, 170, 255];
}

/// Everything one frame uploads.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameData {
    /// Target size in pixels.
    pub viewport: [u32; 2],
    /// The heat map's pipeline constants; `None` when it is off.
    pub field_key: Option<FieldPipelineKey>,
    /// Heat-map uniforms.
    pub field_params: FieldParams,
    /// Heat-map boids with their per-boid gains.
    pub field_boids: Vec<FieldBoid>,
    /// Heat-map obstacles.
    pub field_obstacles: Vec<FieldObstacle>,
    /// The α_ik table (n × m) then the β_ij table (n × n), or one 0 when the
    /// per-boid gains say everything.
    pub gain_tables: Vec<f32>,
    /// Shape uniforms.
    pub shape_globals: ShapeGlobals,
    /// Shapes in draw order.
    pub shapes: Vec<ShapeInstance>,
    /// The colour the target is cleared to (linear RGBA).
    pub background: [f64; 4],
    /// Text, drawn over the shapes.
    pub texts: Vec<TextRun>,
    /// The heat map at 1/`field_scale` of the resolution (0 or 1: every
    /// pixel; the window raises it when its frame rate drops).
    pub field_scale: u32,
}

// ---------------------------------------------------------------------------

/// Past positions of every boid with their times, a bounded ring buffer
/// each. A scrub back shows the points up to the state's time; when the run
/// branches there, the points after it become the abandoned future, drawn
/// faintly until cleared.
#[derive(Clone, Debug, Default)]
pub struct Trails {
    capacity: usize,
    generation: u64,
    branch: u64,
    /// The time of the state shown (the trails end there).
    until_secs: f64,
    points: Vec<VecDeque<(f64, Vec2)>>,
    abandoned: Vec<Vec<Vec2>>,
}

/// The automatic colour range, following the field: it is chosen again
/// whenever what sets the field's scale changes (the model — attraction,
/// gains, formation, obstacles — the field mode, or a reset), from the 2nd
/// to the 98th percentile of a grid of samples rounded out to decades (so no
/// single pixel moves it), and the range drawn moves to it over a few frames
/// instead of jumping.
#[derive(Clone, Debug, Default)]
pub struct RangeFollower {
    /// What the target was chosen for: (mode, generation, model pointer).
    key: Option<(FieldMode, u64, usize)>,
    target: [f32; 2],
    shown: Option<[f32; 2]>,
}

/// The fraction of the way to the new range each frame covers.
const RANGE_EASING: f32 = 0.35;

impl RangeFollower {
    /// The range to draw this frame.
    pub fn update(
        &mut self,
        snapshot: &SimSnapshot,
        mode: FieldMode,
        camera: &Camera,
        aspect: f32,
    ) -> [f32; 2] {
        let model = snapshot
            .model
            .as_ref()
            .map_or(0, |model| std::sync::Arc::as_ptr(model) as usize);
        let key = (mode, snapshot.generation, model);
        if self.key != Some(key) {
            let reset = self.key.is_none_or(|(old_mode, generation, _)| {
                old_mode != mode || generation != snapshot.generation
            });
            self.key = Some(key);
            self.target = auto_field_range(snapshot, mode, camera, aspect);
            if reset {
                // A new mode or a restarted run: no easing from an unrelated range.
                self.shown = Some(self.target);
            }
        }
        let shown = self.shown.get_or_insert(self.target);
        for (value, target) in shown.iter_mut().zip(self.target) {
            let step = target - *value;
            *value = if step.abs() < 1e-3 {
                target
            } else {
                *value + RANGE_EASING * step
            };
        }
        *shown
    }

    /// The range it is moving to.
    pub fn target(&self) -> [f32; 2] {
        self.target
    }
}

/// Smallest move (world units) that adds a trail point.
const TRAIL_STEP: f32 = 0.1;

impl Trails {
    /// Trails keeping at most `capacity` points per boid.
    pub fn new(capacity: usize) -> Self {
        Self {
            capacity: capacity.max(2),
            ..Self::default()
        }
    }

    /// Adds the snapshot's positions (starting over after a reset or load;
    /// keeping what lies ahead of a scrubbed state; splitting it off as the
    /// abandoned future when the run branches).
    pub fn record(&mut self, snapshot: &SimSnapshot) {
        if snapshot.generation != self.generation || self.points.len() != snapshot.boids.len() {
            self.generation = snapshot.generation;
            self.branch = snapshot.branch;
            self.points = vec![VecDeque::with_capacity(self.capacity); snapshot.boids.len()];
            self.abandoned.clear();
        }
        let t = snapshot.sim_time_secs;
        if snapshot.branch != self.branch {
            self.branch = snapshot.branch;
            let cut = snapshot.branch_time_secs;
            self.abandoned = self
                .points
                .iter_mut()
                .map(|trail| {
                    let keep = trail.partition_point(|(time, _)| *time <= cut);
                    trail.drain(keep..).map(|(_, point)| point).collect()
                })
                .collect();
        }
        self.until_secs = t;
        for (trail, boid) in self.points.iter_mut().zip(&snapshot.boids) {
            let point = Vec2::new(boid.state.x as f32, boid.state.y as f32);
            if !point.is_finite() {
                continue;
            }
            let Some(&(last_time, last)) = trail.back() else {
                trail.push_back((t, point));
                continue;
            };
            if t > last_time && last.distance(point) >= TRAIL_STEP {
                if trail.len() == self.capacity {
                    trail.pop_front();
                }
                trail.push_back((t, point));
            }
        }
    }

    /// The points of boid `index` up to the state shown, oldest first.
    pub fn points(&self, index: usize) -> impl Iterator<Item = &Vec2> {
        let until = self.until_secs;
        self.points
            .get(index)
            .into_iter()
            .flatten()
            .take_while(move |(time, _)| *time <= until)
            .map(|(_, point)| point)
    }

    /// The points recorded past the state shown (a scrub back), oldest first.
    pub fn ahead(&self, index: usize) -> impl Iterator<Item = &Vec2> {
        let until = self.until_secs;
        self.points
            .get(index)
            .into_iter()
            .flatten()
            .skip_while(move |(time, _)| *time <= until)
            .map(|(_, point)| point)
    }

    /// The abandoned future of boid `index` (the run branched before it).
    pub fn abandoned(&self, index: usize) -> &[Vec2] {
        self.abandoned.get(index).map_or(&[], Vec::as_slice)
    }

    /// Whether an abandoned future is drawn.
    pub fn has_abandoned(&self) -> bool {
        self.abandoned.iter().any(|path| !path.is_empty())
    }

    /// Stops drawing the abandoned future.
    pub fn clear_abandoned(&mut self) {
        self.abandoned.clear();
    }
}

// ---------------------------------------------------------------------------

/// Where boid `index` (0-based) of a snapshot is, in render coordinates.
pub fn boid_position(snapshot: &SimSnapshot, index: usize) -> Option<Vec2> {
    let boid = snapshot.boids.get(index)?;
    Some(Vec2::new(boid.state.x as f32, boid.state.y as f32)).filter(|p| p.is_finite())
}

/// The state vector of a snapshot: its boids, then ψ and the clock where the model has them.
pub fn state_of(snapshot: &SimSnapshot) -> Vec<f64> {
    let mut state: Vec<f64> = snapshot
        .boids
        .iter()
        .flat_map(|boid| boid.state.to_array())
        .collect();
    state.extend_from_slice(&snapshot.extra_state);
    state
}

/// What the scene spans: initial boids, targets (with the final ghost
/// targets around the leader's target), obstacles with their rings.
pub fn scene_bounds(model: &Model, state: &[f64]) -> (Vec2, Vec2) {
    let mut min = Vec2::splat(f32::INFINITY);
    let mut max = Vec2::splat(f32::NEG_INFINITY);
    let mut add = |center: [f64; 2], radius: f64| {
        let c = Vec2::new(center[0] as f32, center[1] as f32);
        let r = radius as f32;
        if c.is_finite() && r.is_finite() {
            min = min.min(c - Vec2::splat(r));
            max = max.max(c + Vec2::splat(r));
        }
    };
    for block in state.chunks_exact(BOID_DIM) {
        add([block[0], block[1]], model.protective_radius);
    }
    for i in 0..model.boid_count {
        let [x, y, _] =
            model.turned_target_of(i, model.head_of(i).target, model.final_formation_angle());
        add([x, y], model.protective_radius.max(model.target_radius));
    }
    for (obstacle, ring) in model.obstacles.iter().zip(&model.obstacle_rings) {
        add([obstacle[0], obstacle[1]], *ring);
    }
    for (wall, ring) in model.walls.iter().zip(&model.wall_rings) {
        add([wall[0], wall[1]], *ring);
        add([wall[2], wall[3]], *ring);
    }
    if !min.is_finite() || !max.is_finite() {
        return (Vec2::splat(-1.0), Vec2::splat(1.0));
    }
    (min, max)
}

/// A colour range (log10) that spans the field over the view: the 2nd and
/// 98th percentiles of a coarse CPU sample of the same function the shader draws.
pub fn auto_field_range(
    snapshot: &SimSnapshot,
    mode: FieldMode,
    camera: &Camera,
    aspect: f32,
) -> [f32; 2] {
    let Some(model) = snapshot.model.as_deref() else {
        return [-1.0, 4.0];
    };
    let state = state_of(snapshot);
    let (scale, offset) = camera.world_from_ndc(aspect);
    let mut decades = Vec::new();
    const SAMPLES: usize = 48;
    for row in 0..SAMPLES {
        for column in 0..SAMPLES {
            let ndc = Vec2::new(
                (column as f32 + 0.5) / SAMPLES as f32 * 2.0 - 1.0,
                (row as f32 + 0.5) / SAMPLES as f32 * 2.0 - 1.0,
            );
            let world = ndc * scale + offset;
            let point = [f64::from(world.x), f64::from(world.y)];
            let value = match mode {
                FieldMode::Off => None,
                FieldMode::Boid(i) => field_at(
                    model,
                    &state,
                    i.min(model.boid_count.saturating_sub(1)),
                    point,
                ),
                FieldMode::Flock => flock_field_at(model, &state, point),
            };
            if let Some(value) = value.filter(|v| v.is_finite() && *v > 0.0) {
                decades.push(value.log10() as f32);
            }
        }
    }
    if decades.len() < 2 {
        return [-1.0, 4.0];
    }
    decades.sort_by(f32::total_cmp);
    let at = |fraction: f32| decades[((decades.len() - 1) as f32 * fraction) as usize];
    let (low, high) = (at(0.02).floor(), at(0.98).ceil());
    if high > low {
        [low, high]
    } else {
        [low, low + 1.0]
    }
}

/// Builds a frame from a snapshot.
pub fn extract(
    snapshot: &SimSnapshot,
    view: &ViewSettings,
    camera: &Camera,
    trails: &Trails,
    overlay: PathOverlay<'_>,
    viewport: [u32; 2],
    field_log10_range: [f32; 2],
) -> FrameData {
    let size = Vec2::new(viewport[0].max(1) as f32, viewport[1].max(1) as f32);
    let aspect = size.x / size.y;
    let (world_scale, world_offset) = camera.world_from_ndc(aspect);
    let (ndc_scale, ndc_offset) = camera.ndc_from_world(aspect);
    let pixel_in_world = 2.0 * camera.half_height / size.y;
    let mut frame = FrameData {
        viewport,
        shape_globals: ShapeGlobals {
            ndc_from_world_scale: ndc_scale.to_array(),
            ndc_from_world_offset: ndc_offset.to_array(),
            viewport_px: size.to_array(),
            padding: [0.0; 2],
        },
        background: view.style.background(),
        ..FrameData::default()
    };
    let Some(model) = snapshot.model.as_deref() else {
        return frame;
    };
    let n = snapshot.boids.len().min(model.boid_count);
    let m = model.obstacle_count();
    let v2 = |x: f64, y: f64| Vec2::new(x as f32, y as f32);

    // --- Heat map.
    let alpha_uniform_rows = (0..n).all(|i| {
        let row = &model.alpha[i * m..(i + 1) * m];
        row.iter().all(|a| *a == row[0])
    });
    let beta_uniform_rows = match &model.beta {
        BetaTable::Uniform(_) => true,
        BetaTable::Dense { .. } => (0..n).all(|i| {
            let first = model.beta.get(n, i, if i == 0 { 1 } else { 0 });
            (0..n)
                .filter(|&j| j != i)
                .all(|j| model.beta.get(n, i, j) == first)
        }),
    };
    let wall_count = model.wall_count();
    let alpha_wall_uniform_rows = (0..n).all(|i| {
        let row = &model.alpha_wall[i * wall_count..(i + 1) * wall_count];
        row.iter().all(|a| *a == row[0])
    });
    let factorised_gains = alpha_uniform_rows && beta_uniform_rows && alpha_wall_uniform_rows;
    let walls_at = if factorised_gains { 0 } else { n * m + n * n };
    let shader = match view.field {
        FieldMode::Off => None,
        FieldMode::Boid(i) => Some((FieldShader::Boid, i.min(n.saturating_sub(1)) as u32)),
        FieldMode::Flock => Some((FieldShader::Flock, 0)),
    };
    frame.field_key = shader
        .filter(|_| n > 0)
        .map(|(shader, selected_boid)| FieldPipelineKey {
            shader,
            boid_count: n as u32,
            obstacle_count: m as u32,
            wall_count: wall_count as u32,
            walls_at: walls_at as u32,
            attraction: match model.attraction {
                Attraction::Log => AttractionCode::Log,
                Attraction::Quadratic => AttractionCode::Quadratic,
            },
            contours: view.contours,
            factorised_gains,
            selected_boid,
            colormap: view.effective_colormap() as u32,
            hatch: view.hatch_outside,
            paper: view.style == Style::Paper,
            uniform_scene: n <= UNIFORM_BOIDS_MAX && m <= UNIFORM_OBSTACLES_MAX,
        });
    let [low, high] = field_log10_range;
    let high = if high > low { high } else { low + 1.0 };
    frame.field_params = FieldParams {
        world_from_ndc_scale: world_scale.to_array(),
        world_from_ndc_offset: world_offset.to_array(),
        viewport_px: size.to_array(),
        boid_ring2: (4.0 * model.protective_radius * model.protective_radius) as f32,
        contours_per_decade: view.contours_per_decade,
        log10_range: [low, high],
        padding: [0.0; 2],
    };
    let u1 = 0.5 * model.v_max * model.v_max;
    let u2 = 0.5 * model.omega_max * model.omega_max;
    for (i, boid) in snapshot.boids.iter().take(n).enumerate() {
        let [gamma1, gamma2] = model.gamma.get(i).copied().unwrap_or([0.0, 0.0]);
        frame.field_boids.push(FieldBoid {
            position: [boid.state.x as f32, boid.state.y as f32],
            target: [boid.target[0] as f32, boid.target[1] as f32],
            alpha: model.alpha.get(i * m).copied().unwrap_or(0.0) as f32,
            beta: model.beta.get(n, i, if i == 0 { 1 } else { 0 }) as f32,
            speed_terms: (gamma1 / u1 + gamma2 / u2) as f32,
            alpha_wall: model.alpha_wall.get(i * wall_count).copied().unwrap_or(0.0) as f32,
        });
    }
    // Moving obstacles where they are at the snapshot's time.
    let obstacles_now = model.obstacles_at(snapshot.sim_time_secs);
    for (obstacle, ring) in obstacles_now.iter().zip(&model.obstacle_rings) {
        frame.field_obstacles.push(FieldObstacle {
            center: [obstacle[0] as f32, obstacle[1] as f32],
            ring2: (ring * ring) as f32,
            padding: 0.0,
        });
    }
    // The tables only when some row is not uniform (the shader reads the per-boid gains otherwise).
    // Then the walls: (a_x, a_y, b_x, b_y, (h + r_v)²) each, and their gains unless factorised.
    if factorised_gains {
        frame.gain_tables.clear();
    } else {
        frame.gain_tables = model.alpha.iter().map(|&a| a as f32).collect();
        frame
            .gain_tables
            .extend((0..n * n).map(|index| model.beta.get(n, index / n, index % n) as f32));
    }
    let walls_now = model.walls_at(snapshot.sim_time_secs);
    for (wall, ring) in walls_now.iter().zip(&model.wall_rings) {
        frame
            .gain_tables
            .extend([wall[0], wall[1], wall[2], wall[3], ring * ring].map(|v| v as f32));
    }
    if !factorised_gains {
        frame
            .gain_tables
            .extend(model.alpha_wall.iter().map(|&a| a as f32));
    }
    if frame.gain_tables.is_empty() {
        // A storage binding is never empty.
        frame.gain_tables.push(0.0);
    }

    // --- Shapes.
    let line = 1.5 * pixel_in_world;
    let shapes = &mut frame.shapes;
    let world =
        |center: Vec2, half_size: Vec2, rotation: Vec2, color: [f32; 4], shape: ShapeKind| {
            ShapeInstance {
                center: center.to_array(),
                half_size: half_size.to_array(),
                rotation: rotation.to_array(),
                color,
                shape: shape as u32,
                space: Space::World as u32,
                glyph_bits: 0,
                ring_thickness: 0.0,
            }
        };
    let ring = |center: Vec2, radius: f32, thickness: f32, color: [f32; 4]| ShapeInstance {
        ring_thickness: thickness,
        ..world(center, Vec2::splat(radius), Vec2::X, color, ShapeKind::Ring)
    };

    let palette = Palette::of(view.style);
    moving_obstacle_paths(shapes, model, snapshot.sim_time_secs, line, &palette);
    for (obstacle, ring_radius) in obstacles_now.iter().zip(&model.obstacle_rings) {
        let center = v2(obstacle[0], obstacle[1]);
        shapes.push(world(
            center,
            Vec2::splat(obstacle[2] as f32),
            Vec2::X,
            linear_rgba(palette.obstacle_fill, 1.0),
            ShapeKind::Disk,
        ));
        shapes.push(ring(
            center,
            obstacle[2] as f32,
            line,
            linear_rgba(palette.ink, 1.0),
        ));
        // The avoidance ring ro_k + r_v: the domain's outline around the disk.
        shapes.push(ring(
            center,
            *ring_radius as f32,
            line,
            linear_rgba(palette.ink, 0.6),
        ));
    }
    for (wall, ring_radius) in walls_now.iter().zip(&model.wall_rings) {
        // A capsule: the segment thickened by h, its outline, and the avoidance ring h + r_v.
        let (a, b) = (v2(wall[0], wall[1]), v2(wall[2], wall[3]));
        let half_thickness = wall[4] as f32;
        let fill = linear_rgba(palette.obstacle_fill, 1.0);
        shapes.push(world_segment(a, b, 2.0 * half_thickness, fill));
        for end in [a, b] {
            shapes.push(world(
                end,
                Vec2::splat(half_thickness),
                Vec2::X,
                fill,
                ShapeKind::Disk,
            ));
        }
        capsule_outline(
            shapes,
            [a, b],
            half_thickness,
            line,
            linear_rgba(palette.ink, 1.0),
        );
        capsule_outline(
            shapes,
            [a, b],
            *ring_radius as f32,
            line,
            linear_rgba(palette.ink, 0.6),
        );
    }
    if let (FieldMode::Boid(selected), false) = (view.field, view.hatch_outside) {
        // The domain's outline for one boid's field: 2 r_v around every other boid.
        for (i, boid) in snapshot.boids.iter().take(n).enumerate() {
            if i != selected {
                shapes.push(ring(
                    v2(boid.state.x, boid.state.y),
                    2.0 * model.protective_radius as f32,
                    0.8 * line,
                    linear_rgba(palette.ink, 0.35),
                ));
            }
        }
    }
    let heads = if model.flocks.is_empty() {
        vec![model.head_of(0)]
    } else {
        model.flocks.clone()
    };
    for head in &heads {
        let target = v2(head.target[0], head.target[1]);
        shapes.push(world(
            target,
            Vec2::splat(head.target_radius as f32),
            Vec2::X,
            linear_rgba([255, 70, 70], 0.35),
            ShapeKind::Disk,
        ));
        shapes.push(ring(
            target,
            head.target_radius as f32,
            line,
            linear_rgba([230, 50, 50], 1.0),
        ));
    }

    let leader = model.leader;
    let several = model.flock_count() > 1;
    let color_of = |i: usize| {
        if several {
            palette.boid_in_flock(i, model.flock_index(i), model.is_leader(i))
        } else {
            palette.boid_led_by(i, leader)
        }
    };
    if view.trails {
        for i in 0..n {
            let points: Vec<&Vec2> = trails.points(i).collect();
            for pair in points.windows(2) {
                shapes.push(world_segment(
                    *pair[0],
                    *pair[1],
                    line,
                    linear_rgba(color_of(i), 0.55),
                ));
            }
        }
    }
    if view.trails {
        // The future abandoned by a branch, and what was recorded ahead of a
        // scrubbed state (when no prediction draws it).
        let faint = linear_rgba(palette.ink, 0.16);
        for i in 0..n {
            for pair in trails.abandoned(i).windows(2) {
                shapes.push(world_segment(pair[0], pair[1], line, faint));
            }
            if overlay.prediction.is_none() || !view.predicted_paths {
                let ahead: Vec<&Vec2> = trails.ahead(i).collect();
                for pair in ahead.windows(2) {
                    shapes.push(world_segment(*pair[0], *pair[1], line, faint));
                }
            }
        }
    }
    if view.predicted_paths {
        let now = snapshot.sim_time_secs;
        if let Some(pinned) = overlay.pinned {
            let color = |_: usize, _: f32| linear_rgba(marker_colors::PINNED, 0.35);
            predicted_paths(shapes, pinned, pinned.start_secs, pixel_in_world, &color);
            markers(shapes, pinned, pinned.start_secs, pixel_in_world, 0.45);
        }
        if let Some(prediction) = overlay.prediction {
            let color = |i: usize, age: f32| linear_rgba(color_of(i), 0.75 - 0.6 * age);
            predicted_paths(shapes, prediction, now, pixel_in_world, &color);
            markers(shapes, prediction, now, pixel_in_world, 1.0);
        }
    }
    if view.ghost_targets {
        for (i, boid) in snapshot.boids.iter().enumerate().take(n) {
            if model.is_leader(i) {
                continue;
            }
            let position = v2(boid.state.x, boid.state.y);
            let ghost = v2(boid.target[0], boid.target[1]);
            shapes.push(world_segment(
                position,
                ghost,
                0.8 * line,
                linear_rgba(color_of(i), 0.45),
            ));
            shapes.push(ring(ghost, 0.3, line, linear_rgba(color_of(i), 0.95)));
        }
    }
    for (i, boid) in snapshot.boids.iter().take(n).enumerate() {
        let position = v2(boid.state.x, boid.state.y);
        if !position.is_finite() || !boid.state.theta.is_finite() {
            continue;
        }
        if view.protective_circles {
            // The r_v disk the paper protects, as a thin circle.
            shapes.push(ring(
                position,
                model.protective_radius as f32,
                0.8 * line,
                linear_rgba(palette.ink, 0.5),
            ));
        }
        if view.highlighted == Some(i) {
            shapes.push(ring(
                position,
                model.protective_radius as f32 + 2.0 * line,
                2.0 * line,
                linear_rgba([255, 230, 0], 1.0),
            ));
        }
        let robot = Robot {
            center: position,
            theta: boid.state.theta as f32,
            steering: steering_angle(boid.state.v, boid.state.omega, model.l1),
            l1: model.l1 as f32,
            l2: model.l2 as f32,
        };
        shapes.extend(robot.shapes(color_of(i), model.is_leader(i), &palette, pixel_in_world));
    }
    let texts = &mut frame.texts;
    if view.labels {
        let px = text_pixels(size.y);
        for (i, boid) in snapshot.boids.iter().take(n).enumerate() {
            let position = v2(boid.state.x, boid.state.y);
            if !position.is_finite() {
                continue;
            }
            // Up and to the right of the robot, clear of its body.
            let reach = 0.5 * (model.l1.hypot(model.l2) as f32) + 2.0 * pixel_in_world;
            let anchor = position + Vec2::splat(reach * std::f32::consts::FRAC_1_SQRT_2);
            let ndc = anchor * ndc_scale + ndc_offset;
            let pixel = Vec2::new((ndc.x + 1.0) * 0.5 * size.x, (1.0 - ndc.y) * 0.5 * size.y);
            texts.push(TextRun {
                text: format!("{}", i + 1),
                px,
                at: [pixel.x, pixel.y - 0.5 * px],
                align: Align::Left,
                color: linear_rgba(color_of(i), 1.0),
                backdrop: Some(linear_rgba(palette.label_backdrop, 0.55)),
            });
        }
    }

    if view.timestamp {
        let px = text_pixels(size.y);
        texts.push(TextRun {
            text: format!(
                "t = {:.1} s",
                snapshot.sim_time_secs + view.timestamp_offset_secs
            ),
            px,
            at: [(0.6 * px).round(), (1.1 * px).round()],
            align: Align::Left,
            color: linear_rgba(palette.text, 1.0),
            backdrop: Some(linear_rgba(palette.label_backdrop, 0.55)),
        });
    }
    let area = view.chrome_area.unwrap_or(ScreenRect::full(size));
    if view.legend {
        legend(shapes, texts, size, area, &palette, n);
    }
    if view.colorbar && frame.field_key.is_some() {
        colorbar(
            shapes,
            texts,
            size,
            area,
            [low, high],
            view.effective_colormap(),
            &palette,
            colorbar_title(view.field, model.attraction, model.leader),
        );
    }
    frame
}

/// Pieces of each half-circle of a capsule's outline.
const CAP_PIECES: usize = 12;

/// The outline of the capsule around the segment `a`–`b` at `radius`: two
/// sides and two half-circles, as world segments `thickness` wide.
fn capsule_outline(
    shapes: &mut Vec<ShapeInstance>,
    [a, b]: [Vec2; 2],
    radius: f32,
    thickness: f32,
    color: [f32; 4],
) {
    let along = (b - a).try_normalize().unwrap_or(Vec2::X);
    let across = along.perp() * radius;
    shapes.push(world_segment(a + across, b + across, thickness, color));
    shapes.push(world_segment(a - across, b - across, thickness, color));
    for (end, outward) in [(a, -along), (b, along)] {
        // From +across round the outside to −across.
        let point = |k: usize| {
            let angle = std::f32::consts::PI * k as f32 / CAP_PIECES as f32;
            let (sin, cos) = angle.sin_cos();
            end + across * cos + outward * radius * sin
        };
        for k in 0..CAP_PIECES {
            shapes.push(world_segment(point(k), point(k + 1), thickness, color));
        }
    }
}

/// A world-space segment `thickness` wide.
/// Where each moving obstacle goes: its path (a line 30 s on, the bounce's
/// segment, the orbit's circle) faintly, under the disk, and an arrow of
/// what it covers in the next 2 s from its avoidance ring.
fn moving_obstacle_paths(
    shapes: &mut Vec<ShapeInstance>,
    model: &Model,
    t: f64,
    line: f32,
    palette: &Palette,
) {
    let v2 = |p: [f64; 2]| Vec2::new(p[0] as f32, p[1] as f32);
    let faint = linear_rgba(palette.ink, 0.3);
    let strong = linear_rgba(palette.ink, 0.85);
    for (k, motion) in model.obstacle_motion.iter().enumerate() {
        let Some(([x, y, radius], velocity)) = model.obstacle_at(k, t) else {
            continue;
        };
        let start = model.obstacles[k];
        match *motion {
            Motion::Fixed => continue,
            Motion::Linear { velocity } => shapes.push(world_segment(
                v2([start[0], start[1]]),
                v2([x + velocity[0] * 30.0, y + velocity[1] * 30.0]),
                line,
                faint,
            )),
            Motion::Bounce { to, .. } => {
                shapes.push(world_segment(v2([start[0], start[1]]), v2(to), line, faint));
            }
            Motion::Orbit { centre, radius, .. } => {
                const SIDES: usize = 64;
                let point = |j: usize| {
                    let angle = std::f64::consts::TAU * j as f64 / SIDES as f64;
                    v2([
                        centre[0] + radius * angle.cos(),
                        centre[1] + radius * angle.sin(),
                    ])
                };
                for j in 0..SIDES {
                    shapes.push(world_segment(point(j), point(j + 1), line, faint));
                }
            }
        }
        let edge = model.obstacle_rings.get(k).copied().unwrap_or(radius);
        motion_arrow(shapes, [x, y], edge, velocity, 2.0 * line, strong);
    }
    // A moving wall: the arrow from its middle's ring.
    for (k, motion) in model.wall_motion.iter().enumerate() {
        if *motion == Motion::Fixed {
            continue;
        }
        let Some((wall, velocity)) = model.wall_at(k, t) else {
            continue;
        };
        let middle = [0.5 * (wall[0] + wall[2]), 0.5 * (wall[1] + wall[3])];
        let edge = model.wall_rings.get(k).copied().unwrap_or(wall[4]);
        motion_arrow(shapes, middle, edge, velocity, 2.0 * line, strong);
    }
}

/// An arrow of what a moving thing covers in the next 2 s, from `edge` out
/// of `centre` along its velocity.
fn motion_arrow(
    shapes: &mut Vec<ShapeInstance>,
    centre: [f64; 2],
    edge: f64,
    velocity: [f64; 2],
    width: f32,
    color: [f32; 4],
) {
    let v2 = |p: [f64; 2]| Vec2::new(p[0] as f32, p[1] as f32);
    let speed = velocity[0].hypot(velocity[1]);
    if speed.is_nan() || speed <= 0.0 || speed.is_infinite() {
        return;
    }
    let (ux, uy) = (velocity[0] / speed, velocity[1] / speed);
    let from = [centre[0] + ux * edge, centre[1] + uy * edge];
    let tip = [from[0] + velocity[0] * 2.0, from[1] + velocity[1] * 2.0];
    shapes.push(world_segment(v2(from), v2(tip), width, color));
    // The head: two short strokes back from the tip.
    let head = (0.25 * speed * 2.0).clamp(0.3, 1.0);
    for side in [-1.0, 1.0] {
        let back = [
            tip[0] - head * (ux * 0.8 - side * uy * 0.6),
            tip[1] - head * (uy * 0.8 + side * ux * 0.6),
        ];
        shapes.push(world_segment(v2(tip), v2(back), width, color));
    }
}

fn world_segment(from: Vec2, to: Vec2, thickness: f32, color: [f32; 4]) -> ShapeInstance {
    let delta = to - from;
    ShapeInstance {
        center: (0.5 * (from + to)).to_array(),
        half_size: [0.5 * delta.length(), 0.5 * thickness],
        rotation: delta.try_normalize().unwrap_or(Vec2::X).to_array(),
        color,
        shape: ShapeKind::Rect as u32,
        space: Space::World as u32,
        glyph_bits: 0,
        ring_thickness: 0.0,
    }
}

/// Smallest length (pixels) of one drawn piece of a predicted path.
const PATH_PIECE_PX: f32 = 3.0;

/// One thin line per boid from `from_secs` on, coloured by `color(boid,
/// age)` (age 0 at the start of the prediction, 1 at its end), in pieces of
/// at least [`PATH_PIECE_PX`].
fn predicted_paths(
    shapes: &mut Vec<ShapeInstance>,
    prediction: &Prediction,
    from_secs: f64,
    pixel_in_world: f32,
    color: &dyn Fn(usize, f32) -> [f32; 4],
) {
    let first = prediction.sample_at(from_secs);
    let times = &prediction.series.times;
    let span = (prediction.end_secs - prediction.start_secs).max(1e-9);
    let piece = PATH_PIECE_PX * pixel_in_world;
    for (i, path) in prediction.paths.iter().enumerate() {
        let mut last: Option<Vec2> = None;
        for (sample, point) in path.iter().enumerate().skip(first) {
            let point = Vec2::from_array(*point);
            if !point.is_finite() {
                continue;
            }
            let Some(from) = last else {
                last = Some(point);
                continue;
            };
            if from.distance(point) < piece && sample + 1 < path.len() {
                continue;
            }
            let age = times
                .get(sample)
                .map_or(1.0, |t| ((t - prediction.start_secs) / span) as f32);
            shapes.push(world_segment(
                from,
                point,
                pixel_in_world,
                color(i, age.clamp(0.0, 1.0)),
            ));
            last = Some(point);
        }
    }
}

/// The prediction's markers still ahead of `from_secs`: split and rejoin
/// (rings at the flock's centre), the leader's arrival (a disk), the
/// tightest approaches (crosses).
fn markers(
    shapes: &mut Vec<ShapeInstance>,
    prediction: &Prediction,
    from_secs: f64,
    pixel_in_world: f32,
    alpha: f32,
) {
    let outcome = &prediction.outcome;
    let radius = 9.0 * pixel_in_world;
    let thickness = 2.5 * pixel_in_world;
    let ring = |center: [f32; 2], color: [u8; 3]| ShapeInstance {
        center,
        half_size: [radius, radius],
        rotation: [1.0, 0.0],
        color: linear_rgba(color, alpha),
        shape: ShapeKind::Ring as u32,
        space: Space::World as u32,
        glyph_bits: 0,
        ring_thickness: thickness,
    };
    let moment_at = |t: Option<f64>| {
        t.filter(|&t| t >= from_secs)
            .map(|t| prediction.sample_at(t))
    };
    if let Some(center) = moment_at(outcome.moments.split_at).and_then(|s| prediction.centroid(s)) {
        shapes.push(ring(center, marker_colors::SPLIT));
    }
    if let Some(center) =
        moment_at(outcome.moments.rejoined_at).and_then(|s| prediction.centroid(s))
    {
        shapes.push(ring(center, marker_colors::REJOIN));
    }
    if let Some(center) =
        moment_at(outcome.moments.arrived_at).and_then(|s| prediction.position(0, s))
    {
        shapes.push(ShapeInstance {
            half_size: [0.6 * radius, 0.6 * radius],
            shape: ShapeKind::Disk as u32,
            ..ring(center, marker_colors::ARRIVAL)
        });
    }
    let cross = |shapes: &mut Vec<ShapeInstance>, at: [f64; 2], color: [u8; 3]| {
        let center = Vec2::new(at[0] as f32, at[1] as f32);
        for direction in [Vec2::new(1.0, 1.0), Vec2::new(1.0, -1.0)] {
            let arm = direction.normalize_or_zero() * (0.8 * radius);
            shapes.push(world_segment(
                center - arm,
                center + arm,
                thickness,
                linear_rgba(color, alpha),
            ));
        }
    };
    let ahead = |approach: &Option<crate::runner::predict::Approach>| {
        approach.filter(|a| a.time_secs >= from_secs)
    };
    if let Some(approach) = ahead(&outcome.obstacle_approach) {
        cross(shapes, approach.position, marker_colors::OBSTACLE_APPROACH);
    }
    if let Some(approach) = ahead(&outcome.boid_approach) {
        cross(shapes, approach.position, marker_colors::BOID_APPROACH);
    }
}

/// Pixel height of the scene's text (colour-bar labels, numbers, time) on a
/// target `height` pixels high.
pub fn text_pixels(height: f32) -> f32 {
    (height / 48.0).clamp(9.0, 28.0).round()
}

/// Pixels the colour bar covers at the right edge of a `size` target: the
/// margin, the bar, its ticks and the widest label it can have.
pub fn colorbar_inset(size: Vec2) -> f32 {
    let px = text_pixels(size.y);
    let layout = ColorbarLayout::new(size, ScreenRect::full(size));
    layout.margin + layout.bar_width + layout.tick + layout.gap + text::measure("1e-10", px)
}

/// Where the colour bar's parts go (pixels).
struct ColorbarLayout {
    px: f32,
    margin: f32,
    bar_width: f32,
    tick: f32,
    gap: f32,
    top: f32,
    bottom: f32,
}

impl ColorbarLayout {
    /// The layout on a `size` target, inside `area` (its top and bottom).
    fn new(size: Vec2, area: ScreenRect) -> Self {
        let px = text_pixels(size.y);
        Self {
            px,
            margin: (0.6 * px).round(),
            bar_width: (0.8 * px).round(),
            tick: (0.35 * px).round(),
            gap: (0.3 * px).round(),
            top: area.min.y + (2.4 * px).round(),
            bottom: area.max.y - (1.4 * px).round(),
        }
    }
}

/// The camera that shows the whole scene, left of the colour bar if it is drawn.
pub fn fit_camera(model: &Model, state: &[f64], size: [u32; 2], view: &ViewSettings) -> Camera {
    let full = ScreenRect::full(Vec2::new(size[0].max(1) as f32, size[1].max(1) as f32));
    fit_camera_in(model, state, size, view, full)
}

/// The part of `scene` (the pixels no panel covers) that the colour bar leaves free.
pub fn visible_scene(size: [u32; 2], scene: ScreenRect, view: &ViewSettings) -> ScreenRect {
    let size = Vec2::new(size[0].max(1) as f32, size[1].max(1) as f32);
    let inset = if view.colorbar && view.field != FieldMode::Off {
        colorbar_inset(size)
    } else {
        0.0
    };
    ScreenRect {
        min: scene.min,
        max: Vec2::new(scene.max.x.min(size.x - inset), scene.max.y),
    }
}

/// The camera that shows the whole scene inside `scene` (the part of a
/// `size` target that no panel covers), left of the colour bar.
pub fn fit_camera_in(
    model: &Model,
    state: &[f64],
    size: [u32; 2],
    view: &ViewSettings,
    scene: ScreenRect,
) -> Camera {
    let visible = visible_scene(size, scene, view);
    let size = Vec2::new(size[0].max(1) as f32, size[1].max(1) as f32);
    let (min, max) = scene_bounds(model, state);
    Camera::fit_in(min, max, size, visible, 0.04)
}

/// The colour bar at the right edge: the gradient, a tick and a label per
/// decade, and above it what it shows.
#[allow(clippy::too_many_arguments)] // The bar's inputs, each used once.
fn colorbar(
    shapes: &mut Vec<ShapeInstance>,
    texts: &mut Vec<TextRun>,
    size: Vec2,
    area: ScreenRect,
    [low, high]: [f32; 2],
    colormap: Colormap,
    palette: &Palette,
    title: String,
) {
    let layout = ColorbarLayout::new(size, area);
    let pixel = ShapeInstance::in_pixels;
    let right = area.max.x - layout.margin;
    let bar_center = Vec2::new(
        right - 0.5 * layout.bar_width,
        0.5 * (layout.top + layout.bottom),
    );
    let bar_half = Vec2::new(0.5 * layout.bar_width, 0.5 * (layout.bottom - layout.top));
    let text_color = linear_rgba(palette.text, 1.0);
    shapes.push(pixel(
        bar_center,
        bar_half + Vec2::splat(1.0),
        linear_rgba(palette.ink, 0.8),
        ShapeKind::Rect,
        0,
    ));
    shapes.push(pixel(
        bar_center,
        bar_half,
        [1.0; 4],
        ShapeKind::Colorbar,
        colormap as u32,
    ));
    let backdrop = Some(linear_rgba(palette.label_backdrop, 0.55));
    let high = if high > low { high } else { low + 1.0 };
    let first = low.ceil() as i32;
    let last = high.floor() as i32;
    let step = ((last - first) / 8 + 1).max(1);
    let tick_right = right - layout.bar_width;
    for exponent in (first..=last).step_by(step as usize) {
        let t = (exponent as f32 - low) / (high - low);
        let y = (layout.bottom - (layout.bottom - layout.top) * t).round();
        shapes.push(pixel(
            Vec2::new(tick_right - 0.5 * layout.tick, y),
            Vec2::new(0.5 * layout.tick, 0.5),
            text_color,
            ShapeKind::Rect,
            0,
        ));
        texts.push(TextRun {
            text: font::decade_label(exponent),
            px: layout.px,
            at: [tick_right - layout.tick - layout.gap, y],
            align: Align::Right,
            color: text_color,
            backdrop,
        });
    }
    texts.push(TextRun {
        text: title,
        px: layout.px,
        at: [right, area.min.y + (1.1 * layout.px).round()],
        align: Align::Right,
        color: text_color,
        backdrop,
    });
}

/// The legend at the bottom left: a swatch and a name per kind of thing drawn.
fn legend(
    shapes: &mut Vec<ShapeInstance>,
    texts: &mut Vec<TextRun>,
    size: Vec2,
    area: ScreenRect,
    palette: &Palette,
    boid_count: usize,
) {
    let px = text_pixels(size.y);
    let mut rows: Vec<([u8; 3], &str, ShapeKind)> = vec![
        (palette.leader, "leader", ShapeKind::Rect),
        (
            palette.boid(1),
            "followers (each its colour)",
            ShapeKind::Rect,
        ),
        (palette.boid(1), "ghost target", ShapeKind::Ring),
        ([230, 50, 50], "target", ShapeKind::Disk),
        (
            palette.obstacle_fill,
            "obstacle (ring: ro + r_v)",
            ShapeKind::Disk,
        ),
    ];
    if boid_count < 2 {
        rows.drain(1..3);
    }
    let line = (1.5 * px).round();
    let left = area.min.x + (0.6 * px).round();
    let bottom = area.max.y - (0.6 * px).round();
    let width = rows
        .iter()
        .map(|(_, name, _)| text::measure(name, px))
        .fold(0.0, f32::max)
        + 1.8 * px;
    let height = line * rows.len() as f32;
    // The ring swatch's thickness scales with the text.
    let pixel = |center: Vec2, half_size: Vec2, color: [f32; 4], shape: ShapeKind| ShapeInstance {
        ring_thickness: (0.15 * px).max(1.0),
        ..ShapeInstance::in_pixels(center, half_size, color, shape, 0)
    };
    shapes.push(pixel(
        Vec2::new(left + 0.5 * width, bottom - 0.5 * height),
        Vec2::new(0.5 * width + 0.4 * px, 0.5 * height + 0.2 * px),
        linear_rgba(palette.label_backdrop, 0.55),
        ShapeKind::Rect,
    ));
    for (row, (color, name, shape)) in rows.iter().enumerate() {
        let y = bottom - height + line * (row as f32 + 0.5);
        let swatch = Vec2::new(left + 0.5 * px, y);
        shapes.push(pixel(
            swatch,
            Vec2::splat(0.4 * px),
            linear_rgba(*color, 1.0),
            *shape,
        ));
        texts.push(TextRun {
            text: (*name).to_owned(),
            px,
            at: [left + 1.4 * px, y],
            align: Align::Left,
            color: linear_rgba(palette.text, 1.0),
            backdrop: None,
        });
    }
}

/// What the colour bar shows, in words.
fn colorbar_title(field: FieldMode, attraction: Attraction, leader: usize) -> String {
    let whose = match field {
        FieldMode::Boid(i) if i == leader => "the leader's L".to_owned(),
        FieldMode::Boid(i) => format!("boid {}'s L", i + 1),
        FieldMode::Flock | FieldMode::Off => "min over the flock of L".to_owned(),
    };
    let form = match attraction {
        Attraction::Log => "log",
        Attraction::Quadratic => "quadratic",
    };
    format!("{whose} ({form} attraction), log scale")
}

// ---------------------------------------------------------------------------

/// The colours of a style (sRGB).
#[derive(Clone, Debug)]
pub struct Palette {
    /// Lines: obstacle edges, rings, outlines of the domain.
    pub ink: [u8; 3],
    /// Text (the colour bar's labels).
    pub text: [u8; 3],
    /// Behind labels.
    pub label_backdrop: [u8; 3],
    /// Obstacle disks.
    pub obstacle_fill: [u8; 3],
    /// The leader's body.
    pub leader: [u8; 3],
    /// The followers' bodies, trails, ghost targets and numbers (cycled).
    pub followers: &'static [[u8; 3]],
    /// Wheels and windscreens.
    pub wheels: [u8; 3],
    /// A thin rim around each wheel and the followers' outline, so that dark
    /// wheels read on a dark background.
    pub rim: [u8; 3],
    /// The outline of the leader's body.
    pub leader_outline: [u8; 3],
}

/// Light, distinct hues that read on every colour map and on the dark
/// background (ColorBrewer's Set3 less its orange, which is the leader's).
const FOLLOWERS_DARK: [[u8; 3]; 10] = [
    [141, 211, 199],
    [255, 255, 179],
    [190, 186, 218],
    [251, 128, 114],
    [128, 177, 211],
    [179, 222, 105],
    [252, 205, 229],
    [217, 217, 217],
    [188, 128, 189],
    [204, 235, 197],
];

/// Dark, distinct hues for white paper (Tableau 10 less its orange).
const FOLLOWERS_PAPER: [[u8; 3]; 9] = [
    [31, 119, 180],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

impl Palette {
    /// The palette of `style`.
    pub fn of(style: Style) -> Self {
        match style {
            Style::Dark => Self {
                ink: [210, 214, 230],
                text: [235, 235, 235],
                label_backdrop: [10, 10, 14],
                obstacle_fill: [44, 46, 56],
                leader: [255, 140, 0],
                followers: &FOLLOWERS_DARK,
                wheels: [22, 22, 26],
                rim: [170, 172, 184],
                leader_outline: [255, 255, 255],
            },
            Style::Paper => Self {
                ink: [30, 30, 34],
                text: [20, 20, 24],
                label_backdrop: [255, 255, 255],
                obstacle_fill: [150, 152, 160],
                leader: [255, 127, 14],
                followers: &FOLLOWERS_PAPER,
                wheels: [20, 20, 24],
                rim: [20, 20, 24],
                leader_outline: [0, 0, 0],
            },
        }
    }

    /// Boid `i`'s colour (0 is the leader).
    pub fn boid(&self, i: usize) -> [u8; 3] {
        self.boid_led_by(i, 0)
    }

    /// Boid `i`'s colour with boid `leader` leading: the leader's colour goes
    /// with the lead, and the old leader (boid 0) takes the colour the new one
    /// had, so every other boid keeps its own.
    pub fn boid_led_by(&self, i: usize, leader: usize) -> [u8; 3] {
        if i == leader {
            return self.leader;
        }
        let slot = if i == 0 { leader } else { i };
        self.followers[(slot.max(1) - 1) % self.followers.len()]
    }

    /// Boid `i`'s colour with several flocks: each flock's leader its own
    /// colour (flock 1's is the one leader's), its followers the palette's
    /// colours drawn halfway towards it, so a flock reads as one family.
    pub fn boid_in_flock(&self, i: usize, flock: usize, leads: bool) -> [u8; 3] {
        const OTHER_LEADERS: [[u8; 3]; 4] =
            [[30, 100, 230], [30, 160, 70], [170, 60, 200], [200, 40, 90]];
        let head = if flock == 0 {
            self.leader
        } else {
            OTHER_LEADERS[(flock - 1) % OTHER_LEADERS.len()]
        };
        if leads {
            return head;
        }
        let own = self.followers[i % self.followers.len()];
        [0, 1, 2].map(|c| ((u16::from(own[c]) + u16::from(head[c])) / 2) as u8)
    }
}

/// The largest steering angle drawn (rad): a car's front wheels turn about
/// 40° at most, and the picture should not suggest more.
pub const MAX_STEERING: f32 = 0.7;

/// The steering angle φ of the front wheels that the state implies.
///
/// Model (2.1) moves (x, y), the middle of the body, as
/// ẋ = v cos θ − (l_1/2) ω sin θ, ẏ = v sin θ + (l_1/2) ω cos θ: that is the
/// midpoint of a body whose rear axle moves at v along θ (it sits l_1/2
/// behind). A car-like (bicycle) robot with wheelbase l_1 and its front wheels
/// turned by φ turns at θ̇ = v tan φ / l_1, and θ̇ = ω, so tan φ = l_1 ω / v.
/// At v = 0 a turn needs φ = ±90°; the drawing clamps to ±[`MAX_STEERING`].
pub fn steering_angle(v: f64, omega: f64, l1: f64) -> f32 {
    let turn = l1 * omega;
    let phi = if v.abs() < 1e-12 {
        if turn == 0.0 {
            0.0
        } else {
            std::f64::consts::FRAC_PI_2.copysign(turn)
        }
    } else {
        (turn / v).atan()
    };
    if phi.is_finite() {
        (phi as f32).clamp(-MAX_STEERING, MAX_STEERING)
    } else {
        0.0
    }
}

/// One car-like robot to scale: its body l_1 long (the axle distance) and
/// l_2 wide (the axle length), a wheel at each end of both axles, the front
/// pair turned by the steering angle.
#[derive(Clone, Copy, Debug)]
pub struct Robot {
    /// The middle of the body (world).
    pub center: Vec2,
    /// Heading θ.
    pub theta: f32,
    /// Steering angle φ of the front wheels ([`steering_angle`]).
    pub steering: f32,
    /// Axle distance.
    pub l1: f32,
    /// Axle length.
    pub l2: f32,
}

impl Robot {
    /// Index of the rear-left, rear-right, front-left and front-right wheels in [`Self::shapes`].
    pub const WHEELS: [usize; 4] = [6, 7, 8, 9];

    /// Its shapes, in draw order: the outline, the body, the four wheels'
    /// rims, the four wheels (on top, as on a top-down toy robot), the
    /// windscreen (toward the front). `pixel` is a pixel in world units.
    pub fn shapes(
        &self,
        color: [u8; 3],
        leader: bool,
        palette: &Palette,
        pixel: f32,
    ) -> [ShapeInstance; 11] {
        let heading = Vec2::from_angle(self.theta);
        let side = heading.perp();
        let half = Vec2::new(0.5 * self.l1, 0.5 * self.l2);
        // Wheels: a third of the wheelbase long, a ninth wide, at least a few pixels.
        let wheel = Vec2::new(
            (self.l1 / 6.0).max(1.5 * pixel),
            (self.l1 / 18.0).max(0.75 * pixel),
        );
        let rect = |center: Vec2, half_size: Vec2, rotation: Vec2, color: [f32; 4]| ShapeInstance {
            center: center.to_array(),
            half_size: half_size.to_array(),
            rotation: rotation.to_array(),
            color,
            shape: ShapeKind::Rect as u32,
            space: Space::World as u32,
            glyph_bits: 0,
            ring_thickness: 0.0,
        };
        let dark = linear_rgba(palette.wheels, 1.0);
        let front_rotation = Vec2::from_angle(self.theta + self.steering);
        let at = |along: f32, across: f32| self.center + heading * along + side * across;
        let outline = if leader {
            linear_rgba(palette.leader_outline, 1.0)
        } else {
            linear_rgba(palette.rim, 1.0)
        };
        let border = 1.2 * pixel;
        let rim = linear_rgba(palette.rim, 1.0);
        let rimmed = wheel + Vec2::splat(0.8 * pixel);
        [
            rect(self.center, half + Vec2::splat(border), heading, outline),
            rect(self.center, half, heading, linear_rgba(color, 1.0)),
            rect(at(-half.x, half.y), rimmed, heading, rim),
            rect(at(-half.x, -half.y), rimmed, heading, rim),
            rect(at(half.x, half.y), rimmed, front_rotation, rim),
            rect(at(half.x, -half.y), rimmed, front_rotation, rim),
            rect(at(-half.x, half.y), wheel, heading, dark),
            rect(at(-half.x, -half.y), wheel, heading, dark),
            rect(at(half.x, half.y), wheel, front_rotation, dark),
            rect(at(half.x, -half.y), wheel, front_rotation, dark),
            // The windscreen: a dark band across the front third.
            rect(
                at(0.28 * self.l1, 0.0),
                Vec2::new(0.07 * self.l1, 0.36 * self.l2),
                heading,
                linear_rgba(palette.wheels, 0.85),
            ),
        ]
    }
}
