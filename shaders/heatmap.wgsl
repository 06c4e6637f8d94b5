// The potential-field heat map: a full-screen triangle whose fragment shader
// evaluates, per pixel p, what boid i would feel there at rest with θ = t_i3
// (the paper's L (4.3) restricted to boid i's own terms):
//   F_i(p) = H_N(|p − t_i|²) + G_i(p) R_i(p),  G_i(p) = ½|p − t_i|²,
//   R_i(p) = Σ_k α_ik/W_k(p) + Σ_{j≠i} β_ij/V_j(p) + Σ_s γ_is/U_is(0).
// fs_boid draws one boid's F_i, fs_flock the minimum over boids (every valley).
// Which WGSL function is which Rust twin and which equation: src/render/heatmap.rs.
// Keep in sync with src/render/gpu_data.rs (FieldParams, FieldBoid, FieldObstacle,
// FieldWall, Attraction codes) and with the CPU twin in src/sim/potential.rs.

// Everything that steers control flow is a pipeline-overridable constant,
// never a uniform: Mesa 22.3's lavapipe recompiles (and leaks) a fragment
// shader at every draw whose branches or loop bounds read a uniform
// (src/render/heatmap.rs explains). Constant bounds also let the driver
// unroll the loops.
override BOID_COUNT: u32 = 1u;
override OBSTACLE_COUNT: u32 = 0u;
// Wall segments (the walls array); their gains α_wall,ik in the tables after
// α and β unless FACTORISED_GAINS.
override WALL_COUNT: u32 = 0u;
// ATTRACTION_LOG or ATTRACTION_QUADRATIC.
override ATTRACTION: u32 = 1u;
override CONTOURS: bool = true;
// Every α row and every β row is uniform: the gains come from FieldBoid, the
// sums are shared by all boids, and the tables are not read.
override FACTORISED_GAINS: bool = true;
// The boid whose field fs_boid draws (0-based).
override SELECTED_BOID: u32 = 0u;
// The colour map (COLORMAP_* of colormap.wgsl).
override COLORMAP: u32 = 0u;
// Outside the domain of L as saturated stripes (else a faint tint).
override HATCH: bool = false;
// The paper style: a light tint outside, grey contour lines.
override PAPER: bool = false;
// The boids and obstacles are read from the uniform copies (see uniform_boids).
override UNIFORM_SCENE: bool = false;

const ATTRACTION_LOG: u32 = 0u;
const ATTRACTION_QUADRATIC: u32 = 1u;

// What arithmetic reads; nothing here decides a branch.
struct FieldParams {
    // world = ndc * world_from_ndc_scale + world_from_ndc_offset
    world_from_ndc_scale: vec2<f32>,
    world_from_ndc_offset: vec2<f32>,
    // Width and height of the target in pixels.
    viewport_px: vec2<f32>,
    // (2 r_v)²: two boids' rings touch at this squared distance (V = 0).
    boid_ring2: f32,
    contours_per_decade: f32,
    // log10 of the colour range's ends.
    log10_range: vec2<f32>,
    padding: vec2<f32>,
}

struct FieldBoid {
    position: vec2<f32>,
    target_pos: vec2<f32>,
    // α_i and β_i when FACTORISED_GAINS, else unused.
    alpha: f32,
    beta: f32,
    // γ_i1/U_i1(0) + γ_i2/U_i2(0): the speed-limit terms at rest.
    speed_terms: f32,
    // α_wall,i when FACTORISED_GAINS, else unused.
    alpha_wall: f32,
}

struct FieldObstacle {
    center: vec2<f32>,
    // (ro_k + r_v)²
    ring2: f32,
    padding: f32,
}

struct FieldWall {
    a: vec2<f32>,
    b: vec2<f32>,
    // (h_k + r_v)²
    ring2: f32,
    padding: f32,
}

