//! the panel behaves like a well-made desktop tool — typed values
//! apply on commit, refused values say why and change nothing, shared values
//! that differ show `mixed`, undo/redo and "reset values" bring values back,
//! the status line clears and shows the clearances and the step, the plots
//! keep every boid's history.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use egui::Key;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use flockfield::runner::{SimCommand, SimRunner};
use flockfield::sim::params::{PerBoid, PerPair};
use flockfield::sim::{FormationPreset, SimParams};
use flockfield::ui::{Level, UiAction, UiState};

use crate::harness::{Draws, Panel, build};

fn harness_on(runner: &mut SimRunner) -> Harness<'static, Panel> {
    build(
        runner.snapshot(),
        egui::vec2(380.0, 2000.0),
        Draws::PanelAndStatus,
    )
}

/// The parameters of every `SetParams` the panel sent since the last call.
fn sent_params(harness: &mut Harness<'_, Panel>) -> Vec<SimParams> {
    std::mem::take(&mut harness.state_mut().actions)
        .into_iter()
        .filter_map(|action| match action {
            UiAction::Sim(SimCommand::SetParams(params)) => Some(*params),
            _ => None,
        })
        .collect()
}

/// Applies `params` in the simulation and shows the panel its snapshot.
fn apply(runner: &mut SimRunner, harness: &mut Harness<'_, Panel>, params: SimParams) {
    if let Some(event) = runner.apply(SimCommand::SetParams(Box::new(params))) {
        harness.state_mut().state.event(&event);
    }
    let snapshot = runner.snapshot();
    let panel = harness.state_mut();
    panel.state.sync(&snapshot);
    panel.snapshot = snapshot;
    harness.run();
}

/// Types `text` into the field labelled `label` (without committing).
fn type_into(harness: &mut Harness<'_, Panel>, label: &str, text: &str) {
    harness.get_by_label(label).focus();
    harness.run();
    harness.get_by_label(label).type_text(text);
    harness.run();
}

fn newest_message(harness: &Harness<'_, Panel>) -> String {
    harness
        .state()
        .state
        .messages
        .newest()
        .map(|m| m.text.clone())
        .unwrap_or_default()
}

#[test]
fn a_typed_value_applies_on_enter_not_per_keystroke_and_escape_restores() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness_on(&mut runner);
    harness.run();
    sent_params(&mut harness);
    type_into(&mut harness, "α (all)", "0.9");
    assert!(
        sent_params(&mut harness).is_empty(),
        "nothing applies while typing"
    );
    harness.key_press(Key::Enter);
    harness.run();
    let sent = sent_params(&mut harness);
    assert_eq!(sent.len(), 1, "one edit on Enter");
    assert_eq!(sent[0].gains.alpha, PerPair::All(0.9));
    apply(&mut runner, &mut harness, sent[0].clone());

    // Escape: the value in force stays, nothing is sent.
    type_into(&mut harness, "α (all)", "5");
    harness.key_press(Key::Escape);
    harness.run();
    let sent = sent_params(&mut harness);
    assert!(
        sent.is_empty(),
        "{:?}",
        sent.iter().map(|p| &p.gains.alpha).collect::<Vec<_>>()
    );
    assert_eq!(harness.state().state.params.gains.alpha, PerPair::All(0.9));
}

#[test]
fn a_value_beyond_the_slider_is_taken_and_an_invalid_one_is_refused_with_a_message() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness_on(&mut runner);
    harness.run();
    sent_params(&mut harness);
    // v_max's slider ends at 20; the model allows any v_max > 0.
    type_into(&mut harness, "v_max", "1e9");
    harness.key_press(Key::Enter);
    harness.run();
    let sent = sent_params(&mut harness);
    assert_eq!(
        sent.last().unwrap().limits.v_max,
        1e9,
        "typed values are not clamped"
    );
    // α = 0 is outside the model's domain: refused, the panel says so and keeps 0.6.
    type_into(&mut harness, "α (all)", "0");
    harness.key_press(Key::Enter);
    harness.run();
    assert!(sent_params(&mut harness).is_empty(), "nothing sent");
    let message = newest_message(&harness);
    assert!(
        message.contains("α (all): 0 is not allowed")
            && message.contains("> 0")
            && message.contains("kept 0.6"),
        "{message}"
    );
    assert_eq!(harness.state().state.params.gains.alpha, PerPair::All(0.6));
    // Letters.
    type_into(&mut harness, "β (all)", "abc");
    harness.key_press(Key::Enter);
    harness.run();
    assert!(sent_params(&mut harness).is_empty());
    let message = newest_message(&harness);
    assert!(message.contains("`abc` is not a number"), "{message}");
}

