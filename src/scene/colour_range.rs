//! The heat map's colour range: chosen from the field over the view, eased when it changes.

use glam::Vec2;

use crate::render::camera::Camera;
use crate::runner::SimSnapshot;
use crate::scene::*;
use crate::sim::potential::{field_at, flock_field_at};

/// The automatic colour range, following the field: it is chosen again
/// whenever what sets the field's scale changes (the model — attraction,
/// gains, formation, obstacles — the field mode, or a reset), from the 2nd
/// to the 98th percentile of a grid of samples rounded out to decades (so no
/// single pixel moves it), and the range drawn moves to it over a few frames
/// instead of jumping.
#[derive(Clone, Debug, Default)]
pub struct RangeFollower {
    /// What the target was chosen for: (mode, generation, model pointer).
    key: Option<(FieldMode, u64, usize)>,
    target: [f32; 2],
    shown: Option<[f32; 2]>,
}

/// The fraction of the way to the new range each frame covers.
const RANGE_EASING: f32 = 0.35;

impl RangeFollower {
    /// The range to draw this frame.
    pub fn update(
        &mut self,
        snapshot: &SimSnapshot,
        mode: FieldMode,
        camera: &Camera,
        aspect: f32,
    ) -> [f32; 2] {
        let model = snapshot
            .values
            .model
            .as_ref()
            .map_or(0, |model| std::sync::Arc::as_ptr(model) as usize);
        let key = (mode, snapshot.frame.generation, model);
        if self.key != Some(key) {
            let reset = self.key.is_none_or(|(old_mode, generation, _)| {
                old_mode != mode || generation != snapshot.frame.generation
            });
            self.key = Some(key);
            self.target = auto_field_range(snapshot, mode, camera, aspect);
            if reset {
                // A new mode or a restarted run: no easing from an unrelated range.
                self.shown = Some(self.target);
            }
        }
        let shown = self.shown.get_or_insert(self.target);
        for (value, target) in shown.iter_mut().zip(self.target) {
            let step = target - *value;
            *value = if step.abs() < 1e-3 {
                target
            } else {
                *value + RANGE_EASING * step
            };
        }
        *shown
    }

    /// The range it is moving to.
    pub fn target(&self) -> [f32; 2] {
        self.target
    }
}

/// A colour range (log10) that spans the field over the view: the 2nd and
/// 98th percentiles of a coarse CPU sample of the same function the shader draws.
pub fn auto_field_range(
    snapshot: &SimSnapshot,
    mode: FieldMode,
    camera: &Camera,
    aspect: f32,
) -> [f32; 2] {
    let Some(model) = snapshot.values.model.as_deref() else {
        return [-1.0, 4.0];
    };
    let state = state_of(snapshot);
    let (scale, offset) = camera.world_from_ndc(aspect);
    let mut decades = Vec::new();
    const SAMPLES: usize = 48;
    for row in 0..SAMPLES {
        for column in 0..SAMPLES {
            let ndc = Vec2::new(
                (column as f32 + 0.5) / SAMPLES as f32 * 2.0 - 1.0,
                (row as f32 + 0.5) / SAMPLES as f32 * 2.0 - 1.0,
            );
            let world = ndc * scale + offset;
            let point = [f64::from(world.x), f64::from(world.y)];
            let value = match mode {
                FieldMode::Off => None,
                FieldMode::Boid(i) => field_at(
                    model,
                    &state,
                    i.min(model.boid_count.saturating_sub(1)),
                    point,
                ),
                FieldMode::Flock => flock_field_at(model, &state, point),
            };
            if let Some(value) = value.filter(|v| v.is_finite() && *v > 0.0) {
                decades.push(value.log10() as f32);
            }
        }
    }
    if decades.len() < 2 {
        return [-1.0, 4.0];
    }
    decades.sort_by(f32::total_cmp);
    let at = |fraction: f32| decades[((decades.len() - 1) as f32 * fraction) as usize];
    let (low, high) = (at(0.02).floor(), at(0.98).ceil());
    if high > low {
        [low, high]
    } else {
        [low, low + 1.0]
    }
}
