// The potential-field heat map: a full-screen triangle whose fragment shader
// evaluates, per pixel, what a boid would feel there at rest with θ = t_i3:
//   F_i(p) = H_N(p − t_i) + G_i(p) (Σ_k α_ik/W_ik(p) + Σ_{j≠i} β_ij/V_ij(p) + Σ_s γ_is/U_is(0)).
// Modes: one boid's field (fs_boid), the flock's, the minimum over boids (fs_flock);
// with the heat map off no pass runs and the scene pass clears to the background.
// Keep in sync with src/render/gpu_data.rs (FieldParams, FieldBoid, FieldGains, FieldObstacle)
// and with the CPU twin in src/sim/potential.rs (field_at, flock_field_at).

struct FieldParams {
    // world = ndc * world_from_ndc.xy + world_from_ndc.zw
    world_from_ndc: vec4<f32>,
    // width, height of the target in pixels; unused; unused
    viewport: vec4<f32>,
    // boid count, obstacle count, mode (0 off, 1 boid, 2 flock), selected boid
    counts: vec4<u32>,
    // attraction (0 log, 1 quadratic), contours (0/1), factorised gains (0/1), unused
    flags: vec4<u32>,
    // 4 r_v², log10 of the low end of the colour range, log10 of the high end, contour lines per decade
    limits: vec4<f32>,
}

struct FieldBoid {
    position: vec2<f32>,
    target_pos: vec2<f32>,
}

struct FieldGains {
    // α_i and β_i when every row is uniform (factorised), else unused.
    alpha: f32,
    beta: f32,
    // γ_i1/U_i1(0) + γ_i2/U_i2(0): the speed-limit terms at rest.
    constant: f32,
    pad: f32,
}

struct FieldObstacle {
    center: vec2<f32>,
    // (ro_k + r_v)²
    ring2: f32,
    pad: f32,
}

@group(0) @binding(0) var<uniform> params: FieldParams;
@group(0) @binding(1) var<storage, read> boids: array<FieldBoid>;
@group(0) @binding(2) var<storage, read> gains: array<FieldGains>;
@group(0) @binding(3) var<storage, read> obstacles: array<FieldObstacle>;
// α_ik at i * m + k, then β_ij at n * m + i * n + j (read when the gains are not factorised).
// One buffer: downlevel adapters allow 4 storage buffers per stage.
@group(0) @binding(4) var<storage, read> tables: array<f32>;

// The value of fs_raw outside the domain of L.
const OUTSIDE: f32 = -1.0;

struct VertexOutput {
    @builtin(position) position: vec4<f32>,
}

