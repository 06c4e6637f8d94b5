//! Building a scene in the panel: a new empty world, the flock's size, each
//! boid's start, undo of a scene edit, a refused one, and a saved file that
//! simulates like the built-in it rebuilds.

use egui::Key;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use flockfield::runner::{SimCommand, SimRunner};
use flockfield::simulate::{self, SimulateOptions};
use flockfield::ui::{Level, UiAction, scene_ui};

use crate::common;
use crate::harness::{Draws, Panel, build};

fn harness_on(runner: &mut SimRunner) -> Harness<'static, Panel> {
    let mut harness = build(
        runner.snapshot(),
        egui::vec2(520.0, 2400.0),
        Draws::PanelAndStatus,
    );
    harness.run();
    harness.get_by_label("Scene (the start)").click();
    harness.run();
    harness
}

/// Carries out what the panel asked for in the simulation, shows the panel
/// the new snapshot, and returns how many commands there were.
fn pump(runner: &mut SimRunner, harness: &mut Harness<'_, Panel>) -> usize {
    let actions = std::mem::take(&mut harness.state_mut().actions);
    let mut commands = 0;
    for action in actions {
        if let UiAction::Sim(command) = action {
            commands += 1;
            if let Some(event) = runner.apply(command) {
                harness.state_mut().state.event(&event);
            }
        }
    }
    let snapshot = runner.snapshot();
    let panel = harness.state_mut();
    panel.state.sync(&snapshot);
    panel.snapshot = snapshot;
    harness.run();
    commands
}

/// Types `text` into the field labelled `label`, presses Enter, and carries
/// out what that asked for.
fn enter(runner: &mut SimRunner, harness: &mut Harness<'_, Panel>, label: &str, text: &str) {
    harness.get_by_label(label).focus();
    harness.run();
    harness.get_by_label(label).type_text(text);
    harness.run();
    harness.key_press(Key::Enter);
    harness.run();
    pump(runner, harness);
}

/// The CSV `simulate` writes for `valid` (to 40 s, a row every 0.5 s), as
/// `name` in `dir`.
fn csv_of(valid: &flockfield::sim::ValidScenario, dir: &std::path::Path, name: &str) -> Vec<u8> {
    let out = dir.join(name);
    let options = SimulateOptions {
        t_end_secs: 40.0,
        sample_dt_secs: 0.5,
        out: Some(out.clone()),
        ..SimulateOptions::default()
    };
    simulate::run(valid, &options, |_| {}).unwrap();
    std::fs::read(out).unwrap()
}

fn boids_of(runner: &mut SimRunner) -> Vec<flockfield::sim::state::BoidState> {
    runner
        .snapshot()
        .values
        .scenario
        .as_ref()
        .unwrap()
        .scene
        .boids
        .clone()
}

