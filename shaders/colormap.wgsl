// Colour helpers shared by the heat map and the shapes.
// Keep in sync with src/render/colormap.rs (Colormap, the tables).

const COLORMAP_VIRIDIS: u32 = 0u;
const COLORMAP_MAGMA: u32 = 1u;
const COLORMAP_INFERNO: u32 = 2u;
const COLORMAP_PAPER: u32 = 3u;

// Degree-6 polynomial fits in sRGB of matplotlib's viridis, magma and inferno
// (Matt Zucker's fits, CC0); c[0] is the constant term.
fn polynomial_srgb(c: array<vec3<f32>, 7>, t: f32) -> vec3<f32> {
    return clamp(c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * (c[5] + t * c[6]))))), vec3<f32>(0.0), vec3<f32>(1.0));
}

fn viridis_srgb(t_in: f32) -> vec3<f32> {
    return colormap_srgb(COLORMAP_VIRIDIS, t_in);
}

// The colour of t ∈ [0, 1] (clamped) in map `map` (COLORMAP_*), sRGB-encoded.
fn colormap_srgb(map: u32, t_in: f32) -> vec3<f32> {
    let t = clamp(t_in, 0.0, 1.0);
    if map == COLORMAP_MAGMA {
        return polynomial_srgb(array<vec3<f32>, 7>(
            vec3<f32>(-0.002136485053939582, -0.000749655052795221, -0.005386127855323933),
            vec3<f32>(0.2516605407371642, 0.6775232436837668, 2.494026599312351),
            vec3<f32>(8.353717279216625, -3.577719514958484, 0.3144679030132573),
            vec3<f32>(-27.66873308576866, 14.26473078096533, -13.64921318813922),
            vec3<f32>(52.17613981234068, -27.94360607168351, 12.94416944238394),
            vec3<f32>(-50.76852536473588, 29.04658282127291, 4.23415299384598),
            vec3<f32>(18.65570506591883, -11.48977351997711, -5.601961508734096),
        ), t);
    }
    if map == COLORMAP_INFERNO {
        return polynomial_srgb(array<vec3<f32>, 7>(
            vec3<f32>(0.0002189403691192265, 0.001651004631001012, -0.01948089843709184),
            vec3<f32>(0.1065134194856116, 0.5639564367884091, 3.932712388889277),
            vec3<f32>(11.60249308247187, -3.972853965665698, -15.9423941062914),
            vec3<f32>(-41.70399613139459, 17.43639888205313, 44.35414519872813),
            vec3<f32>(77.162935699427, -33.40235894210092, -81.80730925738993),
            vec3<f32>(-71.31942824499214, 32.62606426397723, 73.20951985803202),
            vec3<f32>(25.13112622477341, -12.24266895238567, -23.07032500287172),
        ), t);
    }
    if map == COLORMAP_PAPER {
        // Light greys for figures: valleys a little darker, white at the top.
        return vec3<f32>(0.80 + 0.20 * t);
    }
    return polynomial_srgb(array<vec3<f32>, 7>(
        vec3<f32>(0.2777273272234177, 0.005407344544966578, 0.3340998053353061),
        vec3<f32>(0.1050930431085774, 1.404613529898575, 1.384590162594685),
        vec3<f32>(-0.3308618287255563, 0.214847559468213, 0.09509516302823659),
        vec3<f32>(-4.634230498983486, -5.799100973351585, -19.33244095627987),
        vec3<f32>(6.228269936347081, 14.17993336680509, 56.69055260068105),
        vec3<f32>(4.776384997670288, -13.74514537774601, -65.35303263337234),
        vec3<f32>(-5.435455855934631, 4.645852612178535, 26.3124352495832),
    ), t);
}

// sRGB-encoded colour to linear (the targets are *Srgb: the hardware encodes on write).
fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let low = c / 12.92;
    let high = pow((c + vec3<f32>(0.055)) / 1.055, vec3<f32>(2.4));
    return select(high, low, c <= vec3<f32>(0.04045));
}
