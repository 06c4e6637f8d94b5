//! `#[repr(C)]` GPU structs with named fields, padded to WGSL's layout rules by
//! hand (no `Vec3A`/`Mat3A`), and the codes the shaders compare against
//! (`AttractionCode`, `ShapeKind`, `Space`); `tests/gpu/shaders.rs` checks every
//! struct against naga's layout of its WGSL twin and every code against its
//! WGSL constant.

use bytemuck::{Pod, Zeroable};

/// Heat-map uniforms: only values that arithmetic reads. Everything that
/// steers the shader's control flow is a pipeline constant instead
/// ([`FieldPipelineKey`]; `render::heatmap` says why).
/// Keep in sync with shaders/heatmap.wgsl (`FieldParams`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct FieldParams {
    /// world = ndc · scale + offset: the scale.
    pub world_from_ndc_scale: [f32; 2],
    /// … and the offset.
    pub world_from_ndc_offset: [f32; 2],
    /// Target width and height in pixels.
    pub viewport_px: [f32; 2],
    /// (2 r_v)²: two boids' protective rings touch at this squared distance.
    pub boid_ring2: f32,
    /// Contour lines per decade of the field.
    pub contours_per_decade: f32,
    /// log10 of the colour range's low and high ends.
    pub log10_range: [f32; 2],
    /// Padding to WGSL's 16-byte struct size.
    pub padding: [f32; 2],
}

/// A boid for the heat map. Keep in sync with shaders/heatmap.wgsl (`FieldBoid`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct FieldBoid {
    /// Position (x_i, y_i).
    pub position: [f32; 2],
    /// Its (ghost) target (t_i1, t_i2).
    pub target: [f32; 2],
    /// α_i when every α row is uniform (factorised gains).
    pub alpha: f32,
    /// β_i when every β row is uniform.
    pub beta: f32,
    /// γ_i1/U_i1(0) + γ_i2/U_i2(0): the speed-limit terms at rest.
    pub speed_terms: f32,
    /// α_wall,i when every wall-gain row is uniform (factorised gains).
    pub alpha_wall: f32,
}

/// A wall for the heat map: the segment a–b and its avoidance ring.
/// Keep in sync with shaders/heatmap.wgsl (`FieldWall`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct FieldWall {
    /// One end a_k.
    pub a: [f32; 2],
    /// The other end b_k.
    pub b: [f32; 2],
    /// (h_k + r_v)².
    pub ring2: f32,
    /// Padding to WGSL's 8-byte alignment.
    pub padding: f32,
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
    pub padding: f32,
}

/// The attraction form as the heat-map shader's `ATTRACTION` constant.
/// Keep in sync with shaders/heatmap.wgsl (`ATTRACTION_*`; tests/gpu/shaders.rs checks).
#[repr(u32)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum AttractionCode {
    /// H_N = ½ ln(H + 1), the paper's printed form.
    Log = 0,
    /// H_N = H / 2.
    #[default]
    Quadratic = 1,
}

impl AttractionCode {
    /// The WGSL constant's name.
    pub const fn wgsl_name(self) -> &'static str {
        match self {
            Self::Log => "ATTRACTION_LOG",
            Self::Quadratic => "ATTRACTION_QUADRATIC",
        }
    }
}

/// Which fragment entry point draws the field.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FieldShader {
    /// One boid's field (`fs_boid`), of the boid `selected_boid` names.
    Boid,
    /// The minimum over the flock (`fs_flock`).
    Flock,
}