@vertex
fn vs_main(@builtin(vertex_index) vertex_index: u32) -> VertexOutput {
    // A triangle that covers the screen: (-1,-1), (3,-1), (-1,3).
    let x = f32((vertex_index << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(vertex_index & 2u) * 2.0 - 1.0;
    var out: VertexOutput;
    out.position = vec4<f32>(x, y, 0.0, 1.0);
    return out;
}

fn world_of(frag: vec4<f32>) -> vec2<f32> {
    let ndc = vec2<f32>(frag.x / params.viewport.x * 2.0 - 1.0, 1.0 - frag.y / params.viewport.y * 2.0);
    return ndc * params.world_from_ndc.xy + params.world_from_ndc.zw;
}

// The attraction H_N(h) and dH_N/dh.
fn attraction_of(h: f32) -> vec2<f32> {
    if params.flags.x == 0u {
        return vec2<f32>(0.5 * log(1.0 + h), 0.5 / (1.0 + h));
    }
    return vec2<f32>(0.5 * h, 0.5);
}

// The field and its gradient (value, ∂/∂x, ∂/∂y); the gradient sizes the
// contour lines exactly (screen-space derivatives break along triangle edges
// on some rasterizers, e.g. llvmpipe).
struct Field {
    value: f32,
    gradient: vec2<f32>,
    inside: bool,
}

fn outside() -> Field {
    return Field(OUTSIDE, vec2<f32>(0.0), false);
}

// Boid i's field at p, outside inside an obstacle's ring or another boid's ring.
fn field_of(i: u32, p: vec2<f32>) -> Field {
    let n = params.counts.x;
    let m = params.counts.y;
    let d = p - boids[i].target_pos;
    let h = dot(d, d);
    var repulsion = gains[i].constant;
    var repulsion_gradient = vec2<f32>(0.0);
    for (var k = 0u; k < m; k++) {
        let q = p - obstacles[k].center;
        let w = 0.5 * (dot(q, q) - obstacles[k].ring2);
        if w <= 0.0 {
            return outside();
        }
        var alpha = 0.0;
        if params.flags.z != 0u {
            alpha = gains[i].alpha;
        } else {
            alpha = tables[i * m + k];
        }
        repulsion += alpha / w;
        repulsion_gradient -= alpha / (w * w) * q;
    }
    for (var j = 0u; j < n; j++) {
        if j == i {
            continue;
        }
        let q = p - boids[j].position;
        let v = 0.5 * (dot(q, q) - params.limits.x);
        if v <= 0.0 {
            return outside();
        }
        var beta = 0.0;
        if params.flags.z != 0u {
            beta = gains[i].beta;
        } else {
            beta = tables[n * m + i * n + j];
        }
        repulsion += beta / v;
        repulsion_gradient -= beta / (v * v) * q;
    }
    let a = attraction_of(h);
    let g = 0.5 * h;
    return Field(a.x + g * repulsion, 2.0 * a.y * d + d * repulsion + g * repulsion_gradient, true);
}

// The flock's field: the minimum over boids, outside inside any ring.
// With row-uniform gains the sums factor: O(n + m) per pixel instead of O(n (n + m)).
fn flock_field(p: vec2<f32>) -> Field {
    let n = params.counts.x;
    let m = params.counts.y;
    var best = Field(3.4e38, vec2<f32>(0.0), true);
    if params.flags.z == 0u {
        for (var i = 0u; i < n; i++) {
            let q = p - boids[i].position;
            if dot(q, q) <= params.limits.x {
                return outside();
            }
        }
        for (var i = 0u; i < n; i++) {
            let f = field_of(i, p);
            if !f.inside {
                return outside();
            }
            if f.value < best.value {
                best = f;
            }
        }
        return best;
    }
    var obstacle_sum = 0.0;
    var obstacle_gradient = vec2<f32>(0.0);
    for (var k = 0u; k < m; k++) {
        let q = p - obstacles[k].center;
        let w = 0.5 * (dot(q, q) - obstacles[k].ring2);
        if w <= 0.0 {
            return outside();
        }
        obstacle_sum += 1.0 / w;
        obstacle_gradient -= q / (w * w);
    }
    var boid_sum = 0.0;
    var boid_gradient = vec2<f32>(0.0);
    for (var j = 0u; j < n; j++) {
        let q = p - boids[j].position;
        let v = 0.5 * (dot(q, q) - params.limits.x);
        if v <= 0.0 {
            return outside();
        }
        boid_sum += 1.0 / v;
        boid_gradient -= q / (v * v);
    }
    for (var i = 0u; i < n; i++) {
        let d = p - boids[i].target_pos;
        let h = dot(d, d);
        let q = p - boids[i].position;
        let own_v = 0.5 * (dot(q, q) - params.limits.x);
        let others = boid_sum - 1.0 / own_v;
        let others_gradient = boid_gradient + q / (own_v * own_v);
        let repulsion = gains[i].alpha * obstacle_sum + gains[i].beta * others + gains[i].constant;
        let a = attraction_of(h);
        let g = 0.5 * h;
        let value = a.x + g * repulsion;
        if value < best.value {
            let repulsion_gradient = gains[i].alpha * obstacle_gradient + gains[i].beta * others_gradient;
            best = Field(value, 2.0 * a.y * d + d * repulsion + g * repulsion_gradient, true);
        }
    }
    return best;
}

fn boid_field_at_pixel(frag: vec4<f32>) -> Field {
    return field_of(min(params.counts.w, params.counts.x - 1u), world_of(frag));
}

fn flock_field_at_pixel(frag: vec4<f32>) -> Field {
    return flock_field(world_of(frag));
}

// Colour of a pixel from its field value. The entry points are specialised per
// mode (one pipeline each): llvmpipe runs both sides of a branch on a
// uniform, so a shader holding both modes costs their sum.
fn shade(field: Field, position: vec4<f32>) -> vec4<f32> {
    if !field.inside {
        // Outside the domain of L: saturated magenta stripes, which no colormap value takes.
        let stripe = fract((position.x + position.y) / 12.0) < 0.5;
        let magenta = select(vec3<f32>(0.55, 0.0, 0.43), vec3<f32>(1.0, 0.0, 0.78), stripe);
        return vec4<f32>(srgb_to_linear(magenta), 1.0);
    }
    let f = field.value;
    let decades = log(max(f, 1e-30)) / log(10.0);
    let t = (decades - params.limits.y) / (params.limits.z - params.limits.y);
    var color = viridis_srgb(t);
    if params.flags.y != 0u {
        // Iso-contours at `limits.w` levels per decade, one pixel wide.
        let c = decades * params.limits.w;
        let distance = abs(fract(c + 0.5) - 0.5);
        // |∇c| times the size of a pixel in world units.
        let pixel = 2.0 * params.world_from_ndc.y / params.viewport.y;
        let width = max(params.limits.w * length(field.gradient) / (max(f, 1e-30) * log(10.0)) * pixel, 1e-6);
        let line = 1.0 - smoothstep(0.5 * width, 1.5 * width, distance);
        color = mix(color, color * 0.45, line);
    }
    return vec4<f32>(srgb_to_linear(color), 1.0);
}

// The field felt by one boid (mode 1).
@fragment
fn fs_boid(in: VertexOutput) -> @location(0) vec4<f32> {
    return shade(boid_field_at_pixel(in.position), in.position);
}

// The flock's field (mode 2).
@fragment
fn fs_flock(in: VertexOutput) -> @location(0) vec4<f32> {
    return shade(flock_field_at_pixel(in.position), in.position);
}

// The raw field value (OUTSIDE outside the domain), for tests against the CPU twin.
@fragment
fn fs_raw_boid(in: VertexOutput) -> @location(0) vec4<f32> {
    let field = boid_field_at_pixel(in.position);
    return vec4<f32>(select(OUTSIDE, field.value, field.inside), 0.0, 0.0, 1.0);
}

@fragment
fn fs_raw_flock(in: VertexOutput) -> @location(0) vec4<f32> {
    let field = flock_field_at_pixel(in.position);
    return vec4<f32>(select(OUTSIDE, field.value, field.inside), 0.0, 0.0, 1.0);
}
