//! The world-to-screen camera: a centre and a half height in world units; the
//! width follows the target's aspect ratio, so shapes are never stretched.
//! [`CameraController`] is the camera as a user moves it (pan, zoom, fit,
//! follow), in pixels of the target; the window feeds it the pointer events
//! that egui did not use.

use glam::Vec2;

/// A 2D camera over the world (y up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// World point at the centre of the target.
    pub center: Vec2,
    /// Half the visible height (world units, > 0).
    pub half_height: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            center: Vec2::ZERO,
            half_height: 1.0,
        }
    }
}

/// A rectangle of a target in pixels from its top left (the part of the
/// window where the scene shows: not under the panel, the status line or the
/// colour bar).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScreenRect {
    /// Top-left corner.
    pub min: Vec2,
    /// Bottom-right corner.
    pub max: Vec2,
}

impl ScreenRect {
    /// The whole `size` target.
    pub fn full(size: Vec2) -> Self {
        Self {
            min: Vec2::ZERO,
            max: size,
        }
    }

    /// Its centre.
    pub fn center(&self) -> Vec2 {
        0.5 * (self.min + self.max)
    }

    /// Width and height.
    pub fn size(&self) -> Vec2 {
        self.max - self.min
    }

    /// Whether `pixel` lies in it.
    pub fn contains(&self, pixel: Vec2) -> bool {
        pixel.cmpge(self.min).all() && pixel.cmplt(self.max).all()
    }

    /// At least a quarter of `size` each way (a window narrower than its
    /// panel still shows the scene, partly under the panel).
    pub fn at_least_a_quarter_of(self, size: Vec2) -> Self {
        Self {
            min: self.min,
            max: self.min + self.size().max(0.25 * size),
        }
    }
}

/// Zoom limits (half height in world units).
pub const HALF_HEIGHT_RANGE: std::ops::RangeInclusive<f32> = 0.05..=10_000.0;

impl Camera {
    /// The camera that shows `[min, max]` with a `margin` (fraction of the
    /// extent on each side) on a target of `aspect` = width / height.
    pub fn fit(min: Vec2, max: Vec2, aspect: f32, margin: f32) -> Self {
        let aspect = if aspect.is_finite() && aspect > 0.0 {
            aspect
        } else {
            1.0
        };
        let size = (max - min).max(Vec2::splat(1e-3));
        let half_height = (0.5 * size.y).max(0.5 * size.x / aspect) * (1.0 + 2.0 * margin);
        Self {
            center: 0.5 * (min + max),
            half_height: half_height.clamp(*HALF_HEIGHT_RANGE.start(), *HALF_HEIGHT_RANGE.end()),
        }
    }

    /// Like [`Self::fit`], showing `[min, max]` inside the `visible` part of a
    /// `size` target (the rest is covered: panel, status line, colour bar).
    pub fn fit_in(min: Vec2, max: Vec2, size: Vec2, visible: ScreenRect, margin: f32) -> Self {
        let size = size.max(Vec2::ONE);
        let visible = visible.at_least_a_quarter_of(size);
        let free = visible.size().max(Vec2::ONE);
        let fitted = Self::fit(min, max, free.x / free.y, margin);
        // `fitted` spans the visible height; the whole target is taller.
        let world_per_pixel = 2.0 * fitted.half_height / free.y;
        let mut camera = Self {
            center: fitted.center,
            half_height: (0.5 * world_per_pixel * size.y)
                .clamp(*HALF_HEIGHT_RANGE.start(), *HALF_HEIGHT_RANGE.end()),
        };
        camera.put_at_pixel(fitted.center, visible.center(), size);
        camera
    }

    /// World units per pixel on a target `height_px` high.
    pub fn world_per_pixel(&self, height_px: f32) -> f32 {
        2.0 * self.half_height / height_px.max(1.0)
    }

    /// Moves the camera so that `world` shows at `pixel` of a `size` target.
    pub fn put_at_pixel(&mut self, world: Vec2, pixel: Vec2, size: Vec2) {
        let world_per_pixel = self.world_per_pixel(size.y);
        let from_center = pixel - 0.5 * size;
        let center = world - Vec2::new(from_center.x, -from_center.y) * world_per_pixel;
        if center.is_finite() {
            self.center = center;
        }
    }

    /// (scale, offset) with ndc = world · scale + offset.
    pub fn ndc_from_world(&self, aspect: f32) -> (Vec2, Vec2) {
        let scale = Vec2::new(1.0 / (self.half_height * aspect), 1.0 / self.half_height);
        (scale, -self.center * scale)
    }

