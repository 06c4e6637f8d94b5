//! egui_kittest drives the timeline (drag, keys),
//! the branch, the pin and the outcome table; golden images show the
//! prediction overlay (scene alone, and the whole app with its panel).

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;
use crate::harness::press_and_release_at;

use std::sync::Arc;

use egui::Key;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use flockfield::runner::{SimCommand, SimRunner, SimSnapshot};
use flockfield::scene::{FieldMode, Trails, ViewSettings};
use flockfield::sim::params::PerPair;
use flockfield::ui::number::{format_difference, format_quantity, format_quantity_below};
use flockfield::ui::timeline_ui::{bar_marks, shown_span, timeline_ui};
use flockfield::ui::{UiAction, UiState, panel_ui};

struct Window {
    state: UiState,
    snapshot: SimSnapshot,
    actions: Vec<UiAction>,
    /// The panel's width in the last frame, in points.
    panel_width: f32,
}

/// The panel and the timeline as the window lays them out (the timeline at the bottom).
fn harness(snapshot: SimSnapshot) -> Harness<'static, Window> {
    harness_sized(snapshot, egui::vec2(900.0, 1800.0), false)
}

/// [`harness`] in a window of `size` points; with `as_the_app`, the panel is
/// resizable at the app's default width as the window shows it.
fn harness_sized(
    snapshot: SimSnapshot,
    size: egui::Vec2,
    as_the_app: bool,
) -> Harness<'static, Window> {
    let mut state = UiState::default();
    state.sync(&snapshot);
    Harness::builder().with_size(size).build_ui_state(
        move |ui, window: &mut Window| {
            egui::Panel::bottom("timeline").show(ui, |ui| {
                let actions = timeline_ui(ui, &mut window.state, &window.snapshot);
                window.actions.extend(actions);
            });
            let mut panel = egui::Panel::left("panel");
            if as_the_app {
                panel = panel
                    .resizable(true)
                    .default_size(flockfield::app::PANEL_WIDTH_POINTS - 10.0);
            }
            let panel = panel.show(ui, |ui| {
                let actions = panel_ui(ui, &mut window.state, &window.snapshot);
                window.actions.extend(actions);
            });
            window.panel_width = panel.response.rect.width();
        },
        Window {
            state,
            snapshot,
            actions: Vec::new(),
            panel_width: 0.0,
        },
    )
}

/// The runner's snapshot with its prediction, as the window shows it.
fn snapshot_of(runner: &mut SimRunner) -> SimSnapshot {
    let mut snapshot = runner.snapshot();
    snapshot.status.prediction = Some(Arc::new(runner.predict_now()));
    snapshot
}

/// Sends every command the UI asked for to the runner; returns the seeks.
fn deliver(runner: &mut SimRunner, harness: &mut Harness<'_, Window>) -> Vec<f64> {
    let mut seeks = Vec::new();
    for action in std::mem::take(&mut harness.state_mut().actions) {
        if let UiAction::Sim(command) = action {
            if let SimCommand::Seek(t) = command {
                seeks.push(t);
            }
            if let Some(event) = runner.apply(command) {
                harness.state_mut().state.event(&event);
            }
        }
    }
    let snapshot = snapshot_of(runner);
    let window = harness.state_mut();
    window.state.sync(&snapshot);
    window.snapshot = snapshot;
    harness.run();
    seeks
}

fn live_runner(secs: f64) -> SimRunner {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    while runner.flock().time_secs() < secs {
        runner.advance(0.05, None).unwrap();
    }
    runner
}

