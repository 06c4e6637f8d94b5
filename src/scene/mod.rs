//! The snapshot made a drawing: `SimSnapshot` → [`FrameData`], the only place
//! where simulation data (f64) turns into GPU data (f32, glam, bytemuck).
//! `render` draws a [`FrameData`] and knows nothing of the simulation.
//!
//! How it works: the heat map gets the boids, their (ghost) targets, the
//! obstacles and the per-boid gains as storage arrays; everything else is a
//! list of instanced shapes in world or pixel space, drawn in order: obstacle
//! disks and rings, the target, trails, ghost-target lines, protective
//! circles, bodies with a front mark, then the colour bar.
//!
//! - [`view`]: what the panel's View section edits ([`ViewSettings`],
//!   [`FieldMode`], [`Style`]);
//! - [`trails`] and [`colour_range`]: what a frame remembers of the ones before;
//! - [`framing`]: positions, bounds, the camera that fits them;
//! - [`overlay`]: the predicted and pinned paths and their markers;
//! - [`shapes`], [`robot`], [`palette`]: the pieces and their colours;
//! - [`chrome`]: the colour bar, the legend, text sizes.

pub mod chrome;
pub mod colour_range;
pub mod framing;
pub mod overlay;
pub mod palette;
pub mod robot;
pub mod shapes;
pub mod trails;
pub mod view;

pub use chrome::*;
pub use colour_range::*;
pub use framing::*;
pub use overlay::*;
pub use palette::*;
pub use robot::*;
pub(crate) use shapes::*;
pub use trails::*;
pub use view::*;

use glam::Vec2;

use crate::render::FrameData;
use crate::render::camera::{Camera, ScreenRect};
use crate::render::colormap::linear_rgba;
use crate::render::gpu_data::{
    AttractionCode, FieldBoid, FieldObstacle, FieldParams, FieldPipelineKey, FieldShader,
    FieldWall, ShapeGlobals, ShapeInstance, UNIFORM_BOIDS_MAX, UNIFORM_OBSTACLES_MAX,
};
use crate::render::text::{Align, TextRun};
use crate::runner::{BoidSnapshot, SimSnapshot};
use crate::sim::model::BetaTable;
use crate::sim::{Attraction, Model};

/// Builds a frame from a snapshot: the heat map's data, then the shapes in
/// draw order (obstacles, the domain's outline, targets, trails, the
/// overlay, ghost targets, robots), then the text and the chrome.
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
    let (ndc_scale, ndc_offset) = camera.ndc_from_world(aspect);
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
    let Some(model) = snapshot.values.model.as_deref() else {
        return frame;
    };
    // The obstacles and walls where they are at the snapshot's time, once for
    // the heat map and the shapes.
    let placed = Placed {
        obstacles: model.obstacles_at(snapshot.frame.sim_time_secs),
        walls: model.walls_at(snapshot.frame.sim_time_secs),
    };
    let range = field_data(
        &mut frame,
        (snapshot, &placed),
        model,
        view,
        camera,
        size,
        field_log10_range,
    );
    let pixel_in_world = 2.0 * camera.half_height / size.y;
    let scene = Drawn {
        snapshot,
        model,
        view,
        n: snapshot.frame.boids.len().min(model.boid_count),
        pixel_in_world,
        line: 1.5 * pixel_in_world,
        palette: Palette::of(view.style),
        placed,
    };
    let shapes = &mut frame.shapes;
    scene.obstacles(shapes);
    scene.domain_outline(shapes);
    scene.targets(shapes);
    scene.trails(shapes, trails, &overlay);
    scene.overlay(shapes, &overlay);
    scene.ghost_targets(shapes);
    scene.robots(shapes);
    scene.editor_handles(shapes);
    scene.chrome(&mut frame, size, (ndc_scale, ndc_offset), range);
    frame
}