#[test]
fn table_1_typed_into_an_empty_world_saves_a_file_that_simulates_like_the_built_in() {
    let mut runner = SimRunner::new(common::builtin("circular")).unwrap();
    let mut harness = harness_on(&mut runner);
    harness.get_by_label("New scene").click();
    harness.run();
    pump(&mut runner, &mut harness);
    assert_eq!(boids_of(&mut runner).len(), 1, "one leader");
    assert!(
        runner
            .snapshot()
            .values
            .params
            .as_ref()
            .unwrap()
            .obstacles
            .is_empty()
    );

    enter(&mut runner, &mut harness, "boids", "10");
    assert_eq!(boids_of(&mut runner).len(), 10);
    let table_1 = flockfield::sim::Scenario::default();
    for (i, boid) in table_1.scene.boids.iter().enumerate() {
        for (axis, value) in [
            ("x", boid.x),
            ("y", boid.y),
            ("v", boid.v),
            ("ω", boid.omega),
        ] {
            enter(
                &mut runner,
                &mut harness,
                &format!("boid {} start {axis}", i + 1),
                &value.to_string(),
            );
        }
    }
    assert_eq!(boids_of(&mut runner), table_1.scene.boids);
    // The two disks, in the Obstacles section.
    harness.get_by_label("Obstacles").click();
    harness.run();
    for (k, obstacle) in table_1.params.obstacles.iter().enumerate() {
        harness.get_by_label("add obstacle").click();
        harness.run();
        pump(&mut runner, &mut harness);
        for (axis, value) in [("x", obstacle.x), ("y", obstacle.y), ("r", obstacle.radius)] {
            // The obstacle table's fields are named by their column.
            let spin = |node: &egui_kittest::Node<'_>| {
                node.accesskit_node().role() == egui::accesskit::Role::SpinButton
            };
            harness
                .query_all_by_label(axis)
                .filter(spin)
                .nth(k)
                .unwrap()
                .focus();
            harness.run();
            harness
                .query_all_by_label(axis)
                .filter(spin)
                .nth(k)
                .unwrap()
                .type_text(&value.to_string());
            harness.run();
            harness.key_press(Key::Enter);
            harness.run();
            pump(&mut runner, &mut harness);
        }
    }
    let snapshot = runner.snapshot();
    let params = snapshot.values.params.as_deref().unwrap();
    let built = scene_ui::scenario_in_force(&snapshot, params).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("built.toml");
    // As the window's Save writes it: only what differs from the defaults.
    flockfield::config::save_set(&built, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        !text.contains("gains") && !text.contains("limits"),
        "{text}"
    );
    assert_eq!(text.matches("[[scene.boids]]").count(), 10, "{text}");
    let reloaded = flockfield::config::load(&path).unwrap();
    assert_eq!(reloaded.scenario.scene.boids, built.scene.boids);
    assert_eq!(reloaded.scenario.params, built.params);
    // The saved file runs as the built-in arrowhead does, row for row.
    let built_csv = csv_of(&reloaded, dir.path(), "built.csv");
    let builtin_csv = csv_of(&common::builtin("arrowhead"), dir.path(), "arrowhead.csv");
    assert!(built_csv.len() > 10_000);
    assert!(
        built_csv == builtin_csv,
        "the rebuilt Table 1 runs otherwise"
    );
}

#[test]
fn a_scene_edit_is_one_undo_step_and_redo_puts_it_back() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness_on(&mut runner);
    enter(&mut runner, &mut harness, "boids", "12");
    assert_eq!(boids_of(&mut runner).len(), 12);
    let grown = boids_of(&mut runner);
    // In their slots behind the leader, at rest.
    assert!(grown[10..].iter().all(|b| b.x < 8.0 && b.v == 0.0));
    assert_eq!(
        runner.snapshot().frame.sim_time_secs,
        0.0,
        "a restart from t = 0"
    );
    let undo = harness
        .state_mut()
        .state
        .undo()
        .expect("the scene edit is undoable");
    assert!(matches!(undo, SimCommand::Load(_)));
    harness.state_mut().actions.push(UiAction::Sim(undo));
    pump(&mut runner, &mut harness);
    assert_eq!(boids_of(&mut runner).len(), 10);
    let redo = harness.state_mut().state.redo().expect("and redone");
    harness.state_mut().actions.push(UiAction::Sim(redo));
    pump(&mut runner, &mut harness);
    assert_eq!(boids_of(&mut runner), grown);
}

#[test]
fn a_boid_placed_inside_a_ring_is_refused_once_with_the_loaders_words() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness_on(&mut runner);
    let before = boids_of(&mut runner);
    // Boid 2 from (8, 27) into the upper disk's ring at (25, 28), then
    // the same again: one refusal.
    enter(&mut runner, &mut harness, "boid 2 start x", "25");
    enter(&mut runner, &mut harness, "boid 2 start x", "25");
    let refusals: Vec<String> = harness
        .state()
        .state
        .messages
        .iter()
        .filter(|m| m.level == Level::Refusal)
        .map(|m| m.text.clone())
        .collect();
    assert_eq!(refusals.len(), 1, "{refusals:?}");
    assert!(
        refusals[0].contains("`scene.boids[1]` (boid 2 at x = 25, y = 27")
            && refusals[0].contains("inside the avoidance ring of obstacle 1"),
        "{}",
        refusals[0]
    );
    assert_eq!(
        boids_of(&mut runner),
        before,
        "the refused edit changed nothing"
    );
}

