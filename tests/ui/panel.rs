//! The panel, driven by egui_kittest: each edit sends the right command, and
//! the simulation reflects it.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use egui::Key;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use flockfield::runner::{SimCommand, SimEvent, SimRunner, SimSnapshot};
use flockfield::sim::params::PerPair;
use flockfield::sim::{FormationPreset, SimParams};
use flockfield::ui::{UiAction, UiState};

use crate::harness::{Draws, Panel, build, click_at};

fn harness(runner: &mut SimRunner) -> Harness<'static, Panel> {
    build(runner.snapshot(), egui::vec2(360.0, 1800.0), Draws::Panel)
}

fn take_params(harness: &mut Harness<'_, Panel>) -> SimParams {
    let actions = std::mem::take(&mut harness.state_mut().actions);
    actions
        .into_iter()
        .rev()
        .find_map(|action| match action {
            UiAction::Sim(SimCommand::SetParams(params)) => Some(*params),
            _ => None,
        })
        .expect("the edit must send SetParams")
}

#[test]
fn run_buttons_send_their_commands() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    harness.state_mut().actions.clear();
    for (button, expected) in [
        ("Pause", SimCommand::Pause(true)),
        ("Step", SimCommand::StepOnce),
        ("Reset", SimCommand::Reset),
    ] {
        harness.get_by_label(button).click();
        harness.run();
        let actions = std::mem::take(&mut harness.state_mut().actions);
        assert_eq!(actions, [UiAction::Sim(expected)], "{button}");
    }
}

#[test]
fn a_formation_preset_moves_the_ghost_targets() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    harness.state_mut().actions.clear();
    harness.get_by_label("column").click();
    harness.run();
    let params = take_params(&mut harness);
    assert_eq!(params.formation.preset, FormationPreset::Column);
    assert_eq!(runner.apply(SimCommand::SetParams(Box::new(params))), None);
    let snapshot = runner.snapshot();
    let leader = snapshot.frame.boids[0].state;
    for (index, boid) in snapshot.frame.boids.iter().enumerate().skip(1) {
        assert_eq!(boid.target, [leader.x - 3.0 * index as f64, leader.y]);
    }
}

#[test]
fn typing_a_gain_sends_it_and_the_simulation_takes_it() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    harness.state_mut().actions.clear();
    let alpha = harness.get_by_label("α (all)");
    alpha.focus();
    harness.run();
    let alpha = harness.get_by_label("α (all)");
    alpha.type_text("0.9");
    harness.key_press(Key::Enter);
    harness.run();
    let params = take_params(&mut harness);
    assert_eq!(params.gains.alpha, PerPair::All(0.9));
    assert_eq!(runner.apply(SimCommand::SetParams(Box::new(params))), None);
    let model = runner.snapshot().values.model.clone().unwrap();
    assert!(model.alpha.iter().all(|&a| a == 0.9));
}

#[test]
fn obstacles_are_added_and_removed() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    // Open the Obstacles section.
    harness.get_by_label("Obstacles").click();
    harness.run();
    harness.state_mut().actions.clear();
    harness.get_by_label("add obstacle").click();
    harness.run();
    let params = take_params(&mut harness);
    assert_eq!(params.obstacles.len(), 3);
    assert_eq!(runner.apply(SimCommand::SetParams(Box::new(params))), None);
    assert_eq!(
        runner
            .snapshot()
            .values
            .model
            .clone()
            .unwrap()
            .obstacle_count(),
        3
    );
}