    /// (scale, offset) with world = ndc · scale + offset.
    pub fn world_from_ndc(&self, aspect: f32) -> (Vec2, Vec2) {
        (
            Vec2::new(self.half_height * aspect, self.half_height),
            self.center,
        )
    }

    /// The world point under a pixel (from the top left of a `size` target).
    pub fn world_from_pixel(&self, pixel: Vec2, size: Vec2) -> Vec2 {
        let aspect = size.x / size.y.max(1.0);
        let ndc = Vec2::new(pixel.x / size.x * 2.0 - 1.0, 1.0 - pixel.y / size.y * 2.0);
        let (scale, offset) = self.world_from_ndc(aspect);
        ndc * scale + offset
    }

    /// The pixel (from the top left of a `size` target) of a world point.
    pub fn pixel_from_world(&self, world: Vec2, size: Vec2) -> Vec2 {
        let aspect = size.x / size.y.max(1.0);
        let (scale, offset) = self.ndc_from_world(aspect);
        let ndc = world * scale + offset;
        Vec2::new((ndc.x + 1.0) * 0.5 * size.x, (1.0 - ndc.y) * 0.5 * size.y)
    }

    /// Zooms by `factor` (> 1 zooms in) keeping `anchor` (world) under the same pixel.
    pub fn zoom_about(&mut self, anchor: Vec2, factor: f32) {
        if !(factor.is_finite() && factor > 0.0) {
            return;
        }
        let half_height =
            (self.half_height / factor).clamp(*HALF_HEIGHT_RANGE.start(), *HALF_HEIGHT_RANGE.end());
        let applied = self.half_height / half_height;
        self.center = anchor + (self.center - anchor) / applied;
        self.half_height = half_height;
    }

    /// Moves the view by `delta` world units.
    pub fn pan(&mut self, delta: Vec2) {
        if delta.is_finite() {
            self.center += delta;
        }
    }
}

/// Lines of scrolling that zoom by one step.
const ZOOM_PER_LINE: f32 = 1.15;

/// The camera as the user moves it: pan by dragging, zoom about the pointer,
/// fit to the scene, follow a point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CameraController {
    /// The camera in force.
    pub camera: Camera,
    /// Keep the followed point (the leader) at the centre.
    pub follow: bool,
    /// The pixel a pan drag last passed, while one is in progress.
    pan_from: Option<Vec2>,
}

impl CameraController {
    /// A controller starting at `camera`.
    pub fn new(camera: Camera) -> Self {
        Self {
            camera,
            ..Self::default()
        }
    }

    /// Starts a pan drag at `pixel`.
    pub fn begin_pan(&mut self, pixel: Vec2) {
        self.pan_from = Some(pixel);
    }

    /// The pointer moved to `pixel` on a `size` target: pans if a pan drag is
    /// in progress, so the world point under the pointer stays under it.
    pub fn pointer_moved(&mut self, pixel: Vec2, size: Vec2) {
        let Some(from) = self.pan_from else {
            return;
        };
        let before = self.camera.world_from_pixel(from, size);
        let after = self.camera.world_from_pixel(pixel, size);
        self.camera.pan(before - after);
        self.pan_from = Some(pixel);
    }

    /// Ends a pan drag.
    pub fn end_pan(&mut self) {
        self.pan_from = None;
    }

    /// Zooms by `lines` of scrolling (> 0 zooms in) about `pixel`.
    pub fn zoom_at(&mut self, pixel: Vec2, size: Vec2, lines: f32) {
        let anchor = self.camera.world_from_pixel(pixel, size);
        self.camera.zoom_about(anchor, ZOOM_PER_LINE.powf(lines));
    }

    /// Replaces the camera (a fit to the scene).
    pub fn fit_to(&mut self, camera: Camera) {
        self.camera = camera;
    }

    /// Puts `point` at the centre of the `visible` part of a `size` target when following is on.
    pub fn follow_point(&mut self, point: Option<Vec2>, size: Vec2, visible: ScreenRect) {
        if self.follow
            && let Some(point) = point.filter(|p| p.is_finite())
        {
            self.camera.put_at_pixel(point, visible.center(), size);
        }
    }

    /// The visible part of a `size` target moved (the panel was shown, hidden or
    /// resized): the world point at its centre moves to the new centre, at the same scale.
    pub fn recentred(&mut self, size: Vec2, old_visible: ScreenRect, new_visible: ScreenRect) {
        if size.min_element() < 1.0 || old_visible == new_visible {
            return;
        }
        let anchor = self.camera.world_from_pixel(old_visible.center(), size);
        self.camera.put_at_pixel(anchor, new_visible.center(), size);
    }