#[test]
fn a_handover_scheduled_on_the_timeline_at_60_s_is_saved_as_an_event() {
    use flockfield::app::painter::Chrome;
    use flockfield::ui::timeline_ui::shown_span;
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut snapshot = runner.snapshot();
    snapshot.status.prediction = Some(std::sync::Arc::new(runner.predict_now()));
    let mut harness = build(
        snapshot,
        egui::vec2(1200.0, 900.0),
        Draws::Window(Chrome::ALL),
    );
    harness.run();
    harness.state_mut().state.selected = 4;
    let bar = harness.get_by_label("timeline").rect();
    let (start, end) = shown_span(
        harness.state().snapshot.status.timeline.as_ref().unwrap(),
        &harness.state().snapshot,
    );
    let fraction = ((60.0 - start) / (end - start)) as f32;
    let at = egui::pos2(bar.left() + fraction * bar.width(), bar.center().y);
    // A right-click with the mouse at 60 s.
    harness.event(egui::Event::PointerMoved(at));
    for pressed in [true, false] {
        harness.event(egui::Event::PointerButton {
            pos: at,
            button: egui::PointerButton::Secondary,
            pressed,
            modifiers: egui::Modifiers::default(),
        });
    }
    harness.run();
    harness.get_by_label_contains("at t = 60 s");
    harness.get_by_label("boid 5 takes the lead").click();
    harness.run();
    assert_eq!(pump(&mut runner, &mut harness), 1, "one scene edit");
    let snapshot = runner.snapshot();
    let loaded = snapshot.values.scenario.as_deref().unwrap();
    assert_eq!(loaded.events.len(), 1);
    assert_eq!(
        (loaded.events[0].at, loaded.events[0].leader),
        (60.0, Some(5))
    );
    assert_eq!(
        snapshot.frame.sim_time_secs, 0.0,
        "the run restarts from t = 0"
    );
    let params = snapshot.values.params.as_deref().unwrap();
    let scenario = scene_ui::scenario_in_force(&snapshot, params).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("handover.toml");
    flockfield::config::save_set(&scenario, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("[[events]]\nat = 60.0\nleader = 5\n"),
        "{text}"
    );
    // The what-if runs through it: the predicted run hands the lead on at 60 s.
    let prediction = runner.predict_now();
    assert!(
        prediction
            .outcome
            .events_passed
            .iter()
            .any(|event| event.time_secs == 60.0),
        "{:?}",
        prediction.outcome.events_passed
    );
}

#[test]
fn add_a_flock_gives_a_second_leader_its_own_target() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness_on(&mut runner);
    harness.get_by_label("add a flock").click();
    harness.run();
    assert_eq!(pump(&mut runner, &mut harness), 1);
    let snapshot = runner.snapshot();
    let model = snapshot.values.model.as_deref().unwrap();
    assert_eq!(model.boid_count, 15);
    assert_eq!(model.flocks.len(), 2, "{:?}", model.flocks);
    // The Flocks section now lists it, its target editable.
    harness.get_by_label("Flocks").click();
    harness.run();
    harness.get_by_label_contains("flock 2: boids 11, 12, 13, 14, 15, led by boid 11");
}