/// The pipeline constants of a heat-map pipeline: one pipeline per distinct
/// key, built when a frame first needs it. Keep in sync with the `override`
/// declarations of shaders/heatmap.wgsl (tests/gpu/shaders.rs checks the names).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FieldPipelineKey {
    /// The entry point.
    pub shader: FieldShader,
    /// `BOID_COUNT`: n.
    pub boid_count: u32,
    /// `OBSTACLE_COUNT`: m.
    pub obstacle_count: u32,
    /// `WALL_COUNT`: the walls.
    pub wall_count: u32,
    /// `ATTRACTION`.
    pub attraction: AttractionCode,
    /// `CONTOURS`: iso-contour lines.
    pub contours: bool,
    /// `FACTORISED_GAINS`: every α row and β row is uniform.
    pub factorised_gains: bool,
    /// `SELECTED_BOID`: the boid of [`FieldShader::Boid`] (0-based; 0 for the flock).
    pub selected_boid: u32,
    /// `COLORMAP`: the colour map (`Colormap as u32`, colormap.wgsl's `COLORMAP_*`).
    pub colormap: u32,
    /// `HATCH`: outside the domain of L as saturated stripes.
    pub hatch: bool,
    /// `PAPER`: the paper style (light tint outside, grey contours).
    pub paper: bool,
    /// `UNIFORM_SCENE`: the boids and obstacles fit the uniform copies
    /// ([`UNIFORM_BOIDS_MAX`], [`UNIFORM_OBSTACLES_MAX`]) and are read from them.
    pub uniform_scene: bool,
}

impl FieldPipelineKey {
    /// The field terms one pixel sums: a boid, disk or wall each, four per
    /// boid for the flock's field (it measured 3.5× the leader's at n = 1000);
    /// what [`crate::render::upsample::budget_scale`] weighs.
    pub fn terms_per_pixel(&self) -> usize {
        let terms = (self.boid_count + self.obstacle_count + self.wall_count) as usize;
        match self.shader {
            FieldShader::Boid => terms,
            FieldShader::Flock => 4 * terms,
        }
    }
}

/// Boids the heat map's uniform copy holds (heatmap.wgsl `UNIFORM_BOIDS_MAX`).
pub const UNIFORM_BOIDS_MAX: usize = 1024;
/// Obstacles the uniform copy holds (heatmap.wgsl `UNIFORM_OBSTACLES_MAX`).
pub const UNIFORM_OBSTACLES_MAX: usize = 256;

impl FieldPipelineKey {
    /// The `override` names of heatmap.wgsl with this key's values.
    pub fn constants(&self) -> [(&'static str, f64); 11] {
        [
            ("BOID_COUNT", f64::from(self.boid_count)),
            ("OBSTACLE_COUNT", f64::from(self.obstacle_count)),
            ("WALL_COUNT", f64::from(self.wall_count)),
            ("ATTRACTION", f64::from(self.attraction as u32)),
            ("CONTOURS", f64::from(u8::from(self.contours))),
            (
                "FACTORISED_GAINS",
                f64::from(u8::from(self.factorised_gains)),
            ),
            ("SELECTED_BOID", f64::from(self.selected_boid)),
            ("COLORMAP", f64::from(self.colormap)),
            ("HATCH", f64::from(u8::from(self.hatch))),
            ("PAPER", f64::from(u8::from(self.paper))),
            ("UNIFORM_SCENE", f64::from(u8::from(self.uniform_scene))),
        ]
    }
}

/// Shape uniforms. Keep in sync with shaders/shapes.wgsl (`ShapeGlobals`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ShapeGlobals {
    /// ndc = world · scale + offset: the scale.
    pub ndc_from_world_scale: [f32; 2],
    /// … and the offset.
    pub ndc_from_world_offset: [f32; 2],
    /// Target width and height in pixels.
    pub viewport_px: [f32; 2],
    /// Padding to WGSL's 16-byte struct size.
    pub padding: [f32; 2],
}

/// One instanced shape: a vertex buffer entry (`step_mode: Instance`).
/// Keep in sync with shaders/shapes.wgsl (`Instance`; tests/gpu/shaders.rs checks
/// every attribute's location, offset and format by name).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ShapeInstance {
    /// Centre (world units, or pixels from the top left).
    pub center: [f32; 2],
    /// Half extents (a disk's or ring's radius in x).
    pub half_size: [f32; 2],
    /// (cos, sin) of the rotation.
    pub rotation: [f32; 2],
    /// Linear RGBA with straight (not premultiplied) alpha; the shader
    /// multiplies the alpha by the shape's coverage.
    pub color: [f32; 4],
    /// What to draw: a [`ShapeKind`].
    pub shape: u32,
    /// Where `center` and `half_size` are measured: a [`Space`].
    pub space: u32,
    /// The kind's payload: the colour map of a colour bar, a text glyph's
    /// texel origin in the atlas (x | y << 16).
    pub payload: u32,
    /// A ring's thickness (the units of `half_size`).
    pub ring_thickness: f32,
}