#[test]
fn dragging_the_timeline_scrubs_and_the_keys_step_through_keyframes() {
    let mut runner = live_runner(40.0);
    let head = runner.flock().time_secs();
    let mut harness = harness(snapshot_of(&mut runner));
    harness.run();
    let bar = harness.get_by_label("timeline").rect();
    let (start, end) = shown_span(
        harness.state().snapshot.status.timeline.as_ref().unwrap(),
        &harness.state().snapshot,
    );
    // Press at a third of the recorded span, drag to two thirds, release.
    let (first, second) = (
        (head / 3.0 / (end - start)) as f32,
        (head * 2.0 / 3.0 / (end - start)) as f32,
    );
    let at = |fraction: f32| egui::pos2(bar.left() + fraction * bar.width(), bar.center().y);
    let time_at = |fraction: f32| start + f64::from(fraction) * (end - start);
    harness.hover_at(at(first));
    harness.run();
    harness.drag_at(at(first));
    harness.run();
    harness.hover_at(at(second));
    harness.run();
    harness.drop_at(at(second));
    harness.run();
    let seeks = deliver(&mut runner, &mut harness);
    assert!(!seeks.is_empty(), "the drag sent no seek");
    let bar_pixel = (end - start) / f64::from(bar.width());
    assert!(
        (seeks[0] - time_at(first)).abs() <= 2.0 * bar_pixel,
        "{seeks:?}"
    );
    let last = *seeks.last().unwrap();
    assert!(
        (last - time_at(second)).abs() <= 2.0 * bar_pixel,
        "{seeks:?}"
    );
    // The simulation shows that moment, paused, and the bar says so.
    assert_eq!(runner.flock().time_secs(), last);
    assert!(harness.state().snapshot.status.scrubbed);
    harness.get_by_label_contains("viewing the past");

    // ← goes to the keyframe before, → to the one after, Home and End to the ends.
    let keyframes = harness
        .state()
        .snapshot
        .status
        .timeline
        .as_ref()
        .unwrap()
        .keyframe_times
        .clone();
    let before = keyframes
        .iter()
        .rev()
        .find(|&&t| t < last)
        .copied()
        .unwrap();
    harness.key_press(Key::ArrowLeft);
    harness.run();
    assert_eq!(deliver(&mut runner, &mut harness), vec![before]);
    let after = keyframes.iter().find(|&&t| t > before).copied().unwrap();
    harness.key_press(Key::ArrowRight);
    harness.run();
    assert_eq!(deliver(&mut runner, &mut harness), vec![after]);
    harness.key_press(Key::Home);
    harness.run();
    assert_eq!(deliver(&mut runner, &mut harness), vec![0.0]);
    assert_eq!(runner.flock().time_secs(), 0.0);
    harness.key_press(Key::End);
    harness.run();
    assert_eq!(deliver(&mut runner, &mut harness), vec![head]);
    assert!(!harness.state().snapshot.status.scrubbed);
}

#[test]
fn an_edit_while_scrubbed_branches_and_the_timeline_shows_where() {
    let mut runner = live_runner(30.0);
    let mut harness = harness(snapshot_of(&mut runner));
    harness.run();
    runner.apply(SimCommand::Seek(12.0));
    deliver(&mut runner, &mut harness);
    // Play from the past: a new branch from 12 s.
    harness.get_by_label("Play").click();
    harness.run();
    deliver(&mut runner, &mut harness);
    let snapshot = &harness.state().snapshot;
    assert_eq!(snapshot.status.branch, 1);
    assert_eq!(snapshot.status.branch_time_secs, 12.0);
    harness.get_by_label_contains("branch 1 from 12.00 s");
    // The trails keep the old future as the abandoned one, until cleared.
    let mut trails = Trails::new(4096);
    let mut old = SimRunner::new(common::builtin("arrowhead")).unwrap();
    while old.flock().time_secs() < 30.0 {
        old.advance(0.05, None).unwrap();
        trails.record(&old.snapshot());
    }
    old.apply(SimCommand::Seek(12.0));
    trails.record(&old.snapshot());
    assert!(!trails.has_abandoned());
    assert!(
        trails.ahead(0).count() > 10,
        "the recorded future shows while scrubbed"
    );
    old.apply(SimCommand::Pause(false));
    trails.record(&old.snapshot());
    assert!(trails.has_abandoned());
    assert_eq!(trails.ahead(0).count(), 0);
    trails.clear_abandoned();
    assert!(!trails.has_abandoned());
}