#[test]
fn a_scheduled_event_dragged_along_the_timeline_moves_to_the_drop() {
    use flockfield::app::painter::Chrome;
    use flockfield::ui::timeline_ui::shown_span;
    let mut scenario = common::builtin("arrowhead").scenario;
    scenario.events = vec![flockfield::sim::events::EventSpec {
        at: 60.0,
        leader: Some(5),
        changes: toml::Table::new(),
    }];
    let mut runner = SimRunner::new(scenario.validate().unwrap()).unwrap();
    let mut snapshot = runner.snapshot();
    snapshot.status.prediction = Some(std::sync::Arc::new(runner.predict_now()));
    let mut harness = build(
        snapshot,
        egui::vec2(1200.0, 900.0),
        Draws::Window(Chrome::ALL),
    );
    harness.run();
    let bar = harness.get_by_label("timeline").rect();
    let (start, end) = shown_span(
        harness.state().snapshot.status.timeline.as_ref().unwrap(),
        &harness.state().snapshot,
    );
    let at = |t: f64| {
        let fraction = ((t - start) / (end - start)) as f32;
        egui::pos2(bar.left() + fraction * bar.width(), bar.center().y)
    };
    harness.hover_at(at(60.0));
    harness.run();
    harness.drag_at(at(60.0));
    harness.run();
    for t in [65.0, 72.0, 80.0] {
        harness.hover_at(at(t));
        harness.run();
    }
    harness.drop_at(at(80.0));
    harness.run();
    pump(&mut runner, &mut harness);
    let loaded = runner.snapshot().values.scenario.clone().unwrap();
    assert_eq!(loaded.events.len(), 1);
    assert_eq!(
        (loaded.events[0].at, loaded.events[0].leader),
        (80.0, Some(5))
    );
}

/// Table 1 rebuilt as a person does it in the view: every start dragged
/// with Ctrl held from its slot to Table 1's position (the pointer a little
/// off, the grid puts it right), the speeds typed, the disks added.
#[test]
fn table_1_dragged_into_place_with_snapping_simulates_like_the_built_in() {
    use flockfield::app::scene_handles::{self, Handle, HandleDrag};
    let mut runner = SimRunner::new(common::builtin("circular")).unwrap();
    let mut harness = harness_on(&mut runner);
    harness.get_by_label("New scene").click();
    harness.run();
    pump(&mut runner, &mut harness);
    enter(&mut runner, &mut harness, "boids", "10");
    let table_1 = flockfield::sim::Scenario::default();
    for (i, target) in table_1.scene.boids.iter().enumerate().skip(1) {
        let snapshot = runner.snapshot();
        let model = snapshot.values.model.clone().unwrap();
        let scenario =
            scene_ui::scenario_in_force(&snapshot, &harness.state().state.params).unwrap();
        let handles = flockfield::sim::scene_edit::handles(
            &scenario,
            &model.offsets,
            model.protective_radius,
        );
        // Grabbed 0.6 off the start's centre (the slot's square is at the centre).
        let [x, y] = handles.starts[i];
        if [x, y] == [target.x, target.y] {
            // Boid 5's slot is its Table 1 start.
            continue;
        }
        let grab = [x + 0.6, y];
        let handle = scene_handles::pick(grab, &handles, model.protective_radius, 0.4);
        assert_eq!(handle, Some(Handle::Start(i)), "boid {}", i + 1);
        let mut drag = HandleDrag::press(Handle::Start(i), grab, &handles);
        let pointer = [target.x + 0.6 + 0.17, target.y - 0.21];
        drag.moved(pointer, 0.05, true);
        let edited = drag.take_edit(&scenario, &model).expect("moved");
        let mut actions = Vec::new();
        scene_ui::load_edit_of(&mut harness.state_mut().state, edited, true, &mut actions);
        harness.state_mut().actions.extend(actions);
        pump(&mut runner, &mut harness);
        let placed = boids_of(&mut runner)[i];
        assert_eq!([placed.x, placed.y], [target.x, target.y], "boid {}", i + 1);
    }
    for (i, boid) in table_1.scene.boids.iter().enumerate() {
        for (axis, value) in [("v", boid.v), ("ω", boid.omega)] {
            enter(
                &mut runner,
                &mut harness,
                &format!("boid {} start {axis}", i + 1),
                &value.to_string(),
            );
        }
    }
    assert_eq!(boids_of(&mut runner), table_1.scene.boids);
    let mut params = harness.state().state.params.clone();
    params.obstacles = table_1.params.obstacles.clone();
    harness
        .state_mut()
        .actions
        .push(UiAction::Sim(SimCommand::SetParams(Box::new(params))));
    pump(&mut runner, &mut harness);
    let snapshot = runner.snapshot();
    let built =
        scene_ui::scenario_in_force(&snapshot, snapshot.values.params.as_deref().unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dragged.toml");
    flockfield::config::save_set(&built, &path).unwrap();
    let reloaded = flockfield::config::load(&path).unwrap();
    assert!(
        csv_of(&reloaded, dir.path(), "dragged.csv")
            == csv_of(&common::builtin("arrowhead"), dir.path(), "arrowhead.csv"),
        "the dragged Table 1 runs otherwise"
    );
}

#[test]
fn a_flock_larger_than_runs_live_is_built_and_says_so_once() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness_on(&mut runner);
    enter(&mut runner, &mut harness, "boids", "600");
    assert_eq!(boids_of(&mut runner).len(), 600, "built, in its slots");
    let notes: Vec<String> = harness
        .state()
        .state
        .messages
        .iter()
        .filter(|m| m.text.contains("more than this machine runs live"))
        .map(|m| m.text.clone())
        .collect();
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(notes[0].starts_with("600 boids"), "{}", notes[0]);
}