#[test]
fn a_moving_obstacle_edited_in_the_panel_keeps_its_path() {
    // `crossing`'s third disk bounces instead, so its path has a second end to move.
    let mut valid = common::builtin("crossing");
    valid.scenario.params.obstacles[2].bounce_to = Some([30.0, 5.0]);
    let valid = valid.scenario.validate().unwrap();
    let mut runner = SimRunner::new(valid).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    harness.get_by_label("Obstacles").click();
    harness.run();
    // It says it moves, and how.
    let moves: Vec<_> = harness.query_all_by_label("moves").collect();
    assert_eq!(moves.len(), 1, "only the third disk moves");
    drop(moves);
    harness.state_mut().actions.clear();
    // Type a new x for obstacle 3: the third "x" (the other sections are closed).
    let xs = harness.query_all_by_label("x").count();
    assert_eq!(xs, 3, "one x per obstacle");
    harness.query_all_by_label("x").nth(2).unwrap().focus();
    harness.run();
    harness
        .query_all_by_label("x")
        .nth(2)
        .unwrap()
        .type_text("34");
    harness.key_press(Key::Enter);
    harness.run();
    let params = take_params(&mut harness);
    let moved = &params.obstacles[2];
    assert_eq!([moved.x, moved.y], [34.0, 45.0]);
    assert_eq!(moved.velocity, Some([0.0, -1.0]));
    assert_eq!(moved.bounce_to, Some([34.0, 5.0]), "the path moved with it");
    assert_eq!(runner.apply(SimCommand::SetParams(Box::new(params))), None);
}

#[test]
fn a_second_flocks_target_is_edited_in_the_flocks_section() {
    let mut runner = SimRunner::new(common::builtin("lane-merge")).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    harness.get_by_label("Flocks").click();
    harness.run();
    harness.state_mut().actions.clear();
    // The last "target x" is flock 2's (flock 1's is in the Target row above).
    harness
        .query_all_by_label("target x")
        .last()
        .unwrap()
        .focus();
    harness.run();
    harness
        .query_all_by_label("target x")
        .last()
        .unwrap()
        .type_text("50");
    harness.key_press(Key::Enter);
    harness.run();
    let params = take_params(&mut harness);
    assert_eq!(params.flocks[0].target.x, 50.0);
    assert_eq!(runner.apply(SimCommand::SetParams(Box::new(params))), None);
    let model = runner.snapshot().values.model.clone().unwrap();
    assert_eq!(model.flocks[1].target, [50.0, 24.0]);
}

#[test]
fn walls_are_added_edited_and_removed() {
    let mut runner = SimRunner::new(common::builtin("tunnel")).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    harness.get_by_label("Walls").click();
    harness.run();
    harness.state_mut().actions.clear();
    harness.get_by_label("add wall").click();
    harness.run();
    let params = take_params(&mut harness);
    assert_eq!(params.walls.len(), 3);
    assert_eq!(runner.apply(SimCommand::SetParams(Box::new(params))), None);
    assert_eq!(
        runner.snapshot().values.model.clone().unwrap().wall_count(),
        3
    );
    // Type a new half-thickness for wall 1 (its field is labelled "h").
    harness.state_mut().snapshot = runner.snapshot();
    harness.run();
    harness.query_all_by_label("h").next().unwrap().focus();
    harness.run();
    harness
        .query_all_by_label("h")
        .next()
        .unwrap()
        .type_text("5");
    harness.key_press(Key::Enter);
    harness.run();
    let params = take_params(&mut harness);
    assert_eq!(params.walls[0].half_thickness, 5.0);
    // Remove the new wall (the third "remove" of the Walls section's rows).
    harness.state_mut().actions.clear();
    let removes: Vec<_> = harness.query_all_by_label("remove").collect();
    // The obstacles section is closed: every "remove" shown is a wall's.
    assert_eq!(removes.len(), 3);
    removes[2].click();
    harness.run();
    let params = take_params(&mut harness);
    assert_eq!(params.walls.len(), 2);
}

#[test]
fn a_refused_edit_shows_its_message_and_the_values_in_force() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    let mut params = harness.state().state.params.clone();
    params.obstacles[0].x = 8.0;
    params.obstacles[0].y = 25.0;
    let event = runner
        .apply(SimCommand::SetParams(Box::new(params)))
        .expect("refused");
    assert!(matches!(event, SimEvent::Refused(_)));
    harness.state_mut().state.params.obstacles[0].x = 8.0;
    harness.state_mut().state.event(&event);
    harness.run();
    let panel = harness.state();
    assert_eq!(
        panel.state.params.obstacles[0].x, 25.0,
        "the panel is back on the values in force"
    );
    assert!(
        panel
            .state
            .messages
            .newest()
            .unwrap()
            .text
            .contains("outside the domain of L")
    );
}

