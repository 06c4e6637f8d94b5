//! Wall segments: the minimum-distance barrier of a capsule.
//!
//! How it works: a wall k is the segment from a_k to b_k thickened by its
//! half-thickness h_k (a capsule). For a point p, c_k(p) is the nearest point
//! of the segment, a_k + τ (b_k − a_k) with τ the projection clamped to
//! [0, 1], and the barrier is
//!
//!   W_ik = ½ (|p − c_k(p)|² − (h_k + r_v)²),
//!
//! positive outside the wall's avoidance ring. Its gradient is ∂W_ik/∂p = p − c_k(p):
//! the squared distance to a closed convex set is C¹ with gradient
//! 2 (p − c(p)) everywhere, the end caps included (there c is the end point and
//! the gradient is radial). Only its second derivative jumps, across the two
//! lines τ = 0 and τ = 1 through the end points: a finite difference that
//! straddles one of them is only first order there. A wall of zero length is
//! a disk.

/// The nearest point of the segment `[ax, ay, bx, by, …]` to `p`.
#[inline]
pub fn nearest_point(wall: &[f64; 5], p: [f64; 2]) -> [f64; 2] {
    let [ax, ay, bx, by, _] = *wall;
    let (ux, uy) = (bx - ax, by - ay);
    let length2 = ux * ux + uy * uy;
    let tau = if length2 > 0.0 {
        (((p[0] - ax) * ux + (p[1] - ay) * uy) / length2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    [ax + tau * ux, ay + tau * uy]
}

/// (p − c(p)): the gradient of W at `p` and the offset from the wall.
#[inline]
pub fn offset(wall: &[f64; 5], p: [f64; 2]) -> [f64; 2] {
    let [cx, cy] = nearest_point(wall, p);
    [p[0] - cx, p[1] - cy]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_point_is_on_the_segment_or_its_end() {
        let wall = [0.0, 0.0, 10.0, 0.0, 0.5];
        assert_eq!(nearest_point(&wall, [3.0, 2.0]), [3.0, 0.0]);
        assert_eq!(nearest_point(&wall, [-3.0, 4.0]), [0.0, 0.0]);
        assert_eq!(nearest_point(&wall, [12.0, -1.0]), [10.0, 0.0]);
        assert_eq!(offset(&wall, [12.0, -1.0]), [2.0, -1.0]);
        let point = [0.0, 0.0, 0.0, 0.0, 0.5];
        assert_eq!(nearest_point(&point, [3.0, 4.0]), [0.0, 0.0]);
    }
}
