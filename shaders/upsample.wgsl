// The heat map drawn at a lower resolution, stretched over the target with
// bilinear filtering (the window's fallback below 30 frames/s).
// Keep in sync with src/render/upsample.rs.

struct UpsampleParams {
    // Target pixel → texture UV: uv = position.xy * uv_from_pixel.
    uv_from_pixel: vec2<f32>,
    padding: vec2<f32>,
}

@group(0) @binding(0) var<uniform> params: UpsampleParams;
@group(0) @binding(1) var field: texture_2d<f32>;
@group(0) @binding(2) var field_sampler: sampler;

@vertex
fn vs_main(@builtin(vertex_index) vertex_index: u32) -> @builtin(position) vec4<f32> {
    let x = f32((vertex_index << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(vertex_index & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

@fragment
fn fs_main(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return textureSample(field, field_sampler, position.xy * params.uv_from_pixel);
}