#[test]
fn pin_keeps_a_as_the_outcome_table_compares_b_after_an_edit() {
    let mut runner = live_runner(2.0);
    let mut harness = harness(snapshot_of(&mut runner));
    harness.run();
    harness.get_by_label_contains("B: converged");
    assert!(harness.query_by_label("A (pinned)").is_none());
    harness.get_by_label("Pin B as A").click();
    harness.run();
    let pinned = harness
        .state()
        .state
        .pinned
        .clone()
        .expect("nothing pinned");
    assert_eq!(pinned.start_secs, runner.flock().time_secs());
    // An edit: B is predicted under the new values, A stays.
    let mut params = (**runner.snapshot().values.params.as_ref().unwrap()).clone();
    params.gains.alpha = PerPair::All(0.8);
    runner.apply(SimCommand::SetParams(Box::new(params)));
    deliver(&mut runner, &mut harness);
    harness.get_by_label("A (pinned)");
    harness.get_by_label("B - A");
    let b = harness.state().snapshot.status.prediction.clone().unwrap();
    assert!(!Arc::ptr_eq(&b, &pinned));
    // The max |v| row shows both and their difference.
    let (vb, va) = (b.outcome.max_abs_v, pinned.outcome.max_abs_v);
    assert_ne!(vb, va);
    let shown = |text: &str| harness.query_all_by_label(text).count() >= 1;
    let v_max = runner
        .snapshot()
        .values
        .params
        .as_ref()
        .unwrap()
        .speed_limits()[0];
    let (b_text, a_text) = (
        format_quantity_below(vb, v_max, ""),
        format_quantity_below(va, v_max, ""),
    );
    let difference = format_difference(vb - va, vb.abs().max(va.abs()));
    assert!(shown(&b_text), "B's {b_text} is not shown");
    assert!(shown(&a_text), "A's {a_text} is not shown");
    assert!(shown(&difference), "B - A {difference} is not shown");
    // A saved as a scenario file starts where A started, with A's values.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.toml");
    let scenario = flockfield::ui::prediction_ui::pinned_scenario(
        &common::builtin("arrowhead").scenario.scene,
        &pinned,
    );
    flockfield::config::save(&scenario, &path).unwrap();
    let loaded = flockfield::config::load(&path).unwrap();
    assert_eq!(loaded.initial_state, pinned.start.state);
    assert_eq!(loaded.scenario.params, *pinned.params);
    // The save button asks the window to save it.
    harness.get_by_label("Save A").click();
    harness.run();
    assert!(
        harness
            .state()
            .actions
            .iter()
            .any(|a| matches!(a, UiAction::SavePinned(p) if p.ends_with("pinned.toml")))
    );
}

#[test]
fn the_prediction_overlay_golden() {
    for (backend, gpu) in common::gpus() {
        let scenario = common::builtin("arrowhead");
        let view = ViewSettings {
            field: FieldMode::Off,
            ..ViewSettings::default()
        };
        let size = [640, 360];
        let mut scene =
            flockfield::headless::HeadlessScene::new(&gpu, &scenario, size, view).unwrap();
        scene.advance_to(6.0).unwrap();
        let without = scene.render(&gpu).unwrap();
        let prediction = scene.predict().clone();
        assert!(prediction.outcome.moments.split_at.is_some());
        let with = scene.render(&gpu).unwrap();
        let changed = common::changed_pixels(&without, &with);
        assert!(
            changed > 2000,
            "{backend}: the overlay changed {changed} pixels"
        );
        common::assert_snapshot_on(
            backend,
            "prediction_overlay",
            common::Reference::Shared,
            size,
            &with,
            common::Kind::Scene,
        );
    }
}

#[test]
fn recorded_time_stays_recorded_under_a_prediction_and_past_moments_are_filled() {
    // A reset at 15 s, then 20 s of the new run under the prediction made at the reset.
    let mut runner = live_runner(15.0);
    assert_eq!(runner.apply(SimCommand::Reset), None);
    let prediction = Arc::new(runner.predict_now());
    while runner.flock().time_secs() < 20.0 {
        runner.advance(0.05, None).unwrap();
    }
    let mut snapshot = runner.snapshot();
    assert_eq!(snapshot.status.branch, 0, "a reset leaves no branch behind");
    snapshot.status.prediction = Some(prediction.clone());
    let marks = bar_marks(snapshot.status.timeline.as_ref().unwrap(), &snapshot);
    let live_end = runner.flock().time_secs();
    assert_eq!(marks.recorded, (0.0, live_end));
    assert_eq!(marks.predicted, Some((live_end, prediction.end_secs)));
    let split = marks.moments.iter().find(|m| m.name == "split").unwrap();
    assert!(!split.predicted, "the split is in the past: {split:?}");
    assert!((11.0..14.0).contains(&split.time_secs), "{split:?}");
    let rejoin = marks.moments.iter().find(|m| m.name == "rejoin").unwrap();
    assert!(
        rejoin.predicted && rejoin.time_secs > live_end,
        "{rejoin:?}"
    );
    // The bar says so on hover.
    let split_at = split.time_secs;
    let mut harness = harness(snapshot);
    harness.run();
    let bar = harness.get_by_label("timeline").rect();
    let (start, end) = shown_span(
        harness.state().snapshot.status.timeline.as_ref().unwrap(),
        &harness.state().snapshot,
    );
    let x = bar.left() + ((split_at - start) / (end - start)) as f32 * bar.width();
    harness.hover_at(egui::pos2(x, bar.center().y));
    harness.run();
    harness.run();
    harness.get_by_label_contains(&format!("{split_at:.2} s: split"));

    // Played on past the prediction's end: all of it recorded, nothing predicted.
    while runner.flock().time_secs() < prediction.end_secs + 10.0 {
        runner.advance(0.5, None).unwrap();
    }
    let mut snapshot = runner.snapshot();
    snapshot.status.prediction = Some(prediction);
    let marks = bar_marks(snapshot.status.timeline.as_ref().unwrap(), &snapshot);
    assert_eq!(marks.predicted, None);
    assert_eq!(marks.recorded.1, runner.flock().time_secs());
    let names: Vec<&str> = marks.moments.iter().map(|m| m.name).collect();
    assert_eq!(names, ["split", "rejoin", "arrival", "converged"]);
    assert!(marks.moments.iter().all(|m| !m.predicted));
}