impl Drawn<'_> {
    /// The text and the chrome over the shapes: labels, the timestamp, the legend
    /// and the colour bar of the field's `range`.
    fn chrome(
        &self,
        frame: &mut FrameData,
        size: Vec2,
        ndc_from_world: (Vec2, Vec2),
        range: [f32; 2],
    ) {
        let view = self.view;
        let has_field = frame.field_key.is_some();
        let (shapes, texts) = (&mut frame.shapes, &mut frame.texts);
        if view.labels {
            self.labels(texts, size, ndc_from_world);
        }
        if view.timestamp {
            self.timestamp(texts, size);
        }
        let area = view.chrome_area.unwrap_or(ScreenRect::full(size));
        if view.legend {
            legend(shapes, texts, size, area, &self.palette, self.n);
        }
        if view.colorbar && has_field {
            colorbar(
                shapes,
                texts,
                size,
                area,
                range,
                view.effective_colormap(),
                &self.palette,
                colorbar_title(view.field, self.model.attraction, self.model.leader),
            );
        }
    }
}

/// The heat map's part of a frame: the pipeline key, the uniforms, the
/// boids, obstacles and gain tables; returns the colour range drawn.
fn field_data(
    frame: &mut FrameData,
    (snapshot, placed): (&SimSnapshot, &Placed),
    model: &Model,
    view: &ViewSettings,
    camera: &Camera,
    size: Vec2,
    field_log10_range: [f32; 2],
) -> [f32; 2] {
    let (world_scale, world_offset) = camera.world_from_ndc(size.x / size.y);
    let n = snapshot.frame.boids.len().min(model.boid_count);
    let m = model.obstacle_count();
    let wall_count = model.wall_count();
    let factorised_gains = factorised_gains(model, n);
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
            attraction: match model.attraction {
                Attraction::Log => AttractionCode::Log,
                Attraction::Quadratic => AttractionCode::Quadratic,
            },
            contours: view.contours,
            factorised_gains,
            selected_boid,
            colormap: view.effective_colormap() as u32,
            hatch: view.outside == Outside::Hatch,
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
    field_lists(frame, snapshot, placed, model, n);
    // The tables only when some row is not uniform (the shader reads the
    // per-boid gains otherwise): α, then β, then α_wall.
    if factorised_gains {
        frame.gain_tables.clear();
    } else {
        frame.gain_tables = model.alpha.iter().map(|&a| a as f32).collect();
        frame
            .gain_tables
            .extend((0..n * n).map(|index| model.beta.get(n, index / n, index % n) as f32));
        frame
            .gain_tables
            .extend(model.alpha_wall.iter().map(|&a| a as f32));
    }
    if frame.gain_tables.is_empty() {
        // A storage binding is never empty.
        frame.gain_tables.push(0.0);
    }
    [low, high]
}

/// The heat map's boids (with their per-boid gains), and the obstacles and
/// walls where they are at the snapshot's time.
fn field_lists(
    frame: &mut FrameData,
    snapshot: &SimSnapshot,
    placed: &Placed,
    model: &Model,
    n: usize,
) {
    let m = model.obstacle_count();
    let wall_count = model.wall_count();
    let u1 = 0.5 * model.v_max * model.v_max;
    let u2 = 0.5 * model.omega_max * model.omega_max;
    for (i, boid) in snapshot.frame.boids.iter().take(n).enumerate() {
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
    for (obstacle, ring) in placed.obstacles.iter().zip(&model.obstacle_rings) {
        frame.field_obstacles.push(FieldObstacle {
            center: [obstacle[0] as f32, obstacle[1] as f32],
            ring2: (ring * ring) as f32,
            padding: 0.0,
        });
    }
    for (wall, ring) in placed.walls.iter().zip(&model.wall_rings) {
        frame.field_walls.push(FieldWall {
            a: [wall[0] as f32, wall[1] as f32],
            b: [wall[2] as f32, wall[3] as f32],
            ring2: (ring * ring) as f32,
            padding: 0.0,
        });
    }
}

/// Whether every α row, β row and α_wall row is uniform: then the shader
/// reads each boid's gains from its `FieldBoid` and shares the sums between
/// boids, and the gain tables are not uploaded.
fn factorised_gains(model: &Model, n: usize) -> bool {
    let m = model.obstacle_count();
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
    alpha_uniform_rows && beta_uniform_rows && alpha_wall_uniform_rows
}

/// What one frame draws, and how: the snapshot, its model, the view, the
/// line width and the colours. Each method adds one layer of shapes.
struct Drawn<'a> {
    snapshot: &'a SimSnapshot,
    model: &'a Model,
    view: &'a ViewSettings,
    /// The boids drawn (the snapshot's, at most the model's).
    n: usize,
    /// One pixel in world units.
    pixel_in_world: f32,
    /// The width of outlines and trails: 1.5 pixels, in world units.
    line: f32,
    palette: Palette,
    placed: Placed,
}