#[test]
fn save_scenario_writes_the_tuned_values_and_they_load_back() {
    let mut runner = SimRunner::new(common::builtin("circular")).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    // Tune a gain in the panel, apply it, then press Save.
    harness.state_mut().actions.clear();
    harness.get_by_label("β (all)").focus();
    harness.run();
    harness.get_by_label("β (all)").type_text("0.02");
    harness.key_press(Key::Enter);
    harness.run();
    let params = take_params(&mut harness);
    assert_eq!(runner.apply(SimCommand::SetParams(Box::new(params))), None);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tuned.toml");
    harness.state_mut().state.paths.save = path.display().to_string();
    harness.run();
    harness.get_by_label("Save").click();
    harness.run();
    let actions = std::mem::take(&mut harness.state_mut().actions);
    assert_eq!(actions, [UiAction::Save(path.clone())]);
    // What the app writes for that action: the scene plus the parameters in force.
    let current = flockfield::sim::Scenario {
        scene: common::builtin("circular").scenario.scene,
        params: (**runner.snapshot().values.params.as_ref().unwrap()).clone(),
        events: Vec::new(),
    };
    flockfield::config::save(&current, &path).unwrap();
    let loaded = flockfield::config::load(&path).unwrap();
    assert_eq!(loaded.scenario, current);
    assert_eq!(loaded.scenario.params.gains.beta, PerPair::All(0.02));
}

#[test]
fn plots_show_the_recorded_history() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness(&mut runner);
    for _ in 0..50 {
        runner.advance(0.1, None).unwrap();
        let snapshot = runner.snapshot();
        let panel = harness.state_mut();
        panel.state.sync(&snapshot);
        panel.snapshot = snapshot;
    }
    assert!(
        harness.state().state.history.len() >= 40,
        "{}",
        harness.state().state.history.len()
    );
    harness.get_by_label("Plots").click();
    harness.run();
    harness.get_by_label("boid 1 (select with a click)");
    let log_l = harness.state().state.history.flock.log_lyapunov.points();
    assert!(
        log_l.windows(2).all(|w| w[1][1] <= w[0][1] + 1e-12),
        "L is non-increasing in the plot history"
    );
}

#[test]
fn record_starts_and_stop_stops() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    harness.state_mut().actions.clear();
    harness.get_by_label("Record").click();
    harness.run();
    let actions = std::mem::take(&mut harness.state_mut().actions);
    assert_eq!(
        actions,
        [UiAction::Record(std::path::PathBuf::from("flockfield.mp4"))]
    );
    // While recording (the window sets the start time), the row offers Stop.
    harness.state_mut().state.window.recording_since = Some(2.5);
    harness.run();
    assert!(harness.query_by_label("Record").is_none());
    harness.get_by_label("Stop").click();
    harness.run();
    let actions = std::mem::take(&mut harness.state_mut().actions);
    assert_eq!(actions, [UiAction::StopRecording]);
}

#[test]
fn web_report_writes_the_report_of_these_values() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    harness.state_mut().actions.clear();
    harness.get_by_label("Write").click();
    harness.run();
    let actions = std::mem::take(&mut harness.state_mut().actions);
    assert_eq!(
        actions,
        [UiAction::Report(std::path::PathBuf::from("report"))]
    );
}

/// The "…" beside the path fields opens the platform's file dialog where one
/// can be shown; where none can (CI, Xvfb without a session bus) the row is
/// the path field and its button only, as before.
#[test]
fn file_dialog_buttons_open_the_dialog_for_their_row() {
    use flockfield::ui::dialogs::DialogPurpose;
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    assert!(harness.query_all_by_label("…").next().is_none());

    harness.state_mut().state.window.file_dialogs = true;
    harness.run();
    let buttons: Vec<_> = harness.query_all_by_label("…").collect();
    assert_eq!(buttons.len(), 4, "Open, Save, Render PNG, Record");
    let order = [
        DialogPurpose::Open,
        DialogPurpose::Save,
        DialogPurpose::Screenshot,
        DialogPurpose::Record,
    ];
    for (k, purpose) in order.into_iter().enumerate() {
        harness.state_mut().actions.clear();
        harness.query_all_by_label("…").nth(k).unwrap().click();
        harness.run();
        let actions = std::mem::take(&mut harness.state_mut().actions);
        assert_eq!(actions, [UiAction::Browse(purpose)]);
    }

    // While a dialog is open the others wait: a click sends nothing.
    harness.state_mut().state.window.dialog_open = Some(DialogPurpose::Save);
    harness.run();
    harness.state_mut().actions.clear();
    harness.query_all_by_label("…").next().unwrap().click();
    harness.run();
    assert!(harness.state_mut().actions.is_empty());
    // The typed path still works beside it.
    harness.get_by_label("Record").click();
    harness.run();
    let actions = std::mem::take(&mut harness.state_mut().actions);
    assert_eq!(
        actions,
        [UiAction::Record(std::path::PathBuf::from("flockfield.mp4"))]
    );
}