/// Bug: 1e400 was refused as "inf is not allowed", a value nobody typed:
/// the refusal quotes what was typed (and what it reads as).
#[test]
fn bug_a_refusal_named_inf_for_the_1e400_typed() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness_on(&mut runner);
    harness.run();
    sent_params(&mut harness);
    type_into(&mut harness, "α (all)", "1e400");
    harness.key_press(Key::Enter);
    harness.run();
    assert!(sent_params(&mut harness).is_empty(), "nothing sent");
    let message = newest_message(&harness);
    assert!(
        message.contains("α (all): `1e400` (= inf) is not allowed") && message.contains("kept 0.6"),
        "{message}"
    );
}

#[test]
fn values_show_enough_digits_to_tell_them() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness_on(&mut runner);
    harness.run();
    // γ = 0.0001 shows as 1e-4, not 0.000.
    let gamma = harness.get_by_label("γ (all)");
    assert_eq!(gamma.value().as_deref(), Some("1e-4"), "{gamma:?}");
}

#[test]
fn a_shared_value_that_differs_between_boids_shows_mixed_and_setting_it_sets_all() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness_on(&mut runner);
    harness.run();
    // Table 1: δ1 is 3 for the leader and 2 for the rest.
    let delta = harness.get_by_label("δ1 (all)");
    assert_eq!(delta.value().as_deref(), Some("mixed"));
    sent_params(&mut harness);
    type_into(&mut harness, "δ1 (all)", "2.5");
    harness.key_press(Key::Enter);
    harness.run();
    let sent = sent_params(&mut harness);
    assert_eq!(sent.last().unwrap().gains.delta1, PerBoid::All(2.5));
}

#[test]
fn editing_an_offset_keeps_the_layout_and_the_whole_typed_value() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness_on(&mut runner);
    harness.run();
    harness.get_by_label("offsets (a_i, b_i)").click();
    harness.run();
    sent_params(&mut harness);
    type_into(&mut harness, "a_2", "12");
    // Still arrowhead while typing, and the spacing row is still there.
    assert_eq!(
        harness.state().state.params.formation.preset,
        FormationPreset::Arrowhead
    );
    assert!(harness.query_all_by_label("spacing").next().is_some());
    harness.key_press(Key::Enter);
    harness.run();
    let sent = sent_params(&mut harness);
    let formation = &sent.last().unwrap().formation;
    assert_eq!(formation.preset, FormationPreset::Custom);
    assert_eq!(formation.offsets[0], [12.0, -3.0], "a_2 = 12, not 1");
    assert_eq!(
        formation.offsets[1],
        [3.0, 3.0],
        "the other offsets are kept"
    );
    apply(&mut runner, &mut harness, sent.last().unwrap().clone());
    // `custom` shows as the selected preset; the spacing row stays (greyed).
    assert!(harness.query_all_by_label("custom").next().is_some());
    assert!(harness.query_all_by_label("spacing").next().is_some());
}

#[test]
fn undo_redo_and_reset_values_bring_the_values_back() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness_on(&mut runner);
    harness.run();
    let original = harness.state().state.params.clone();
    let mut edited = original.clone();
    edited.gains.beta = PerPair::All(0.02);
    apply(&mut runner, &mut harness, edited.clone());
    let mut edited_twice = edited.clone();
    edited_twice.limits.v_max = 2.5;
    apply(&mut runner, &mut harness, edited_twice.clone());
    sent_params(&mut harness);

    // Ctrl+Z (no text field focused) undoes the newest edit.
    harness.key_press_modifiers(egui::Modifiers::COMMAND, Key::Z);
    harness.run();
    let undo = sent_params(&mut harness);
    assert_eq!(undo, std::slice::from_ref(&edited));
    apply(&mut runner, &mut harness, edited.clone());
    // Ctrl+Shift+Z redoes it.
    harness.key_press_modifiers(egui::Modifiers::COMMAND | egui::Modifiers::SHIFT, Key::Z);
    harness.run();
    let redo = sent_params(&mut harness);
    assert_eq!(redo, std::slice::from_ref(&edited_twice));
    apply(&mut runner, &mut harness, edited_twice);
    // "Reset values" goes back to the scenario's.
    harness.get_by_label("Reset values").click();
    harness.run();
    let reset = sent_params(&mut harness);
    assert_eq!(reset, std::slice::from_ref(&original));
    apply(&mut runner, &mut harness, original.clone());
    assert_eq!(harness.state().state.params, original);
    // The Undo button undoes the reset.
    harness.get_by_label("Undo").click();
    harness.run();
    assert_eq!(sent_params(&mut harness).len(), 1);
}

