// Instanced shapes: one unit quad, one instance per shape. The fragment shader
// draws a rectangle, a disk, a ring or the colour bar from signed distances,
// anti-aliased over one pixel, and text glyphs from the atlas.
// Keep in sync with src/render/gpu_data.rs (ShapeInstance, ShapeGlobals).

struct ShapeGlobals {
    // ndc = world * ndc_from_world_scale + ndc_from_world_offset
    ndc_from_world_scale: vec2<f32>,
    ndc_from_world_offset: vec2<f32>,
    // Width and height of the target in pixels.
    viewport_px: vec2<f32>,
    padding: vec2<f32>,
}

@group(0) @binding(0) var<uniform> globals: ShapeGlobals;
// The text atlas (R8, coverage), read texel for texel (src/render/text.rs).
@group(0) @binding(1) var atlas: texture_2d<f32>;

const KIND_RECT: u32 = 0u;
const KIND_DISK: u32 = 1u;
const KIND_RING: u32 = 2u;
const KIND_COLORBAR: u32 = 3u;
const KIND_TEXT: u32 = 4u;
const SPACE_WORLD: u32 = 0u;
const SPACE_PIXELS: u32 = 1u;

struct Instance {
    @location(0) center: vec2<f32>,
    @location(1) half_size: vec2<f32>,
    @location(2) rotation: vec2<f32>,
    // Linear RGBA, straight alpha (multiplied by the coverage here).
    @location(3) color: vec4<f32>,
    // KIND_*
    @location(4) shape: u32,
    // SPACE_WORLD or SPACE_PIXELS (from the top left)
    @location(5) space: u32,
    // The kind's payload: a colour bar's colour map, a text glyph's atlas texel (x | y << 16)
    @location(6) payload: u32,
    // Same units as half_size.
    @location(7) ring_thickness: f32,
}

struct VertexOutput {
    @builtin(position) position: vec4<f32>,
    @location(0) local: vec2<f32>,
    @location(1) @interpolate(flat) half_size: vec2<f32>,
    @location(2) color: vec4<f32>,
    @location(3) @interpolate(flat) shape: u32,
    @location(4) @interpolate(flat) payload: u32,
    @location(5) @interpolate(flat) ring_thickness: f32,
}

@vertex
fn vs_main(@builtin(vertex_index) vertex_index: u32, instance: Instance) -> VertexOutput {
    // Two triangles of the quad [-1, 1]², from the vertex index alone.
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0),
    );
    let corner = corners[vertex_index % 6u];
    // One pixel of margin so the anti-aliased edge is not clipped.
    var pixel_in_units = 1.0;
    if instance.space == SPACE_WORLD {
        pixel_in_units = 2.0 / (globals.viewport_px.y * abs(globals.ndc_from_world_scale.y));
    }
    let padded = instance.half_size + vec2<f32>(pixel_in_units);
    let local = corner * padded;
    let r = instance.rotation;
    let offset = vec2<f32>(r.x * local.x - r.y * local.y, r.y * local.x + r.x * local.y);
    let p = instance.center + offset;
    var ndc: vec2<f32>;
    if instance.space == SPACE_WORLD {
        ndc = p * globals.ndc_from_world_scale + globals.ndc_from_world_offset;
    } else {
        ndc = vec2<f32>(p.x / globals.viewport_px.x * 2.0 - 1.0, 1.0 - p.y / globals.viewport_px.y * 2.0);
    }
    var out: VertexOutput;
    out.position = vec4<f32>(ndc, 0.0, 1.0);
    out.local = local;
    out.half_size = instance.half_size;
    out.color = instance.color;
    out.shape = instance.shape;
    out.payload = instance.payload;
    out.ring_thickness = instance.ring_thickness;
    return out;
}

fn coverage(distance: f32) -> f32 {
    // distance < 0 inside; one pixel of smoothing.
    let width = max(fwidth(distance), 1e-6);
    return clamp(0.5 - distance / width, 0.0, 1.0);
}

@fragment
fn fs_main(in: VertexOutput) -> @location(0) vec4<f32> {
    let kind = in.shape;
    var alpha = 0.0;
    var rgb = in.color.rgb;
    if kind == KIND_RECT {
        let q = abs(in.local) - in.half_size;
        alpha = coverage(max(q.x, q.y));
    } else if kind == KIND_DISK {
        alpha = coverage(length(in.local) - in.half_size.x);
    } else if kind == KIND_RING {
        let thickness = in.ring_thickness;
        alpha = coverage(abs(length(in.local) - in.half_size.x + 0.5 * thickness) - 0.5 * thickness);
    } else if kind == KIND_TEXT {
        // Pixel-aligned quads: local + half_size is the texel within the glyph.
        let inside = in.local + in.half_size;
        if any(inside < vec2<f32>(0.0)) || any(inside >= 2.0 * in.half_size) {
            discard;
        }
        let origin = vec2<u32>(in.payload & 0xffffu, in.payload >> 16u);
        let texel = vec2<i32>(origin) + vec2<i32>(floor(inside));
        alpha = textureLoad(atlas, texel, 0).r;
    } else if kind == KIND_COLORBAR {
        let q = abs(in.local) - in.half_size;
        alpha = coverage(max(q.x, q.y));
        // Bottom (local.y = +h in pixel space, y down) is the low end.
        let t = 0.5 - 0.5 * in.local.y / in.half_size.y;
        // payload holds the colour map (COLORMAP_*).
        rgb = srgb_to_linear(colormap_srgb(in.payload, t));
    }
    if alpha <= 0.0 {
        discard;
    }
    return vec4<f32>(rgb, in.color.a * alpha);
}