#[test]
fn make_leader_hands_the_lead_to_the_selected_boid() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    harness.state_mut().actions.clear();
    harness.state_mut().state.selected = 4;
    harness.run();
    harness.get_by_label("make leader").click();
    harness.run();
    let actions = std::mem::take(&mut harness.state_mut().actions);
    assert_eq!(actions, [UiAction::Sim(SimCommand::Handover(4))]);
    // Applied, boid 5 leads: the button is off for it, and on for boid 1.
    assert_eq!(runner.apply(SimCommand::Handover(4)), None);
    harness.state_mut().snapshot = runner.snapshot();
    harness.run();
    harness.get_by_label("make leader").click();
    harness.run();
    assert!(
        harness.state_mut().actions.is_empty(),
        "boid 5 already leads"
    );
    harness.state_mut().state.selected = 0;
    harness.run();
    harness.get_by_label("make leader").click();
    harness.run();
    let actions = std::mem::take(&mut harness.state_mut().actions);
    assert_eq!(actions, [UiAction::Sim(SimCommand::Handover(0))]);
}

/// Puts `params` in force in `runner` and shows the panel its snapshot.
fn put_in_force(runner: &mut SimRunner, harness: &mut Harness<'_, Panel>, params: SimParams) {
    assert_eq!(runner.apply(SimCommand::SetParams(Box::new(params))), None);
    let snapshot = runner.snapshot();
    harness.state_mut().state.sync(&snapshot);
    harness.state_mut().snapshot = snapshot;
    harness.run();
}

#[test]
fn a_number_field_is_as_wide_whatever_its_digits_and_hovers_its_exact_value() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    harness.get_by_label("Obstacles").click();
    harness.run();
    let field =
        |harness: &Harness<'_, Panel>| harness.query_all_by_label("x").next().unwrap().rect();
    let remove =
        |harness: &Harness<'_, Panel>| harness.query_all_by_label("remove").next().unwrap().rect();
    let (field_before, remove_before) = (field(&harness), remove(&harness));
    let mut params = harness.state().state.params.clone();
    params.obstacles[0].x = 20.14789581298828;
    params.obstacles[0].y = 28.000000000000004;
    put_in_force(&mut runner, &mut harness, params);
    assert_eq!(field(&harness), field_before);
    assert_eq!(remove(&harness), remove_before, "the row keeps its width");
    let shown = harness.query_all_by_label("x").next().unwrap().value();
    assert_eq!(shown.as_deref(), Some("20.148"));
    harness.query_all_by_label("x").next().unwrap().hover();
    harness.run();
    harness.get_by_label_contains("obstacle 1 x = 20.14789581298828");
}

#[test]
fn a_refused_value_is_reported_once() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    for typed in ["0", "abc"] {
        harness.state_mut().state.messages = Default::default();
        harness.get_by_label("α (all)").focus();
        harness.run();
        harness.get_by_label("α (all)").type_text(typed);
        harness.key_press(Key::Enter);
        for _ in 0..4 {
            harness.run();
        }
        let texts: Vec<String> = harness
            .state()
            .state
            .messages
            .iter()
            .map(|message| message.text.clone())
            .collect();
        assert_eq!(texts.len(), 1, "{typed}: {texts:?}");
        assert!(texts[0].starts_with("α (all): "), "{texts:?}");
    }
}