#[test]
fn the_outcome_says_no_split_when_the_flock_never_splits() {
    let mut runner = live_runner(2.0);
    let mut params = (**runner.snapshot().values.params.as_ref().unwrap()).clone();
    params.obstacles.clear();
    assert_eq!(runner.apply(SimCommand::SetParams(Box::new(params))), None);
    let mut harness = harness(snapshot_of(&mut runner));
    harness.run();
    harness.get_by_label_contains("B: converged at t = ");
    assert_eq!(
        harness.query_all_by_label("no split").count(),
        2,
        "split and rejoin"
    );
    assert!(
        harness.query_by_label("—").is_none(),
        "no blank beside a converged run"
    );
    assert!(harness.query_by_label("min obstacle clearance").is_none());
}

#[test]
fn a_moment_behind_the_predictions_start_shows_as_before_not_as_missing() {
    let mut runner = live_runner(50.0);
    let mut harness = harness(snapshot_of(&mut runner));
    harness.run();
    let split = runner
        .snapshot()
        .frame
        .metrics
        .unwrap()
        .moments
        .split_at
        .unwrap();
    harness.get_by_label(&format!(
        "{} s (before)",
        format_quantity(split, "").as_str()
    ));
    assert!(harness.query_by_label("no split").is_none());
}

/// Bug: a run pinned as A on arrowhead survived loading lane-merge, and the
/// table compared the two (converged −66.61, max |ω| +13.33) with arrowhead's
/// paths drawn over lane-merge. Loading another scenario clears A.
#[test]
fn bug_a_pinned_run_survived_loading_another_scenario() {
    let mut runner = live_runner(2.0);
    let mut harness = harness(snapshot_of(&mut runner));
    harness.run();
    harness.get_by_label("Pin B as A").click();
    harness.run();
    assert!(harness.state().state.pinned.is_some());
    // A reset of the same scenario keeps it.
    runner.apply(SimCommand::Reset);
    deliver(&mut runner, &mut harness);
    assert!(harness.state().state.pinned.is_some(), "a reset keeps A");
    runner.apply(SimCommand::Load(Box::new(
        common::builtin("lane-merge").scenario,
    )));
    deliver(&mut runner, &mut harness);
    assert!(
        harness.state().state.pinned.is_none(),
        "A outlived its scenario"
    );
    assert!(harness.query_by_label("A (pinned)").is_none());
}

/// Bug: the what-if table showed max |v| = 3 for 2.99988, which reads as the
/// strict limit v_max = 3 reached: a reading next to its limit now has the
/// digits that keep it off the limit.
#[test]
fn bug_max_v_next_to_v_max_read_as_the_limit_itself() {
    let mut runner = live_runner(2.0);
    let mut snapshot = snapshot_of(&mut runner);
    let mut prediction = (**snapshot.status.prediction.as_ref().unwrap()).clone();
    prediction.outcome.max_abs_v = 2.99988;
    snapshot.status.prediction = Some(Arc::new(prediction));
    let mut harness = harness(snapshot);
    harness.run();
    assert!(harness.query_by_label("2.9999").is_some());
    assert!(harness.query_by_label("3").is_none());
}

/// The time a press at `fraction` of the bar's width seeks.
fn seek_at(harness: &mut Harness<'_, Window>, runner: &mut SimRunner, fraction: f32) -> f64 {
    let bar = harness.get_by_label("timeline").rect();
    let at = egui::pos2(bar.left() + fraction * bar.width(), bar.center().y);
    press_and_release_at(harness, at);
    let seeks = deliver(runner, harness);
    *seeks.last().expect("the press sent no seek")
}