@group(0) @binding(0) var<uniform> params: FieldParams;
@group(0) @binding(1) var<storage, read> boids: array<FieldBoid>;
@group(0) @binding(2) var<storage, read> obstacles: array<FieldObstacle>;
// α_ik at i * m + k, then β_ij at n * m + i * n + j, then α_wall,ik at
// n * m + n * n + i * WALL_COUNT + k (read unless FACTORISED_GAINS).
@group(0) @binding(3) var<storage, read> tables: array<f32>;
// The same boids and obstacles in uniform memory, read instead of the
// storage arrays when they fit (UNIFORM_SCENE): lavapipe loads a storage
// array per pixel lane, a uniform once, which halves the field's cost there.
// A boid is split over two arrays of vec4 (a binding holds 16 KiB, the
// downlevel limit): uniform_places (position, target) and uniform_gains
// (α, β, speed terms, α_wall), so a thousand boids fit.
const UNIFORM_BOIDS_MAX: u32 = 1024u;
const UNIFORM_OBSTACLES_MAX: u32 = 256u;
@group(0) @binding(4) var<uniform> uniform_places: array<vec4<f32>, UNIFORM_BOIDS_MAX>;
@group(0) @binding(5) var<uniform> uniform_obstacles: array<FieldObstacle, UNIFORM_OBSTACLES_MAX>;
@group(0) @binding(6) var<storage, read> walls: array<FieldWall>;
@group(0) @binding(7) var<uniform> uniform_gains: array<vec4<f32>, UNIFORM_BOIDS_MAX>;

fn boid_position(j: u32) -> vec2<f32> {
    if UNIFORM_SCENE {
        return uniform_places[j].xy;
    }
    return boids[j].position;
}

fn boid_target(j: u32) -> vec2<f32> {
    if UNIFORM_SCENE {
        return uniform_places[j].zw;
    }
    return boids[j].target_pos;
}

// (alpha, beta, speed_terms, alpha_wall) of boid j.
fn boid_gains(j: u32) -> vec4<f32> {
    if UNIFORM_SCENE {
        return uniform_gains[j];
    }
    let b = boids[j];
    return vec4<f32>(b.alpha, b.beta, b.speed_terms, b.alpha_wall);
}

fn obstacle(k: u32) -> FieldObstacle {
    if UNIFORM_SCENE {
        return uniform_obstacles[k];
    }
    return obstacles[k];
}

// The value of fs_raw_* outside the domain of L.
const OUTSIDE: f32 = -1.0;
// "No boid": boid_terms skips nothing.
const NO_BOID: u32 = 0xffffffffu;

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
    let ndc = vec2<f32>(frag.x / params.viewport_px.x * 2.0 - 1.0, 1.0 - frag.y / params.viewport_px.y * 2.0);
    return ndc * params.world_from_ndc_scale + params.world_from_ndc_offset;
}

// The attraction H_N(h) and dH_N/dh (paper 3.1: ½ ln(h + 1), or the quadratic h/2).
fn attraction_of(h: f32) -> vec2<f32> {
    if ATTRACTION == ATTRACTION_LOG {
        return vec2<f32>(0.5 * log(1.0 + h), 0.5 / (1.0 + h));
    }
    return vec2<f32>(0.5 * h, 0.5);
}