#[test]
fn a_dragged_ghost_slot_shows_its_offsets_in_the_panel_and_the_what_if_predicts_the_new_run() {
    use flockfield::app::scene_handles::{Handle, HandleDrag};
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness_on(&mut runner);
    let before = runner.predict_now();
    let snapshot = runner.snapshot();
    let model = snapshot.values.model.clone().unwrap();
    let scenario = snapshot.values.scenario_in_force().unwrap();
    let handles =
        flockfield::sim::scene_edit::handles(&scenario, &model.offsets, model.protective_radius);
    // Boid 4's slot (a = 0, b = -6 in Table 1's arrowhead), dragged 1 left
    // and 0.5 up with Ctrl.
    let slot = handles.slots[3].unwrap();
    let mut drag = HandleDrag::press(Handle::Slot(3), slot, &handles);
    drag.moved([slot[0] - 1.1, slot[1] + 0.45], 0.05, true);
    let edited = drag.take_edit(&scenario, &model).expect("moved");
    let mut actions = Vec::new();
    scene_ui::load_edit_of(
        &mut harness.state_mut().state,
        edited.clone(),
        true,
        &mut actions,
    );
    harness.state_mut().actions.extend(actions);
    pump(&mut runner, &mut harness);
    let [a, b] = model.offsets[3];
    let offsets = runner
        .snapshot()
        .values
        .model
        .clone()
        .unwrap()
        .offsets
        .clone();
    assert_eq!(offsets[3], [a + 1.0, b - 0.5]);
    assert_eq!(offsets[..3], model.offsets[..3], "the other slots stay");
    let params = runner.snapshot().values.params.clone().unwrap();
    assert_eq!(
        params.formation.preset,
        flockfield::sim::FormationPreset::Custom
    );
    // The panel's Formation table (open by default) shows them as numbers.
    harness.get_by_label("offsets (a_i, b_i)").click();
    harness.run();
    for (name, value) in [("a_4", a + 1.0), ("b_4", b - 0.5)] {
        let shown = harness.get_by_label(name).accesskit_node().numeric_value();
        assert_eq!(shown, Some(value), "{name}");
    }
    // The what-if predicts the edited run from t = 0: what a fresh run of
    // the saved scene predicts, bit for bit, and not what it predicted before.
    let after = runner.predict_now();
    assert_eq!(after.start_secs, 0.0);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("slot.toml");
    flockfield::config::save_set(&edited, &path).unwrap();
    let fresh = SimRunner::new(flockfield::config::load(&path).unwrap())
        .unwrap()
        .predict_now();
    assert_eq!(after.end.state, fresh.end.state);
    assert_eq!(after.outcome.converged_at, fresh.outcome.converged_at);
    assert_ne!(after.end.state, before.end.state);
}
