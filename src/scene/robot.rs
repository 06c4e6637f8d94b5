//! The car-like robot of model (2.1) drawn to scale: body, four wheels, the front pair steered.

use glam::Vec2;

use crate::render::colormap::linear_rgba;
use crate::render::gpu_data::{ShapeInstance, ShapeKind, Space};
use crate::scene::*;

/// The largest steering angle drawn (rad): a car's front wheels turn about
/// 40° at most, and the picture should not suggest more.
pub const MAX_STEERING: f32 = 0.7;

/// The steering angle φ of the front wheels that the state implies.
///
/// Model (2.1) moves (x, y), the middle of the body, as
/// ẋ = v cos θ − (l_1/2) ω sin θ, ẏ = v sin θ + (l_1/2) ω cos θ: that is the
/// midpoint of a body whose rear axle moves at v along θ (it sits l_1/2
/// behind). A car-like (bicycle) robot with wheelbase l_1 and its front wheels
/// turned by φ turns at θ̇ = v tan φ / l_1, and θ̇ = ω, so tan φ = l_1 ω / v.
/// At v = 0 a turn needs φ = ±90°; the drawing clamps to ±[`MAX_STEERING`].
pub fn steering_angle(v: f64, omega: f64, l1: f64) -> f32 {
    let turn = l1 * omega;
    let phi = if v.abs() < 1e-12 {
        if turn == 0.0 {
            0.0
        } else {
            std::f64::consts::FRAC_PI_2.copysign(turn)
        }
    } else {
        (turn / v).atan()
    };
    if phi.is_finite() {
        (phi as f32).clamp(-MAX_STEERING, MAX_STEERING)
    } else {
        0.0
    }
}

/// In a flock of more than [`ROBOT_DETAIL_MAX_FLOCK`] boids, a robot whose
/// wheelbase is below this on screen (pixels) is drawn as its outline, body
/// and windscreen only: its wheels would be a pixel or two, and a thousand
/// robots' eight wheel quads each cost a CPU rasterizer half the frame
/// (`render swarm-1000 --field off` at 920×690: 25.8 → 14.9 ms a frame).
pub const ROBOT_DETAIL_PX: f32 = 12.0;
/// Flocks up to this size keep every robot's wheels at any zoom (ten robots'
/// wheels cost nothing, and the paper's pictures show them).
pub const ROBOT_DETAIL_MAX_FLOCK: usize = 200;

/// One car-like robot to scale: its body l_1 long (the axle distance) and
/// l_2 wide (the axle length), a wheel at each end of both axles, the front
/// pair turned by the steering angle.
#[derive(Clone, Copy, Debug)]
pub struct Robot {
    /// The middle of the body (world).
    pub center: Vec2,
    /// Heading θ.
    pub theta: f32,
    /// Steering angle φ of the front wheels ([`steering_angle`]).
    pub steering: f32,
    /// Axle distance.
    pub l1: f32,
    /// Axle length.
    pub l2: f32,
}

impl Robot {
    /// Index of the rear-left, rear-right, front-left and front-right wheels in [`Self::shapes`].
    pub const WHEELS: [usize; 4] = [6, 7, 8, 9];
    /// The shapes drawn when the robot is too small on screen for its wheels
    /// ([`ROBOT_DETAIL_PX`]): the outline, the body and the windscreen.
    pub const SMALL: [usize; 3] = [0, 1, 10];

    /// Its shapes, in draw order: the outline, the body, the four wheels'
    /// rims, the four wheels (on top, as on a top-down toy robot), the
    /// windscreen (toward the front). `pixel` is a pixel in world units.
    pub fn shapes(
        &self,
        color: [u8; 3],
        leader: bool,
        palette: &Palette,
        pixel: f32,
    ) -> [ShapeInstance; 11] {
        let heading = Vec2::from_angle(self.theta);
        let side = heading.perp();
        let half = Vec2::new(0.5 * self.l1, 0.5 * self.l2);
        // Wheels: a third of the wheelbase long, a ninth wide, at least a few pixels.
        let wheel = Vec2::new(
            (self.l1 / 6.0).max(1.5 * pixel),
            (self.l1 / 18.0).max(0.75 * pixel),
        );
        let rect = |center: Vec2, half_size: Vec2, rotation: Vec2, color: [f32; 4]| ShapeInstance {
            center: center.to_array(),
            half_size: half_size.to_array(),
            rotation: rotation.to_array(),
            color,
            shape: ShapeKind::Rect as u32,
            space: Space::World as u32,
            payload: 0,
            ring_thickness: 0.0,
        };
        let dark = linear_rgba(palette.wheels, 1.0);
        let front_rotation = Vec2::from_angle(self.theta + self.steering);
        let at = |along: f32, across: f32| self.center + heading * along + side * across;
        let outline = if leader {
            linear_rgba(palette.leader_outline, 1.0)
        } else {
            linear_rgba(palette.rim, 1.0)
        };
        let border = 1.2 * pixel;
        let rim = linear_rgba(palette.rim, 1.0);
        let rimmed = wheel + Vec2::splat(0.8 * pixel);
        [
            rect(self.center, half + Vec2::splat(border), heading, outline),
            rect(self.center, half, heading, linear_rgba(color, 1.0)),
            rect(at(-half.x, half.y), rimmed, heading, rim),
            rect(at(-half.x, -half.y), rimmed, heading, rim),
            rect(at(half.x, half.y), rimmed, front_rotation, rim),
            rect(at(half.x, -half.y), rimmed, front_rotation, rim),
            rect(at(-half.x, half.y), wheel, heading, dark),
            rect(at(-half.x, -half.y), wheel, heading, dark),
            rect(at(half.x, half.y), wheel, front_rotation, dark),
            rect(at(half.x, -half.y), wheel, front_rotation, dark),
            // The windscreen: a dark band across the front third.
            rect(
                at(0.28 * self.l1, 0.0),
                Vec2::new(0.07 * self.l1, 0.36 * self.l2),
                heading,
                linear_rgba(palette.wheels, 0.85),
            ),
        ]
    }
}
