//! What one frame uploads: the heat map's data, the shapes and the text.

use crate::render::gpu_data::{
    FieldBoid, FieldObstacle, FieldParams, FieldPipelineKey, FieldWall, ShapeGlobals, ShapeInstance,
};
use crate::render::text::TextRun;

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
    /// Heat-map walls.
    pub field_walls: Vec<FieldWall>,
    /// The α_ik table (n × m), the β_ij table (n × n) and the α_wall,ik table
    /// (n × walls), or one 0 when the per-boid gains say everything.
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
    /// The pixels (x, y, width, height) where the scene shows, when opaque
    /// panels cover the rest (the window): the heat map is drawn there only.
    /// `None`: the whole target.
    pub field_area: Option<[u32; 4]>,
    /// Show the heat map an earlier frame of this view drew (kept, coarse:
    /// `field_scale` > 1) instead of drawing it again: the window draws a
    /// large flock's field on every k-th frame only, and says so.
    pub field_hold: bool,
}