#[test]
fn bug_the_timeline_rescaled_when_a_prediction_ended_sooner() {
    let mut runner = live_runner(40.0);
    let mut harness = harness(snapshot_of(&mut runner));
    harness.run();
    let before = seek_at(&mut harness, &mut runner, 0.05);
    // Back to the live end, with a prediction that ends sooner (as an edit
    // that converges earlier gives).
    harness.key_press(Key::End);
    harness.run();
    deliver(&mut runner, &mut harness);
    let mut snapshot = harness.state().snapshot.clone();
    let mut shorter = (**snapshot.status.prediction.as_ref().unwrap()).clone();
    shorter.end_secs = 0.5 * (shorter.start_secs + shorter.end_secs);
    snapshot.status.prediction = Some(Arc::new(shorter));
    harness.state_mut().snapshot = snapshot;
    harness.run();
    let after = seek_at(&mut harness, &mut runner, 0.05);
    assert_eq!(
        before, after,
        "the same pixel of the bar is another time after a new prediction"
    );
}

#[test]
fn the_timeline_tooltip_is_at_the_pointer() {
    let mut runner = live_runner(40.0);
    let mut harness = harness(snapshot_of(&mut runner));
    harness.run();
    let bar = harness.get_by_label("timeline").rect();
    let at = egui::pos2(bar.left() + 0.6 * bar.width(), bar.center().y);
    harness.hover_at(at);
    for _ in 0..30 {
        harness.step();
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    // The tooltip's "t = 24.45 s", not the row's padded "t =    40.00 s".
    let tip = harness
        .query_all_by_label_contains("t = ")
        .find(|node| {
            let node = node.accesskit_node();
            !node
                .label()
                .or_else(|| node.value())
                .unwrap_or_default()
                .contains("  ")
        })
        .expect("no tooltip")
        .rect();
    assert!(
        (tip.left() - at.x).abs() < 40.0 && (tip.center().y - at.y).abs() < 80.0,
        "the tooltip is at {tip:?}, the pointer at {at:?}"
    );
}

#[test]
fn the_timeline_labels_are_round_times_under_their_ticks() {
    use flockfield::ui::timeline_ui::label_times;
    let steps = |start: f64, end: f64, width: f32| label_times((start, end), width);
    assert_eq!(
        steps(0.0, 326.5, 1000.0),
        [0.0, 50.0, 100.0, 150.0, 200.0, 250.0, 300.0]
    );
    assert_eq!(steps(0.0, 326.5, 200.0), [0.0, 200.0]);
    let fine = steps(0.0, 1.0, 900.0);
    assert_eq!(fine.len(), 11);
    assert!((fine[3] - 0.3).abs() < 1e-12, "{fine:?}");
    assert_eq!(steps(12.0, 61.0, 400.0), [20.0, 30.0, 40.0, 50.0, 60.0]);
    assert!(steps(0.0, f64::INFINITY, 400.0).is_empty());
}

/// Bug: the panel widened (359 → 374 → 401 px) when the A/B table appeared
/// and its cells grew, shifting the scene: the panel keeps the width it was
/// given, and the rows (the table, the path rows, the swarm and look rows) fit it.
#[test]
fn bug_the_panel_widened_when_the_outcome_table_appeared() {
    for size in [
        egui::vec2(800.0, 600.0),
        egui::vec2(1280.0, 800.0),
        egui::vec2(1920.0, 1080.0),
    ] {
        let mut runner = live_runner(2.0);
        let mut harness = harness_sized(snapshot_of(&mut runner), size, true);
        harness.run();
        let before = harness.state().panel_width;
        let given = flockfield::app::PANEL_WIDTH_POINTS - 10.0;
        assert!(
            (before - given).abs() < 0.5,
            "at {size:?} the panel opened {before} points wide, not the {given} it was given"
        );
        harness.get_by_label("Pin B as A").click();
        harness.run();
        let mut params = (**runner.snapshot().values.params.as_ref().unwrap()).clone();
        params.gains.alpha = PerPair::All(0.8);
        runner.apply(SimCommand::SetParams(Box::new(params)));
        deliver(&mut runner, &mut harness);
        harness.get_by_label("B - A");
        let after = harness.state().panel_width;
        assert!(
            (after - before).abs() < 0.5,
            "at {size:?} the panel went from {before} to {after} points wide"
        );
    }
}