// A sum of barrier terms Σ w/B(p) and its gradient; `inside` is false in a ring (B ≤ 0).
struct Sum {
    value: f32,
    gradient: vec2<f32>,
    inside: bool,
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

// Adds w/B and its gradient for the barrier B(p) = ½(|q|² − ring2), q = p − centre (3.3, 3.4).
fn add_barrier(sum: ptr<function, Sum>, q: vec2<f32>, ring2: f32, weight: f32) {
    let b = 0.5 * (dot(q, q) - ring2);
    if b <= 0.0 {
        (*sum).inside = false;
        return;
    }
    (*sum).value += weight / b;
    (*sum).gradient -= weight / (b * b) * q;
}

// Σ_k α_ik/W_k(p); with FACTORISED_GAINS the unweighted Σ_k 1/W_k (α_i multiplies it).
fn obstacle_terms(p: vec2<f32>, i: u32) -> Sum {
    var sum = Sum(0.0, vec2<f32>(0.0), true);
    for (var k = 0u; k < OBSTACLE_COUNT; k++) {
        var weight = 1.0;
        if !FACTORISED_GAINS {
            weight = tables[i * OBSTACLE_COUNT + k];
        }
        let o = obstacle(k);
        add_barrier(&sum, p - o.center, o.ring2, weight);
    }
    return sum;
}

// Σ_k α_wall,ik/W_wall,k(p), W = ½(|p − c_k(p)|² − (h_k + r_v)²) with c_k(p) the
// nearest point of segment k, ∂W/∂p = p − c_k(p); with FACTORISED_GAINS the
// unweighted sum. CPU twin: the wall loop of field_at and sim::wall::offset.
fn wall_terms(p: vec2<f32>, i: u32) -> Sum {
    var sum = Sum(0.0, vec2<f32>(0.0), true);
    for (var k = 0u; k < WALL_COUNT; k++) {
        let wall = walls[k];
        let a = wall.a;
        let u = wall.b - a;
        let length2 = dot(u, u);
        var tau = 0.0;
        if length2 > 0.0 {
            tau = clamp(dot(p - a, u) / length2, 0.0, 1.0);
        }
        var weight = 1.0;
        if !FACTORISED_GAINS {
            weight = tables[BOID_COUNT * (OBSTACLE_COUNT + BOID_COUNT) + i * WALL_COUNT + k];
        }
        add_barrier(&sum, p - (a + tau * u), wall.ring2, weight);
    }
    return sum;
}

// Σ_{j≠skip} β_ij/V_j(p), V_j(p) = ½(|p − p_j|² − (2 r_v)²); with
// FACTORISED_GAINS the unweighted sum (β_i multiplies it).
fn boid_terms(p: vec2<f32>, i: u32, skip: u32) -> Sum {
    var sum = Sum(0.0, vec2<f32>(0.0), true);
    for (var j = 0u; j < BOID_COUNT; j++) {
        if j == skip {
            continue;
        }
        var weight = 1.0;
        if !FACTORISED_GAINS {
            weight = tables[BOID_COUNT * OBSTACLE_COUNT + i * BOID_COUNT + j];
        }
        add_barrier(&sum, p - boid_position(j), params.boid_ring2, weight);
    }
    return sum;
}

// F_i(p) from the sums (the boids' exclude boid i's own ring).
fn boid_field(i: u32, p: vec2<f32>, obstacle_sum: Sum, wall_sum: Sum, boid_sum: Sum) -> Field {
    if !obstacle_sum.inside || !wall_sum.inside || !boid_sum.inside {
        return outside();
    }
    var alpha = 1.0;
    var beta = 1.0;
    var alpha_wall = 1.0;
    if FACTORISED_GAINS {
        alpha = boid_gains(i).x;
        beta = boid_gains(i).y;
        alpha_wall = boid_gains(i).w;
    }
    let d = p - boid_target(i);
    let h = dot(d, d);
    let repulsion = alpha * obstacle_sum.value + alpha_wall * wall_sum.value
        + beta * boid_sum.value + boid_gains(i).z;
    let repulsion_gradient = alpha * obstacle_sum.gradient + alpha_wall * wall_sum.gradient
        + beta * boid_sum.gradient;
    let a = attraction_of(h);
    let g = 0.5 * h;
    return Field(a.x + g * repulsion, 2.0 * a.y * d + d * repulsion + g * repulsion_gradient, true);
}

// Boid i's field at p: outside inside an obstacle's ring or another boid's ring.
// CPU twin: sim::potential::field_at.
fn field_of(i: u32, p: vec2<f32>) -> Field {
    return boid_field(i, p, obstacle_terms(p, i), wall_terms(p, i), boid_terms(p, i, i));
}

// The flock's field: the minimum over boids, outside inside any ring.
// CPU twin: sim::potential::flock_field_at. With FACTORISED_GAINS the sums
// are shared: O(n + m) per pixel instead of O(n (n + m)).
fn flock_field(p: vec2<f32>) -> Field {
    var best = Field(3.4e38, vec2<f32>(0.0), true);
    if !FACTORISED_GAINS {
        // Inside any boid's own ring is outside too (field_of skips its own).
        let all = boid_terms(p, 0u, NO_BOID);
        if !all.inside {
            return outside();
        }
        for (var i = 0u; i < BOID_COUNT; i++) {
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
    let obstacle_sum = obstacle_terms(p, 0u);
    let wall_sum = wall_terms(p, 0u);
    let all = boid_terms(p, 0u, NO_BOID);
    if !obstacle_sum.inside || !wall_sum.inside || !all.inside {
        return outside();
    }
    // The values first (no gradients), then the gradient of the smallest only:
    // the value of each boid is the same expression as in boid_field.
    var best_value = 3.4e38;
    var best_boid = 0u;
    for (var i = 0u; i < BOID_COUNT; i++) {
        // The others: every boid's term less boid i's own.
        let q = p - boid_position(i);
        let own = 0.5 * (dot(q, q) - params.boid_ring2);
        let others_value = all.value - 1.0 / own;
        let gains = boid_gains(i);
        let d = p - boid_target(i);
        let h = dot(d, d);
        let repulsion = gains.x * obstacle_sum.value + gains.w * wall_sum.value
            + gains.y * others_value + gains.z;
        let value = attraction_of(h).x + 0.5 * h * repulsion;
        if value < best_value {
            best_value = value;
            best_boid = i;
        }
    }
    let q = p - boid_position(best_boid);
    let own = 0.5 * (dot(q, q) - params.boid_ring2);
    let others = Sum(all.value - 1.0 / own, all.gradient + q / (own * own), true);
    best = boid_field(best_boid, p, obstacle_sum, wall_sum, others);
    return best;
}

fn boid_field_at_pixel(frag: vec4<f32>) -> Field {
    return field_of(SELECTED_BOID, world_of(frag));
}

fn flock_field_at_pixel(frag: vec4<f32>) -> Field {
    return flock_field(world_of(frag));
}

// Colour of a pixel from its field value. The entry points are specialised per
// mode (one pipeline each): llvmpipe runs both sides of a branch that it
// cannot resolve at compile time, so a shader holding both modes costs their sum.
fn shade(field: Field, position: vec4<f32>) -> vec4<f32> {
    if !field.inside {
        if HATCH {
            // Saturated magenta stripes, which no colormap value takes.
            let stripe = fract((position.x + position.y) / 12.0) < 0.5;
            let magenta = select(vec3<f32>(0.55, 0.0, 0.43), vec3<f32>(1.0, 0.0, 0.78), stripe);
            return vec4<f32>(srgb_to_linear(magenta), 1.0);
        }
        // A faint tint of the background (the shapes draw the rings' outlines).
        let tint = select(vec3<f32>(0.22, 0.21, 0.25), vec3<f32>(0.91, 0.89, 0.92), PAPER);
        return vec4<f32>(srgb_to_linear(tint), 1.0);
    }
    let f = field.value;
    let decades = log(max(f, 1e-30)) / log(10.0);
    let low = params.log10_range.x;
    let high = params.log10_range.y;
    let t = (decades - low) / (high - low);
    var color = colormap_srgb(COLORMAP, t);
    if CONTOURS {
        // Iso-contours at `contours_per_decade` levels per decade, one pixel wide.
        let c = decades * params.contours_per_decade;
        let distance = abs(fract(c + 0.5) - 0.5);
        // |∇c| times the size of a pixel in world units.
        let pixel = 2.0 * params.world_from_ndc_scale.y / params.viewport_px.y;
        let width = max(params.contours_per_decade * length(field.gradient) / (max(f, 1e-30) * log(10.0)) * pixel, 1e-6);
        let line = 1.0 - smoothstep(0.5 * width, 1.5 * width, distance);
        let ink = select(color * 0.45, vec3<f32>(0.35), PAPER);
        color = mix(color, ink, line);
    }
    return vec4<f32>(srgb_to_linear(color), 1.0);
}

// The field felt by one boid.
@fragment
fn fs_boid(in: VertexOutput) -> @location(0) vec4<f32> {
    return shade(boid_field_at_pixel(in.position), in.position);
}

// The flock's field.
@fragment
fn fs_flock(in: VertexOutput) -> @location(0) vec4<f32> {
    return shade(flock_field_at_pixel(in.position), in.position);
}

// The raw field value (OUTSIDE outside the domain), for tests against the CPU
// twin: its f32 bits as four bytes, little-endian, into an Rgba8Unorm target
// (k / 255 converts back to the byte k exactly).
fn raw(field: Field) -> vec4<f32> {
    let bits = bitcast<u32>(select(OUTSIDE, field.value, field.inside));
    let bytes = vec4<u32>(bits, bits >> 8u, bits >> 16u, bits >> 24u) & vec4<u32>(0xffu);
    return vec4<f32>(bytes) / 255.0;
}

@fragment
fn fs_raw_boid(in: VertexOutput) -> @location(0) vec4<f32> {
    return raw(boid_field_at_pixel(in.position));
}

@fragment
fn fs_raw_flock(in: VertexOutput) -> @location(0) vec4<f32> {
    return raw(flock_field_at_pixel(in.position));
}