#[test]
fn a_click_on_a_button_gives_the_keyboard_back_to_the_scene() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    harness.get_by_label("Step").click();
    harness.run();
    harness.run();
    assert_eq!(harness.ctx.memory(|memory| memory.focused()), None);
    // A text field keeps it while it is typed in.
    harness.get_by_label("α (all)").focus();
    harness.run();
    assert!(harness.ctx.memory(|memory| memory.focused()).is_some());
}

/// The status line alone, with the height it took.
struct Status {
    state: UiState,
    snapshot: SimSnapshot,
    height: f32,
}

#[test]
fn the_status_line_keeps_its_height_when_messages_come_and_go_and_names_the_walls() {
    use flockfield::ui::Level;
    use flockfield::ui::status_ui::{status_height, status_ui};
    let mut runner = SimRunner::new(common::builtin("lane-merge")).unwrap();
    runner.advance(5.0, None).unwrap();
    let snapshot = runner.snapshot();
    let mut state = UiState::default();
    state.sync(&snapshot);
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1280.0, 200.0))
        .build_ui_state(
            |ui, status: &mut Status| {
                let response = ui
                    .scope(|ui| status_ui(ui, &mut status.state, &status.snapshot))
                    .response;
                status.height = response.rect.height();
            },
            Status {
                state,
                snapshot,
                height: 0.0,
            },
        );
    harness.run();
    let bare = harness.state().height;
    let rows = harness.state().state.status_rows.1;
    assert!(
        bare <= status_height(&harness.ctx.global_style(), rows),
        "{bare}"
    );
    // Walls have their clearance; a scene without disks shows no "obstacle —".
    let now = harness.get_by_label_contains("clearance now: ");
    let text = now.value().unwrap_or_default();
    assert!(
        text.contains("wall 0.") && text.contains("boid 0."),
        "{text}"
    );
    assert!(!text.contains("obstacle"), "{text}");
    harness.get_by_label_contains("min since reset: wall");
    for (text, level) in [
        ("saved scenario.toml", Level::Info),
        ("a refusal\nwith a second line", Level::Refusal),
        (
            "bad.toml: line 3: `x` must be a number; got the string \"a\"",
            Level::Error,
        ),
    ] {
        harness.state_mut().state.message(text, level);
        harness.run();
        assert_eq!(harness.state().height, bare, "{text}");
    }
    harness.state_mut().state.messages = Default::default();
    harness.run();
    assert_eq!(harness.state().height, bare);
}

/// The status line alone at `width` points, on `snapshot`.
fn status_harness(snapshot: SimSnapshot, width: f32) -> Harness<'static, Status> {
    let mut state = UiState::default();
    state.sync(&snapshot);
    Harness::builder()
        .with_size(egui::vec2(width, 200.0))
        .build_ui_state(
            |ui, status: &mut Status| {
                let response = ui
                    .scope(|ui| {
                        flockfield::ui::status_ui::status_ui(
                            ui,
                            &mut status.state,
                            &status.snapshot,
                        )
                    })
                    .response;
                status.height = response.rect.height();
            },
            Status {
                state,
                snapshot,
                height: 0.0,
            },
        )
}

#[test]
fn bug_the_status_line_was_clipped_in_a_narrow_window() {
    use flockfield::ui::status_ui::status_height;
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    runner.advance(5.0, None).unwrap();
    for width in [800.0, 1280.0, 1920.0] {
        let mut harness = status_harness(runner.snapshot(), width);
        harness.run();
        harness.run();
        // Every number is there, whole, inside the window.
        for text in [
            "t = ",
            "steps/s",
            "frames/s",
            "L = ",
            "clearance now: ",
            "min since reset: ",
            "formation error",
            "history",
        ] {
            let rect = harness.get_by_label_contains(text).rect();
            assert!(
                rect.right() <= width + 0.5 && rect.left() >= 0.0,
                "at {width} points \"{text}\" is at {rect:?}"
            );
        }
        // And the height the window gives the status line holds them and a message row.
        let rows = harness.state().state.status_rows.1;
        let height = status_height(&harness.ctx.global_style(), rows);
        assert!(
            harness.state().height <= height + 0.5,
            "at {width}: {} in a status line of {height}",
            harness.state().height
        );
        if width < 1000.0 {
            assert!(rows >= 2, "{rows} rows at {width} points");
        }
    }
}