/// The obstacles (o_k1, o_k2, ro_k) and walls where they are at the frame's time.
struct Placed {
    obstacles: Vec<[f64; 3]>,
    walls: Vec<[f64; 5]>,
}

/// A position in render coordinates.
fn v2(x: f64, y: f64) -> Vec2 {
    Vec2::new(x as f32, y as f32)
}

impl Drawn<'_> {
    /// Boid `i`'s colour: its flock's family with several flocks, the
    /// leader's or its own follower colour with one.
    fn color_of(&self, i: usize) -> [u8; 3] {
        let model = self.model;
        if model.flock_count() > 1 {
            self.palette
                .boid_in_flock(i, model.flock_index(i), model.is_leader(i))
        } else {
            self.palette.boid_led_by(i, model.leader)
        }
    }

    /// The boids drawn with their indices.
    fn boids(&self) -> impl Iterator<Item = (usize, &BoidSnapshot)> {
        self.snapshot.frame.boids.iter().take(self.n).enumerate()
    }

    /// Disks and walls where they are now, with their outlines and avoidance
    /// rings, after the moving ones' paths.
    fn obstacles(&self, shapes: &mut Vec<ShapeInstance>) {
        let (model, palette, line) = (self.model, &self.palette, self.line);
        let now = self.snapshot.frame.sim_time_secs;
        moving_obstacle_paths(shapes, model, now, line, palette);
        for (obstacle, ring_radius) in self.placed.obstacles.iter().zip(&model.obstacle_rings) {
            let center = v2(obstacle[0], obstacle[1]);
            let radius = obstacle[2] as f32;
            shapes.push(disk(
                center,
                radius,
                linear_rgba(palette.obstacle_fill, 1.0),
            ));
            shapes.push(ring(center, radius, line, linear_rgba(palette.ink, 1.0)));
            // The avoidance ring ro_k + r_v: the domain's outline around the disk.
            shapes.push(ring(
                center,
                *ring_radius as f32,
                line,
                linear_rgba(palette.ink, 0.6),
            ));
        }
        for (wall, ring_radius) in self.placed.walls.iter().zip(&model.wall_rings) {
            // A capsule: the segment thickened by h, its outline, and the avoidance ring h + r_v.
            let ends = [v2(wall[0], wall[1]), v2(wall[2], wall[3])];
            let half_thickness = wall[4] as f32;
            capsule(
                shapes,
                ends,
                half_thickness,
                linear_rgba(palette.obstacle_fill, 1.0),
            );
            let ink = linear_rgba(palette.ink, 1.0);
            capsule_outline(shapes, ends, half_thickness, line, ink);
            let faint = linear_rgba(palette.ink, 0.6);
            capsule_outline(shapes, ends, *ring_radius as f32, line, faint);
        }
    }

    /// The domain's outline for one boid's field: 2 r_v around every other boid.
    fn domain_outline(&self, shapes: &mut Vec<ShapeInstance>) {
        let (FieldMode::Boid(selected), Outside::Tint) = (self.view.field, self.view.outside)
        else {
            return;
        };
        let radius = 2.0 * self.model.protective_radius as f32;
        let color = linear_rgba(self.palette.ink, 0.35);
        for (_, boid) in self.boids().filter(|(i, _)| *i != selected) {
            let center = v2(boid.state.x, boid.state.y);
            shapes.push(ring(center, radius, 0.8 * self.line, color));
        }
    }

    /// Each flock's target, filled and outlined.
    fn targets(&self, shapes: &mut Vec<ShapeInstance>) {
        let model = self.model;
        for head in &model.flocks {
            let target = v2(head.target[0], head.target[1]);
            let radius = head.target_radius as f32;
            shapes.push(disk(target, radius, linear_rgba([255, 70, 70], 0.35)));
            shapes.push(ring(
                target,
                radius,
                self.line,
                linear_rgba([230, 50, 50], 1.0),
            ));
        }
    }

    /// The trails; then the future a branch abandoned, and what was recorded
    /// ahead of a scrubbed state when no prediction draws it, both faint.
    fn trails(&self, shapes: &mut Vec<ShapeInstance>, trails: &Trails, overlay: &PathOverlay<'_>) {
        if !self.view.trails {
            return;
        }
        let line = self.line;
        for i in 0..self.n {
            let points: Vec<&Vec2> = trails.points(i).collect();
            let color = linear_rgba(self.color_of(i), 0.55);
            for pair in points.windows(2) {
                shapes.push(world_segment(*pair[0], *pair[1], line, color));
            }
        }
        let faint = linear_rgba(self.palette.ink, 0.16);
        for i in 0..self.n {
            for pair in trails.abandoned(i).windows(2) {
                shapes.push(world_segment(pair[0], pair[1], line, faint));
            }
            if overlay.prediction.is_none() || !self.view.predicted_paths {
                let ahead: Vec<&Vec2> = trails.ahead(i).collect();
                for pair in ahead.windows(2) {
                    shapes.push(world_segment(*pair[0], *pair[1], line, faint));
                }
            }
        }
    }

    /// The pinned run (A, dimmed) and the prediction (B), with their markers.
    fn overlay(&self, shapes: &mut Vec<ShapeInstance>, overlay: &PathOverlay<'_>) {
        if !self.view.predicted_paths {
            return;
        }
        let pixel = self.pixel_in_world;
        if let Some(pinned) = overlay.pinned {
            let color = |_: usize, _: f32| linear_rgba(marker_colors::PINNED, 0.35);
            predicted_paths(shapes, pinned, pinned.start_secs, pixel, &color);
            markers(shapes, pinned, pinned.start_secs, pixel, 0.45);
        }
        if let Some(prediction) = overlay.prediction {
            let now = self.snapshot.frame.sim_time_secs;
            let color = |i: usize, age: f32| linear_rgba(self.color_of(i), 0.75 - 0.6 * age);
            predicted_paths(shapes, prediction, now, pixel, &color);
            markers(shapes, prediction, now, pixel, 1.0);
        }
    }

    /// Each follower's line to its ghost target, and the target's ring.
    fn ghost_targets(&self, shapes: &mut Vec<ShapeInstance>) {
        if !self.view.ghost_targets {
            return;
        }
        for (i, boid) in self.boids() {
            if self.model.is_leader(i) {
                continue;
            }
            let position = v2(boid.state.x, boid.state.y);
            let ghost = v2(boid.target[0], boid.target[1]);
            let color = self.color_of(i);
            shapes.push(world_segment(
                position,
                ghost,
                0.8 * self.line,
                linear_rgba(color, 0.45),
            ));
            shapes.push(ring(ghost, 0.3, self.line, linear_rgba(color, 0.95)));
        }
    }

    /// The scene editor's handles over everything: each start (a ring of
    /// r_v in the boid's colour), its heading (a line to a dot 2 r_v ahead),
    /// and each follower's ghost slot at the start (a small square ring).
    fn editor_handles(&self, shapes: &mut Vec<ShapeInstance>) {
        if !self.view.scene_handles {
            return;
        }
        let Some(scenario) = &self.snapshot.values.scenario_in_force() else {
            return;
        };
        let r = self.model.protective_radius;
        // Each disk's velocity arrow (a dot at its centre when at rest).
        let ink = linear_rgba(self.palette.ink, 0.9);
        for (k, obstacle) in scenario.params.obstacles.iter().enumerate() {
            let Some(tip) = crate::sim::scene_edit::velocity_handle(scenario, k) else {
                continue;
            };
            let (centre, tip) = (v2(obstacle.x, obstacle.y), v2(tip[0], tip[1]));
            if tip != centre {
                shapes.push(world_segment(centre, tip, 1.5 * self.line, ink));
            }
            shapes.push(disk(tip, 4.0 * self.pixel_in_world, ink));
        }
        let handles = crate::sim::scene_edit::handles(scenario, &self.model.offsets, r);
        for (i, start) in handles.starts.iter().enumerate() {
            let color = linear_rgba(self.color_of(i), 1.0);
            let start = v2(start[0], start[1]);
            shapes.push(ring(start, r as f32, 1.2 * self.line, color));
            if let Some(tip) = handles.headings.get(i) {
                let tip = v2(tip[0], tip[1]);
                shapes.push(world_segment(start, tip, self.line, color));
                shapes.push(disk(tip, 5.0 * self.pixel_in_world, color));
            }
            if let Some(Some(slot)) = handles.slots.get(i) {
                let slot = v2(slot[0], slot[1]);
                shapes.push(ring(slot, 6.0 * self.pixel_in_world, self.line, color));
                shapes.push(disk(slot, 2.0 * self.pixel_in_world, color));
            }
        }
    }

    /// The robots to scale, with their protective circles and the highlight.
    fn robots(&self, shapes: &mut Vec<ShapeInstance>) {
        let (model, line) = (self.model, self.line);
        // Every robot has the same size on screen: with or without its wheels alike.
        let detailed = model.boid_count <= ROBOT_DETAIL_MAX_FLOCK
            || model.l1 as f32 >= ROBOT_DETAIL_PX * self.pixel_in_world;
        for (i, boid) in self.boids() {
            let position = v2(boid.state.x, boid.state.y);
            if !position.is_finite() || !boid.state.theta.is_finite() {
                continue;
            }
            let protective = model.protective_radius as f32;
            if self.view.protective_circles {
                // The r_v disk the paper protects, as a thin circle.
                let color = linear_rgba(self.palette.ink, 0.5);
                shapes.push(ring(position, protective, 0.8 * line, color));
            }
            if self.view.highlighted == Some(i) {
                let color = linear_rgba([255, 230, 0], 1.0);
                shapes.push(ring(position, protective + 2.0 * line, 2.0 * line, color));
            }
            let robot = Robot {
                center: position,
                theta: boid.state.theta as f32,
                steering: steering_angle(boid.state.v, boid.state.omega, model.l1),
                l1: model.l1 as f32,
                l2: model.l2 as f32,
            };
            let leads = model.is_leader(i);
            let all = robot.shapes(self.color_of(i), leads, &self.palette, self.pixel_in_world);
            if detailed {
                shapes.extend(all);
            } else {
                shapes.extend(Robot::SMALL.map(|k| all[k]));
            }
        }
    }

    /// Each boid's number, up and to the right of it, clear of its body.
    fn labels(&self, texts: &mut Vec<TextRun>, size: Vec2, (ndc_scale, ndc_offset): (Vec2, Vec2)) {
        let model = self.model;
        let px = text_pixels(size.y);
        for (i, boid) in self.boids() {
            let position = v2(boid.state.x, boid.state.y);
            if !position.is_finite() {
                continue;
            }
            let reach = 0.5 * (model.l1.hypot(model.l2) as f32) + 2.0 * self.pixel_in_world;
            let anchor = position + Vec2::splat(reach * std::f32::consts::FRAC_1_SQRT_2);
            let ndc = anchor * ndc_scale + ndc_offset;
            let pixel = Vec2::new((ndc.x + 1.0) * 0.5 * size.x, (1.0 - ndc.y) * 0.5 * size.y);
            texts.push(TextRun {
                text: format!("{}", i + 1),
                px,
                at: [pixel.x, pixel.y - 0.5 * px],
                align: Align::Left,
                color: linear_rgba(self.color_of(i), 1.0),
                backdrop: Some(linear_rgba(self.palette.label_backdrop, 0.55)),
            });
        }
    }

    /// The simulated time at the top left.
    fn timestamp(&self, texts: &mut Vec<TextRun>, size: Vec2) {
        let px = text_pixels(size.y);
        let time = self.snapshot.frame.sim_time_secs + self.view.timestamp_offset_secs;
        texts.push(TextRun {
            text: format!("t = {time:.1} s"),
            px,
            at: [(0.6 * px).round(), (1.1 * px).round()],
            align: Align::Left,
            color: linear_rgba(self.palette.text, 1.0),
            backdrop: Some(linear_rgba(self.palette.label_backdrop, 0.55)),
        });
    }
}
