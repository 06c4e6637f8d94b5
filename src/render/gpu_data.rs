//! `#[repr(C)]` GPU structs, padded to WGSL's layout rules by hand (no
//! `Vec3A`/`Mat3A`); `tests/shaders.rs` checks them against naga's layouts.

use bytemuck::{Pod, Zeroable};

/// Heat-map uniforms. Keep in sync with shaders/heatmap.wgsl (`FieldParams`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct FieldParams {
    /// world = ndc · xy + zw.
    pub world_from_ndc: [f32; 4],
    /// Target width, height in pixels; unused; unused.
    pub viewport: [f32; 4],
    /// Boid count, obstacle count, mode (0 off, 1 boid, 2 flock), selected boid.
    pub counts: [u32; 4],
    /// Attraction (0 log, 1 quadratic), contours (0/1), factorised gains (0/1), unused.
    pub flags: [u32; 4],
    /// 4 r_v², log10 of the colour range's low end, of its high end, contour lines per decade.
    pub limits: [f32; 4],
}

/// A boid for the heat map. Keep in sync with shaders/heatmap.wgsl (`FieldBoid`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct FieldBoid {
    /// Position (x_i, y_i).
    pub position: [f32; 2],
    /// Its (ghost) target (t_i1, t_i2).
    pub target: [f32; 2],
}

/// Per-boid gains for the heat map. Keep in sync with shaders/heatmap.wgsl (`FieldGains`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct FieldGains {
    /// α_i when every α row is uniform.
    pub alpha: f32,
    /// β_i when every β row is uniform.
    pub beta: f32,
    /// γ_i1/U_i1(0) + γ_i2/U_i2(0).
    pub constant: f32,
    /// Padding to 16 bytes.
    pub pad: f32,
}

/// An obstacle for the heat map. Keep in sync with shaders/heatmap.wgsl (`FieldObstacle`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct FieldObstacle {
    /// Centre (o_k1, o_k2).
    pub center: [f32; 2],
    /// (ro_k + r_v)².
    pub ring2: f32,
    /// Padding to 16 bytes.
    pub pad: f32,
}

/// Shape uniforms. Keep in sync with shaders/shapes.wgsl (`ShapeGlobals`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ShapeGlobals {
    /// ndc = world · xy + zw.
    pub ndc_from_world: [f32; 4],
    /// Target width, height in pixels; unused; unused.
    pub viewport: [f32; 4],
}

/// One instanced shape. Keep in sync with shaders/shapes.wgsl (`Instance`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ShapeInstance {
    /// Centre (world units, or pixels from the top left).
    pub center: [f32; 2],
    /// Half extents (a disk's or ring's radius in x).
    pub half_size: [f32; 2],
    /// (cos, sin) of the rotation.
    pub rotation: [f32; 2],
    /// Linear RGBA, premultiplied later by coverage.
    pub color: [f32; 4],
    /// Kind, space, glyph bits, unused.
    pub kind: [u32; 4],
    /// Ring thickness, unused…
    pub extra: [f32; 4],
}

/// Shape kinds. Keep in sync with shaders/shapes.wgsl (`KIND_*`).
pub mod kind {
    /// Filled rectangle.
    pub const RECT: u32 = 0;
    /// Filled disk.
    pub const DISK: u32 = 1;
    /// Ring of `extra[0]` thickness inside radius `half_size.x`.
    pub const RING: u32 = 2;
    /// 3×5 bitmap glyph.
    pub const GLYPH: u32 = 3;
    /// The colour bar's gradient.
    pub const COLORBAR: u32 = 4;
}

/// Coordinate spaces of shapes.
pub mod space {
    /// World units through the camera.
    pub const WORLD: u32 = 0;
    /// Pixels from the top left of the target.
    pub const PIXELS: u32 = 1;
}