#[test]
fn bug_the_newest_message_hid_behind_an_older_stop() {
    use flockfield::ui::Level;
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    runner.advance(1.0, None).unwrap();
    let mut snapshot = runner.snapshot();
    let stop = "at t = 1.00 s no step of the integrator keeps boid 3 in the domain of L: \
                the controls would take it into obstacle 1 (its barrier term exceeds 1e12)";
    snapshot.status.error = Some(stop.to_owned());
    let mut harness = status_harness(snapshot, 1280.0);
    harness
        .state_mut()
        .state
        .event(&SimEvent::Error(stop.to_owned()));
    harness.run();
    harness
        .state_mut()
        .state
        .message("saved scenario.toml", Level::Info);
    harness.run();
    let newest = harness.get_by_label_contains("saved scenario.toml").rect();
    assert!(
        newest.right() <= 1280.0 && newest.width() > 50.0,
        "the newest message is at {newest:?}"
    );
    // The stop is still said, in short, with its words on hover.
    harness.get_by_label("stopped");
}

#[test]
fn another_scenario_selects_its_leader_and_a_paused_run_is_not_slowed() {
    use flockfield::scene::FieldMode;
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut state = UiState::default();
    state.sync(&runner.snapshot());
    state.selected = 3;
    state.view.field = FieldMode::Boid(3);
    // A reset of the same scenario keeps the selection.
    runner.apply(SimCommand::Reset);
    state.sync(&runner.snapshot());
    assert_eq!(state.selected, 3);
    // Another scenario (circular, led by boid 5 here): its leader is selected.
    let mut scenario = common::builtin("circular").scenario;
    scenario.params.leader = 5;
    let mut other = SimRunner::new(scenario.validate().unwrap()).unwrap();
    let snapshot = other.snapshot();
    state.sync(&snapshot);
    assert_eq!(snapshot.leader(), 4);
    assert_eq!(state.selected, 4);
    assert_eq!(state.view.field, FieldMode::Boid(4));

    // "slowed for the split and rejoin" only while it plays.
    let mut snapshot = runner.snapshot();
    snapshot.status.paced = true;
    snapshot.status.mode = flockfield::runner::RunMode::Paused;
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1800.0, 120.0))
        .build_ui_state(
            |ui, status: &mut Status| {
                flockfield::ui::status_ui::status_ui(ui, &mut status.state, &status.snapshot);
            },
            Status {
                state: UiState::default(),
                snapshot,
                height: 0.0,
            },
        );
    harness.run();
    assert!(harness.query_by_label_contains("slowed").is_none());
    harness.state_mut().snapshot.status.mode = flockfield::runner::RunMode::Running;
    harness.run();
    harness.get_by_label("slowed for the split and rejoin");
}

/// Showing a value beyond a slider's travel must not rewrite it: egui's
/// slider clamps the value it is given, and `swarm-1000`'s 32 columns (the
/// slider goes to 12) became 12, which threw the whole lattice into disorder.
#[test]
fn showing_the_panel_leaves_every_built_in_scenarios_values_alone() {
    for builtin in flockfield::config::BUILTIN_SCENARIOS {
        let mut runner = SimRunner::new(common::builtin(builtin.name)).unwrap();
        let mut harness = harness(&mut runner);
        for _ in 0..3 {
            harness.run();
        }
        let edits: Vec<_> = harness
            .state()
            .actions
            .iter()
            .filter(|action| matches!(action, UiAction::Sim(SimCommand::SetParams(_))))
            .collect();
        assert!(
            edits.is_empty(),
            "{}: showing the panel sent {edits:?}",
            builtin.name
        );
    }
}