    /// The target went from `old_size` (its scene in `old_visible`) to
    /// `new_size` (`new_visible`): what was in view stays in view — the world
    /// rectangle that `old_visible` showed fits `new_visible`, centred there.
    pub fn resized(
        &mut self,
        old_size: Vec2,
        old_visible: ScreenRect,
        new_size: Vec2,
        new_visible: ScreenRect,
    ) {
        if old_size.min_element() < 1.0 || new_size.min_element() < 1.0 {
            return;
        }
        let old_visible = old_visible.at_least_a_quarter_of(old_size);
        let new_visible = new_visible.at_least_a_quarter_of(new_size);
        let anchor = self.camera.world_from_pixel(old_visible.center(), old_size);
        let extent = old_visible.size() * self.camera.world_per_pixel(old_size.y);
        let world_per_pixel = (extent / new_visible.size().max(Vec2::ONE)).max_element();
        self.camera.half_height = (0.5 * world_per_pixel * new_size.y)
            .clamp(*HALF_HEIGHT_RANGE.start(), *HALF_HEIGHT_RANGE.end());
        self.camera
            .put_at_pixel(anchor, new_visible.center(), new_size);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_contains_the_bounds_and_keeps_aspect() {
        let camera = Camera::fit(
            Vec2::new(0.0, 14.0),
            Vec2::new(52.0, 34.0),
            16.0 / 9.0,
            0.05,
        );
        let size = Vec2::new(1280.0, 720.0);
        for corner in [Vec2::new(0.0, 14.0), Vec2::new(52.0, 34.0)] {
            let pixel = camera.pixel_from_world(corner, size);
            assert!(
                pixel.x >= 0.0 && pixel.x <= size.x && pixel.y >= 0.0 && pixel.y <= size.y,
                "{pixel}"
            );
        }
        // A world square is a pixel square.
        let a = camera.pixel_from_world(Vec2::new(10.0, 20.0), size);
        let b = camera.pixel_from_world(Vec2::new(11.0, 21.0), size);
        assert!(((b.x - a.x) - (a.y - b.y)).abs() < 1e-3);
    }

    #[test]
    fn pixel_and_world_round_trip_and_zoom_keeps_the_anchor() {
        let mut camera = Camera::fit(Vec2::ZERO, Vec2::new(10.0, 5.0), 2.0, 0.0);
        let size = Vec2::new(200.0, 100.0);
        let world = Vec2::new(3.0, 4.0);
        let pixel = camera.pixel_from_world(world, size);
        assert!((camera.world_from_pixel(pixel, size) - world).length() < 1e-4);
        camera.zoom_about(world, 3.0);
        assert!((camera.pixel_from_world(world, size) - pixel).length() < 1e-3);
    }

    #[test]
    fn a_pan_drag_keeps_the_grabbed_point_under_the_pointer() {
        let size = Vec2::new(400.0, 300.0);
        let mut controller = CameraController::new(Camera::fit(
            Vec2::ZERO,
            Vec2::new(40.0, 30.0),
            size.x / size.y,
            0.0,
        ));
        let grab = Vec2::new(100.0, 100.0);
        let world = controller.camera.world_from_pixel(grab, size);
        controller.begin_pan(grab);
        controller.pointer_moved(Vec2::new(160.0, 140.0), size);
        controller.pointer_moved(Vec2::new(220.0, 180.0), size);
        let pixel = controller.camera.pixel_from_world(world, size);
        assert!((pixel - Vec2::new(220.0, 180.0)).length() < 1e-3, "{pixel}");
        controller.end_pan();
        let camera = controller.camera;
        for pixel in [
            Vec2::new(10.0, 10.0),
            Vec2::new(200.0, 150.0),
            Vec2::new(5.0, 7.0),
        ] {
            controller.pointer_moved(pixel, size);
        }
        assert_eq!(controller.camera, camera, "no pan after the drag ends");
        // Nor before a drag begins.
        let mut fresh = CameraController::new(camera);
        fresh.pointer_moved(Vec2::new(1.0, 1.0), size);
        fresh.pointer_moved(Vec2::new(300.0, 200.0), size);
        assert_eq!(fresh.camera, camera, "moving the pointer alone never pans");
    }

    #[test]
    fn zoom_keeps_the_point_under_the_pointer_and_follow_centres() {
        let size = Vec2::new(400.0, 300.0);
        let mut controller = CameraController::new(Camera::fit(
            Vec2::ZERO,
            Vec2::new(40.0, 30.0),
            size.x / size.y,
            0.0,
        ));
        let pixel = Vec2::new(300.0, 50.0);
        let world = controller.camera.world_from_pixel(pixel, size);
        controller.zoom_at(pixel, size, 3.0);
        assert!(controller.camera.half_height < 15.0, "zoomed in");
        let after = controller.camera.pixel_from_world(world, size);
        assert!((after - pixel).length() < 1e-2, "{after}");
        let full = ScreenRect::full(size);
        controller.follow_point(Some(Vec2::new(5.0, 6.0)), size, full);
        assert_ne!(
            controller.camera.center,
            Vec2::new(5.0, 6.0),
            "follow is off"
        );
        controller.follow = true;
        controller.follow_point(Some(Vec2::new(5.0, 6.0)), size, full);
        assert!((controller.camera.center - Vec2::new(5.0, 6.0)).length() < 1e-4);
        let before = controller.camera;
        controller.follow_point(Some(Vec2::new(f32::NAN, 0.0)), size, full);
        assert_eq!(controller.camera, before, "NaN ignored");
    }

    /// A 900×600 window with a 340 px panel on the left and a 40 px status line.
    fn window_with_panel() -> (Vec2, ScreenRect) {
        let size = Vec2::new(900.0, 600.0);
        let visible = ScreenRect {
            min: Vec2::new(340.0, 0.0),
            max: Vec2::new(900.0, 560.0),
        };
        (size, visible)
    }

    #[test]
    fn fit_puts_the_scene_inside_the_visible_part_of_the_window() {
        let (size, visible) = window_with_panel();
        let (min, max) = (Vec2::new(0.0, 14.0), Vec2::new(52.0, 34.0));
        let camera = Camera::fit_in(min, max, size, visible, 0.0);
        for corner in [min, max, Vec2::new(min.x, max.y), Vec2::new(max.x, min.y)] {
            let pixel = camera.pixel_from_world(corner, size);
            assert!(
                pixel.x >= visible.min.x - 0.5
                    && pixel.x <= visible.max.x + 0.5
                    && pixel.y >= visible.min.y - 0.5
                    && pixel.y <= visible.max.y + 0.5,
                "{corner} at {pixel}, outside {visible:?}"
            );
        }
        let center = camera.pixel_from_world(0.5 * (min + max), size);
        assert!((center - visible.center()).length() < 0.5, "{center}");
    }

    #[test]
    fn following_centres_the_leader_in_the_visible_part_and_resizing_keeps_the_view() {
        let (size, visible) = window_with_panel();
        let mut controller = CameraController::new(Camera::fit_in(
            Vec2::ZERO,
            Vec2::new(50.0, 30.0),
            size,
            visible,
            0.04,
        ));
        controller.follow = true;
        let leader = Vec2::new(12.0, 24.0);
        controller.follow_point(Some(leader), size, visible);
        let pixel = controller.camera.pixel_from_world(leader, size);
        assert!((pixel - visible.center()).length() < 0.5, "{pixel}");
        // Resize: the world point at the visible centre stays there, and
        // every corner of what was in view is still in view.
        let corners: Vec<Vec2> = [
            visible.min,
            visible.max,
            Vec2::new(visible.min.x, visible.max.y),
            Vec2::new(visible.max.x, visible.min.y),
        ]
        .iter()
        .map(|pixel| controller.camera.world_from_pixel(*pixel, size))
        .collect();
        for (new_size, new_visible) in [
            (
                Vec2::new(1400.0, 900.0),
                ScreenRect {
                    min: Vec2::new(340.0, 0.0),
                    max: Vec2::new(1400.0, 860.0),
                },
            ),
            (
                Vec2::new(700.0, 500.0),
                ScreenRect {
                    min: Vec2::new(340.0, 0.0),
                    max: Vec2::new(700.0, 460.0),
                },
            ),
        ] {
            let mut resized = controller;
            resized.resized(size, visible, new_size, new_visible);
            let pixel = resized.camera.pixel_from_world(leader, new_size);
            assert!((pixel - new_visible.center()).length() < 0.5, "{pixel}");
            for corner in &corners {
                let pixel = resized.camera.pixel_from_world(*corner, new_size);
                assert!(
                    pixel.x >= new_visible.min.x - 0.5
                        && pixel.x <= new_visible.max.x + 0.5
                        && pixel.y >= new_visible.min.y - 0.5
                        && pixel.y <= new_visible.max.y + 0.5,
                    "{corner} at {pixel} is out of view after resizing to {new_size}"
                );
            }
        }
    }
}