#[test]
fn an_accepted_edit_clears_a_refusal_and_an_error_waits_for_its_close_button() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness_on(&mut runner);
    harness.run();
    harness
        .state_mut()
        .state
        .message("refused: an old refusal", Level::Refusal);
    let long_error = format!(
        "bad.toml: the scenario is not valid:\n{}",
        "  - line 3 …\n".repeat(5)
    );
    harness.state_mut().state.message(long_error, Level::Error);
    harness.run();
    // The long error shows one line until clicked.
    let folded = harness.get_by_label_contains("(click for all)");
    folded.click();
    harness.run();
    assert!(
        harness
            .query_all_by_label_contains("line 3")
            .next()
            .is_some()
    );
    // An accepted edit clears the refusal, not the error.
    let mut edited = harness.state().state.params.clone();
    edited.gains.beta = PerPair::All(0.02);
    apply(&mut runner, &mut harness, edited);
    let levels: Vec<Level> = harness
        .state()
        .state
        .messages
        .iter()
        .map(|m| m.level)
        .collect();
    assert_eq!(levels, [Level::Error]);
    harness.get_by_label("×").click();
    harness.run();
    assert!(harness.state().state.messages.is_empty());
}

#[test]
fn the_status_line_shows_clearances_now_and_since_reset_and_the_step_while_paused() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    runner.apply(SimCommand::StepOnce);
    let mut harness = harness_on(&mut runner);
    harness.run();
    harness.get_by_label_contains("clearance now: obstacle");
    harness.get_by_label_contains("min since reset: obstacle ");
    let time = harness.get_by_label_contains("(paused; step h =");
    let node = time.accesskit_node();
    let text = node.label().or_else(|| node.value()).unwrap_or_default();
    assert!(text.starts_with("t = 0.0001"), "{text}");
}

#[test]
fn selecting_a_boid_keeps_the_plots_history() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut state = UiState::default();
    for _ in 0..50 {
        runner.advance(0.1, None).unwrap();
        state.sync(&runner.snapshot());
    }
    let recorded = state.history.len();
    assert!(recorded >= 40, "{recorded}");
    state.selected = 4;
    runner.advance(0.1, None).unwrap();
    state.sync(&runner.snapshot());
    assert!(state.history.len() > recorded, "the flock series went on");
    let boid = state.history.boid(4).unwrap();
    assert!(boid.theta.points().len() > recorded, "boid 5 has its past");
    assert!(boid.theta.points()[0][0] < 0.2);
}

#[test]
fn the_plots_open_in_their_own_window() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness_on(&mut runner);
    harness.run();
    harness.get_by_label("Plots").click();
    harness.run();
    harness.get_by_label("in a window").click();
    harness.run();
    assert!(harness.state().state.plots_window);
    harness.run();
    assert!(
        harness.query_all_by_label("Plots").count() >= 2,
        "the window's title beside the panel's header"
    );
}

/// A value with more digits than a field shows: `value` nudged off its round
/// number (α = 0.6 becomes 0.6000740740733…).
fn awkward(value: f64) -> f64 {
    value * (1.0 + 1.234_567_891_234e-4)
}

