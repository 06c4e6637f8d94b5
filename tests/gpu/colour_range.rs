//! the automatic colour range follows the field.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use flockfield::runner::{SimCommand, SimRunner};
use flockfield::scene::{self, FieldMode, RangeFollower, ViewSettings};
use flockfield::sim::Attraction;

#[test]
fn switching_quadratic_to_log_live_moves_the_range_to_the_new_field() {
    let scenario = common::builtin("arrowhead");
    let mut runner = SimRunner::new(scenario.clone()).unwrap();
    let view = ViewSettings::default();
    let camera = scene::fit_camera(&scenario.model, &scenario.initial_state, [640, 360], &view);
    let aspect = 640.0 / 360.0;
    let mut follower = RangeFollower::default();
    let quadratic = follower.update(&runner.snapshot(), FieldMode::Boid(0), &camera, aspect);
    // Steady: frames without a change keep it.
    for _ in 0..5 {
        assert_eq!(
            follower.update(&runner.snapshot(), FieldMode::Boid(0), &camera, aspect),
            quadratic
        );
    }
    let mut params = (**runner.snapshot().values.params.as_ref().unwrap()).clone();
    params.attraction = Attraction::Log;
    assert_eq!(runner.apply(SimCommand::SetParams(Box::new(params))), None);
    let snapshot = runner.snapshot();
    let log_range = scene::auto_field_range(&snapshot, FieldMode::Boid(0), &camera, aspect);
    assert_ne!(log_range, quadratic, "the log field has another scale");
    // Smoothly: the first frame is between, later ones arrive.
    let first = follower.update(&snapshot, FieldMode::Boid(0), &camera, aspect);
    assert_ne!(first, quadratic);
    assert_ne!(first, log_range);
    let mut shown = first;
    for _ in 0..40 {
        shown = follower.update(&snapshot, FieldMode::Boid(0), &camera, aspect);
    }
    assert_eq!(shown, log_range);
    assert_eq!(follower.target(), log_range);
    // A new mode jumps at once (nothing to ease from).
    let flock = scene::auto_field_range(&snapshot, FieldMode::Flock, &camera, aspect);
    assert_eq!(
        follower.update(&snapshot, FieldMode::Flock, &camera, aspect),
        flock
    );
}