impl ShapeInstance {
    /// An unrotated shape in pixel space (from the top left): the colour bar,
    /// text, the legend. `bits` is the kind's payload (0 if none).
    pub fn in_pixels(
        center: glam::Vec2,
        half_size: glam::Vec2,
        color: [f32; 4],
        shape: ShapeKind,
        bits: u32,
    ) -> Self {
        Self {
            center: center.to_array(),
            half_size: half_size.to_array(),
            rotation: [1.0, 0.0],
            color,
            shape: shape as u32,
            space: Space::Pixels as u32,
            payload: bits,
            ring_thickness: 0.0,
        }
    }
}

/// Vertex attributes of [`ShapeInstance`], by field name (shapes.wgsl's
/// `Instance` members carry the same names and locations).
pub const SHAPE_INSTANCE_ATTRIBUTES: [(&str, wgpu::VertexAttribute); 8] = {
    use std::mem::offset_of;
    const fn attribute(
        location: u32,
        offset: usize,
        format: wgpu::VertexFormat,
    ) -> wgpu::VertexAttribute {
        wgpu::VertexAttribute {
            format,
            offset: offset as u64,
            shader_location: location,
        }
    }
    use wgpu::VertexFormat::{Float32, Float32x2, Float32x4, Uint32};
    [
        (
            "center",
            attribute(0, offset_of!(ShapeInstance, center), Float32x2),
        ),
        (
            "half_size",
            attribute(1, offset_of!(ShapeInstance, half_size), Float32x2),
        ),
        (
            "rotation",
            attribute(2, offset_of!(ShapeInstance, rotation), Float32x2),
        ),
        (
            "color",
            attribute(3, offset_of!(ShapeInstance, color), Float32x4),
        ),
        (
            "shape",
            attribute(4, offset_of!(ShapeInstance, shape), Uint32),
        ),
        (
            "space",
            attribute(5, offset_of!(ShapeInstance, space), Uint32),
        ),
        (
            "payload",
            attribute(6, offset_of!(ShapeInstance, payload), Uint32),
        ),
        (
            "ring_thickness",
            attribute(7, offset_of!(ShapeInstance, ring_thickness), Float32),
        ),
    ]
};

/// What a [`ShapeInstance`] draws. Keep in sync with shaders/shapes.wgsl
/// (`KIND_*`; tests/gpu/shaders.rs checks the values).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeKind {
    /// Filled rectangle.
    Rect = 0,
    /// Filled disk.
    Disk = 1,
    /// Ring of `ring_thickness` inside radius `half_size.x`.
    Ring = 2,
    /// The colour bar's gradient (`payload`: the colour map).
    Colorbar = 3,
    /// A glyph of the text atlas (`payload`: its texel origin, x | y << 16).
    Text = 4,
}

impl ShapeKind {
    /// Every kind.
    pub const ALL: [Self; 5] = [
        Self::Rect,
        Self::Disk,
        Self::Ring,
        Self::Colorbar,
        Self::Text,
    ];

    /// The WGSL constant's name.
    pub const fn wgsl_name(self) -> &'static str {
        match self {
            Self::Rect => "KIND_RECT",
            Self::Disk => "KIND_DISK",
            Self::Ring => "KIND_RING",
            Self::Colorbar => "KIND_COLORBAR",
            Self::Text => "KIND_TEXT",
        }
    }
}

/// Where a shape's coordinates are measured. Keep in sync with
/// shaders/shapes.wgsl (`SPACE_*`; tests/gpu/shaders.rs checks the values).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Space {
    /// World units through the camera.
    World = 0,
    /// Pixels from the top left of the target.
    Pixels = 1,
}

impl Space {
    /// Every space.
    pub const ALL: [Self; 2] = [Self::World, Self::Pixels];

    /// The WGSL constant's name.
    pub const fn wgsl_name(self) -> &'static str {
        match self {
            Self::World => "SPACE_WORLD",
            Self::Pixels => "SPACE_PIXELS",
        }
    }
}