/// The Run section's "swarm" row asks for a generated flock of the size and
/// layout it shows (the window loads `sim::swarm::swarm_scenario` of it).
#[test]
fn the_swarm_row_generates_the_flock_it_shows() {
    use flockfield::sim::swarm::{SwarmLayout, SwarmSpec};
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness(&mut runner);
    harness.run();
    harness.state_mut().state.swarm.boids = 37;
    harness.get_by_label("as").click();
    harness.run();
    harness.get_by_label("ring").click();
    harness.run();
    harness.state_mut().actions.clear();
    harness.get_by_label("Generate").click();
    harness.run();
    let actions = std::mem::take(&mut harness.state_mut().actions);
    let spec = SwarmSpec {
        boids: 37,
        layout: SwarmLayout::Ring,
        seed: 1,
    };
    assert_eq!(actions, [UiAction::Generate(spec)]);
    // What the window then loads is valid and holds that many boids.
    let valid = flockfield::sim::swarm::swarm_scenario(spec)
        .validate()
        .unwrap();
    assert_eq!(valid.model.boid_count, 37);
}

/// Bug: the scenario list reopened at its old scroll position, so a click
/// meant for arrowhead loaded handover: it opens the same way every time,
/// every built-in in sight, at the place it first opened.
#[test]
fn bug_the_scenario_list_reopened_at_its_old_scroll_position() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    // A window of 800×600, as small as the README supports.
    let mut harness = build(
        runner.snapshot(),
        egui::vec2(800.0, 600.0),
        Draws::Window(flockfield::app::painter::Chrome::ALL),
    );
    harness.run();
    let open = |harness: &mut Harness<'_, Panel>| {
        harness.get_by_label("scenario").click();
        harness.run();
        let place = |name: &str| {
            harness
                .get_all_by_label(name)
                .map(|node| node.rect())
                .max_by(|a, b| a.top().total_cmp(&b.top()))
                .unwrap()
        };
        (place("tunnel"), place("swarm-1000"))
    };
    let (first, last) = open(&mut harness);
    let window = harness.ctx.content_rect();
    assert!(
        window.contains_rect(last),
        "the last built-in is out of sight at {last:?} in {window:?}"
    );
    // Scroll over the list, close it, open it again.
    harness.hover_at(first.center());
    harness.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, -200.0),
        modifiers: egui::Modifiers::default(),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Wheel,
    });
    harness.run();
    harness.key_press(egui::Key::Escape);
    harness.run();
    let (again, _) = open(&mut harness);
    assert_eq!(again, first, "the list moved");
}

/// A click on a path row's button in the frame of the last key acts on all
/// that was typed (the window also runs such keys a pass before the click:
/// `app::input::split_before_click`, where the keys were lost).
#[test]
fn a_click_in_the_frame_of_the_last_key_acts_on_all_that_was_typed() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    // The window's own egui: status line, timeline and panel.
    let mut harness = build(
        runner.snapshot(),
        egui::vec2(1280.0, 800.0),
        Draws::Window(flockfield::app::painter::Chrome::ALL),
    );
    harness.state_mut().state.paths.save.clear();
    harness.run();
    // As a person does it: a click into the field, keys, and a click on Save
    // right after the last key, that key and the click in one frame (as winit
    // delivered them under Xvfb). kittest's `type_text` and `click` go through
    // accesskit, which is not what a window gets.
    let key = |harness: &mut Harness<'_, Panel>, c: char| {
        let name = c.to_ascii_uppercase().to_string();
        let key = Key::from_name(&name);
        for pressed in [true, false] {
            harness.event(egui::Event::Key {
                key: key.unwrap_or(Key::Period),
                physical_key: key,
                pressed,
                repeat: false,
                modifiers: egui::Modifiers::default(),
            });
            if pressed {
                harness.event(egui::Event::Text(c.to_string()));
            }
        }
    };
    let field = harness.get_by_label("save scenario").rect().center();
    let button = harness.get_by_label("Save").rect().center();
    click_at(&mut harness, field);
    harness.run();
    for c in "saved2.tom".chars() {
        key(&mut harness, c);
        harness.step();
    }
    key(&mut harness, 'l');
    click_at(&mut harness, button);
    harness.run();
    let saves: Vec<String> = std::mem::take(&mut harness.state_mut().actions)
        .into_iter()
        .filter_map(|action| match action {
            UiAction::Save(path) => Some(path.display().to_string()),
            _ => None,
        })
        .collect();
    assert_eq!(saves, ["saved2.toml"]);
}
