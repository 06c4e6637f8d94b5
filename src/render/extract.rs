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
use crate::render::colormap::linear_rgba;
use crate::render::font;
use crate::render::gpu_data::{
    AttractionCode, FieldBoid, FieldObstacle, FieldParams, FieldPipelineKey, FieldShader,
    ShapeGlobals, ShapeInstance, ShapeKind, Space,
};
use crate::runner::{Prediction, SimSnapshot};
use crate::sim::model::BetaTable;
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

impl FieldMode {
    /// Parses `leader`, `flock`, `off` or `boid:N` (N 1-based).
    pub fn parse(text: &str, boid_count: usize) -> Result<Self, String> {
        match text {
            "leader" => Ok(Self::Boid(0)),
            "flock" => Ok(Self::Flock),
            "off" => Ok(Self::Off),
            _ => {
                let number = text
                    .strip_prefix("boid:")
                    .and_then(|n| n.parse::<usize>().ok())
                    .ok_or_else(|| {
                        format!("unknown field mode `{text}`: use leader, flock, off or boid:N")
                    })?;
                if (1..=boid_count).contains(&number) {
                    Ok(Self::Boid(number - 1))
                } else {
                    Err(format!(
                        "boid:{number} does not exist: the scenario has boids 1..={boid_count}"
                    ))
                }
            }
        }
    }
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

/// The state vector of a snapshot's boids.
pub fn state_of(snapshot: &SimSnapshot) -> Vec<f64> {
    snapshot
        .boids
        .iter()
        .flat_map(|boid| boid.state.to_array())
        .collect()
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
        add(
            model.target_of(i, model.target),
            model.protective_radius.max(model.target_radius),
        );
    }
    for (obstacle, ring) in model.obstacles.iter().zip(&model.obstacle_rings) {
        add([obstacle[0], obstacle[1]], *ring);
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
    let factorised_gains = alpha_uniform_rows && beta_uniform_rows;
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
            attraction: match model.attraction {
                Attraction::Log => AttractionCode::Log,
                Attraction::Quadratic => AttractionCode::Quadratic,
            },
            contours: view.contours,
            factorised_gains,
            selected_boid,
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
            padding: 0.0,
        });
    }
    for (obstacle, ring) in model.obstacles.iter().zip(&model.obstacle_rings) {
        frame.field_obstacles.push(FieldObstacle {
            center: [obstacle[0] as f32, obstacle[1] as f32],
            ring2: (ring * ring) as f32,
            padding: 0.0,
        });
    }
    // The tables only when some row is not uniform (the shader reads the per-boid gains otherwise).
    if factorised_gains {
        frame.gain_tables = vec![0.0];
    } else {
        frame.gain_tables = model.alpha.iter().map(|&a| a as f32).collect();
        frame
            .gain_tables
            .extend((0..n * n).map(|index| model.beta.get(n, index / n, index % n) as f32));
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

    for (obstacle, ring_radius) in model.obstacles.iter().zip(&model.obstacle_rings) {
        let center = v2(obstacle[0], obstacle[1]);
        shapes.push(world(
            center,
            Vec2::splat(obstacle[2] as f32),
            Vec2::X,
            linear_rgba([44, 46, 56], 1.0),
            ShapeKind::Disk,
        ));
        shapes.push(ring(
            center,
            obstacle[2] as f32,
            line,
            linear_rgba([210, 214, 230], 1.0),
        ));
        shapes.push(ring(
            center,
            *ring_radius as f32,
            line,
            linear_rgba([210, 214, 230], 0.6),
        ));
    }
    let target = v2(model.target[0], model.target[1]);
    shapes.push(world(
        target,
        Vec2::splat(model.target_radius as f32),
        Vec2::X,
        linear_rgba([255, 70, 70], 0.35),
        ShapeKind::Disk,
    ));
    shapes.push(ring(
        target,
        model.target_radius as f32,
        line,
        linear_rgba([255, 70, 70], 1.0),
    ));

    let leader_color = [255, 150, 20];
    let follower_color = [236, 238, 246];
    if view.trails {
        for i in 0..n {
            let color = if i == 0 { leader_color } else { follower_color };
            let points: Vec<&Vec2> = trails.points(i).collect();
            for pair in points.windows(2) {
                shapes.push(world_segment(
                    *pair[0],
                    *pair[1],
                    line,
                    linear_rgba(color, 0.45),
                ));
            }
        }
    }
    if view.trails {
        // The future abandoned by a branch, and what was recorded ahead of a
        // scrubbed state (when no prediction draws it).
        let faint = linear_rgba([236, 238, 246], 0.16);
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
            let color = |i: usize, age: f32| {
                let rgb = if i == 0 { leader_color } else { follower_color };
                linear_rgba(rgb, 0.75 - 0.6 * age)
            };
            predicted_paths(shapes, prediction, now, pixel_in_world, &color);
            markers(shapes, prediction, now, pixel_in_world, 1.0);
        }
    }
    if view.ghost_targets {
        for boid in snapshot.boids.iter().take(n).skip(1) {
            let position = v2(boid.state.x, boid.state.y);
            let ghost = v2(boid.target[0], boid.target[1]);
            shapes.push(world_segment(
                position,
                ghost,
                0.8 * line,
                linear_rgba([0, 220, 255], 0.45),
            ));
            shapes.push(ring(ghost, 0.3, line, linear_rgba([0, 220, 255], 0.9)));
        }
    }
    let body = Vec2::new(0.5 * model.l1 as f32, 0.5 * model.l2 as f32);
    for (i, boid) in snapshot.boids.iter().take(n).enumerate() {
        let position = v2(boid.state.x, boid.state.y);
        let heading = Vec2::from_angle(boid.state.theta as f32);
        if !position.is_finite() || !heading.is_finite() {
            continue;
        }
        if view.protective_circles {
            shapes.push(ring(
                position,
                model.protective_radius as f32,
                line,
                linear_rgba([255, 255, 255], 0.4),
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
        let color = if i == 0 { leader_color } else { follower_color };
        shapes.push(world(
            position,
            body,
            heading,
            linear_rgba(color, 1.0),
            ShapeKind::Rect,
        ));
        // Front mark: a dark bar across the front axle.
        let front = position + heading * (0.7 * body.x);
        shapes.push(world(
            front,
            Vec2::new(0.18 * body.x, 0.85 * body.y),
            heading,
            linear_rgba([25, 25, 30], 1.0),
            ShapeKind::Rect,
        ));
    }

    if view.colorbar && frame.field_key.is_some() {
        colorbar(shapes, size, [low, high]);
    }
    frame
}

/// A world-space segment `thickness` wide.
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

/// Pixel scale of the colour bar and its labels on a target `height` pixels high.
fn colorbar_scale(height: f32) -> f32 {
    (height / 240.0).round().max(1.0)
}

/// Pixels the colour bar covers at the right edge of a `size` target.
pub fn colorbar_inset(size: Vec2) -> f32 {
    62.0 * colorbar_scale(size.y)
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

/// The colour bar at the right edge, with a tick and a label per decade.
fn colorbar(shapes: &mut Vec<ShapeInstance>, size: Vec2, [low, high]: [f32; 2]) {
    let scale = colorbar_scale(size.y);
    let bar_half = Vec2::new(6.0 * scale, 0.4 * size.y);
    let center = Vec2::new(size.x - 10.0 * scale - bar_half.x, 0.5 * size.y);
    let pixel = |center: Vec2, half_size: Vec2, color: [f32; 4], shape: ShapeKind, bits: u32| {
        ShapeInstance {
            center: center.to_array(),
            half_size: half_size.to_array(),
            rotation: [1.0, 0.0],
            color,
            shape: shape as u32,
            space: Space::Pixels as u32,
            glyph_bits: bits,
            ring_thickness: 0.0,
        }
    };
    let label_width = 4.0 * 5.0 * scale;
    shapes.push(pixel(
        center - Vec2::new(0.5 * label_width + 2.0 * scale, 0.0),
        bar_half + Vec2::new(0.5 * label_width + 6.0 * scale, 4.0 * scale),
        linear_rgba([10, 10, 14], 0.6),
        ShapeKind::Rect,
        0,
    ));
    shapes.push(pixel(center, bar_half, [1.0; 4], ShapeKind::Colorbar, 0));
    let high = if high > low { high } else { low + 1.0 };
    let first = low.ceil() as i32;
    let last = high.floor() as i32;
    let step = ((last - first) / 8 + 1).max(1);
    for exponent in (first..=last).step_by(step as usize) {
        let t = (exponent as f32 - low) / (high - low);
        let y = center.y + bar_half.y - 2.0 * bar_half.y * t;
        let tick_x = center.x - bar_half.x - 3.0 * scale;
        shapes.push(pixel(
            Vec2::new(tick_x, y),
            Vec2::new(3.0 * scale, 0.5 * scale),
            linear_rgba([235, 235, 235], 1.0),
            ShapeKind::Rect,
            0,
        ));
        let label = font::decade_label(exponent);
        let glyph_half = Vec2::new(1.5 * scale, 2.5 * scale);
        let advance = 4.0 * scale;
        let right = tick_x - 4.0 * scale;
        for (index, c) in label.chars().rev().enumerate() {
            let Some(bits) = font::glyph(c) else { continue };
            let x = right - glyph_half.x - advance * index as f32;
            shapes.push(pixel(
                Vec2::new(x, y),
                glyph_half,
                linear_rgba([235, 235, 235], 1.0),
                ShapeKind::Glyph,
                bits,
            ));
        }
    }
}