/// Bug: α typed as 0.1234567891234 showed 0.1235, and a click into the field
/// opened the text "0.1235", which leaving the field applied (the saved file
/// then had `alpha = 0.1235`): the field computed "being edited" for another
/// widget's id. Now a click opens the exact value, and leaving any number
/// field without typing changes nothing, bit for bit: every field of every
/// section, gains, limits, body, integrator, formation, obstacle, wall and
/// target, holding values with more digits than it shows.
#[test]
fn bug_a_click_into_a_number_field_rounded_its_value_to_the_display() {
    use flockfield::sim::params::Wall;
    use flockfield::sim::params::spec::{self, Slot};
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut params = (**runner.snapshot().values.params.as_ref().unwrap()).clone();
    for param in spec::LIVE {
        match param.slot {
            Slot::Scalar { get_mut, .. } => *get_mut(&mut params) = awkward(*get_mut(&mut params)),
            Slot::PerBoid { get_mut, .. } => {
                if let PerBoid::All(value) = get_mut(&mut params) {
                    *value = awkward(*value);
                }
            }
            Slot::PerPair { get_mut, .. } => {
                if let PerPair::All(value) = get_mut(&mut params) {
                    *value = awkward(*value);
                }
            }
            Slot::Count { .. } => {}
        }
    }
    for obstacle in &mut params.obstacles {
        (obstacle.x, obstacle.y, obstacle.radius) = (
            awkward(obstacle.x),
            awkward(obstacle.y),
            awkward(obstacle.radius),
        );
    }
    params.walls.push(Wall::fixed(
        [awkward(30.0), awkward(5.0)],
        [awkward(38.0), 5.0],
        awkward(0.3),
    ));
    (params.target.x, params.target.y, params.target.radius) = (
        awkward(params.target.x),
        awkward(params.target.y),
        awkward(params.target.radius),
    );
    assert_eq!(
        runner.apply(SimCommand::SetParams(Box::new(params.clone()))),
        None
    );
    let mut harness = build(runner.snapshot(), egui::vec2(380.0, 6000.0), Draws::Panel);
    harness.run();
    // Open the sections that start closed (Formation, Gains and limits start open).
    for header in [
        "Body and integrator",
        "Obstacles",
        "Walls",
        "offsets (a_i, b_i)",
    ] {
        if harness.query_by_label(header).is_some() {
            harness.get_by_label(header).click();
            harness.run();
        }
    }
    sent_params(&mut harness);
    let fields = harness
        .query_all_by_role(egui::accesskit::Role::SpinButton)
        .count();
    assert!(fields >= 40, "only {fields} number fields in the panel");
    for k in 0..fields {
        harness
            .query_all_by_role(egui::accesskit::Role::SpinButton)
            .nth(k)
            .unwrap()
            .click();
        harness.run();
        harness.run();
        // Leave it as typed: Enter commits what the field holds.
        harness.key_press(Key::Enter);
        harness.run();
        harness.run();
        let sent = sent_params(&mut harness);
        assert!(
            sent.is_empty() || sent.iter().all(|sent| *sent == params),
            "field {k} of {fields}: leaving it without typing changed the values"
        );
    }
    assert_eq!(harness.state().state.params, params);
}

/// Bug: dragging a number was coarse (32 px took α from 0.7 to 10.5) and one
/// drag made five undo steps: the drag moves a share of the value per pixel,
/// and one drag is one undo step back to the value before it.
#[test]
fn bug_one_drag_of_a_number_was_coarse_and_made_many_undo_steps() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = harness_on(&mut runner);
    harness.run();
    sent_params(&mut harness);
    let start = harness.get_by_label("α (all)").rect().center();
    let pointer = |harness: &mut Harness<'_, Panel>, pos: egui::Pos2, pressed: Option<bool>| {
        harness.event(egui::Event::PointerMoved(pos));
        if let Some(pressed) = pressed {
            harness.event(egui::Event::PointerButton {
                pos,
                button: egui::PointerButton::Primary,
                pressed,
                modifiers: egui::Modifiers::default(),
            });
        }
        harness.step();
    };
    // Each frame's edit reaches the simulation before the next frame, as live.
    let deliver = |runner: &mut SimRunner, harness: &mut Harness<'_, Panel>| {
        for params in sent_params(harness) {
            runner.apply(SimCommand::SetParams(Box::new(params)));
            let snapshot = runner.snapshot();
            let panel = harness.state_mut();
            panel.state.sync(&snapshot);
            panel.snapshot = snapshot;
        }
    };
    pointer(&mut harness, start, Some(true));
    for px in (4..=32).step_by(4) {
        pointer(&mut harness, start + egui::vec2(px as f32, 0.0), None);
        deliver(&mut runner, &mut harness);
    }
    pointer(&mut harness, start + egui::vec2(32.0, 0.0), Some(false));
    deliver(&mut runner, &mut harness);
    harness.run();
    deliver(&mut runner, &mut harness);
    let PerPair::All(alpha) = harness.state().state.params.gains.alpha else {
        panic!("α is no longer one value");
    };
    assert!(
        alpha > 0.6 && alpha < 0.6 * 1.5,
        "32 px took α from 0.6 to {alpha}"
    );
    assert_eq!(
        harness.state().state.undo_depth(),
        (1, 0),
        "one drag, one undo step"
    );
    let undo = harness.state_mut().state.undo().unwrap();
    runner.apply(undo);
    let snapshot = runner.snapshot();
    let panel = harness.state_mut();
    panel.state.sync(&snapshot);
    panel.snapshot = snapshot;
    assert_eq!(harness.state().state.params.gains.alpha, PerPair::All(0.6));
}
