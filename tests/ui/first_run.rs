//! What a first run shows a new user: the split at a speed one can follow,
//! a legend that says what the colours are (the dark discs too), the keys in
//! the app (F1, `?`), and how presentation mode is left.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use flockfield::app::painter::Chrome;
use flockfield::runner::SimRunner;
use flockfield::ui::UiState;
use flockfield::ui::help_ui::{COLOURS, PRESENTATION_HINT, SHORTCUTS};

use crate::harness::{Draws, Panel, build};

fn window(chrome: Chrome) -> Harness<'static, Panel> {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = build(
        runner.snapshot(),
        egui::vec2(1280.0, 800.0),
        Draws::Window(chrome),
    );
    harness.run();
    harness
}

/// Bug: the app had no list of its keyboard shortcuts: F1 (or `?`, or the
/// panel's `?` button) shows every key and mouse action and the colours.
#[test]
fn bug_the_app_listed_no_keyboard_shortcuts() {
    let mut harness = window(Chrome::ALL);
    harness.run();
    assert!(harness.query_by_label("Keys and colours").is_none());
    harness.key_press(egui::Key::F1);
    harness.run();
    harness.get_by_label("Keys and colours");
    for (what, does) in SHORTCUTS.iter().chain(COLOURS) {
        harness.get_by_label(what);
        harness.get_by_label(does);
    }
    harness.key_press(egui::Key::F1);
    harness.run();
    assert!(
        harness.query_by_label("Keys and colours").is_none(),
        "F1 closes it"
    );
    harness.get_by_label("?").click();
    harness.run();
    harness.get_by_label("Keys and colours");
}

/// Every key the window acts on is in the help.
#[test]
fn every_key_of_the_window_is_in_the_help() {
    use winit::keyboard::{Key, NamedKey};
    let mut keys: Vec<(String, Key)> = ('a'..='z')
        .map(|c| {
            (
                c.to_ascii_uppercase().to_string(),
                Key::Character(c.to_string().into()),
            )
        })
        .collect();
    keys.push(("Space".to_owned(), Key::Named(NamedKey::Space)));
    let mut found = 0;
    for (name, key) in keys {
        if flockfield::app::input::key_command(&key).is_some() {
            found += 1;
            assert!(
                SHORTCUTS.iter().any(|(what, _)| *what == name),
                "the key {name} acts but the help does not list it"
            );
        }
    }
    assert!(found >= 7, "{found} keys act");
}

/// Bug: the legend was off at the first run and nothing explained the dark
/// discs around the boids (outside the domain of L): the window's legend is
/// on from the start and names them.
#[test]
fn bug_the_first_run_did_not_say_what_the_dark_discs_are() {
    let state = UiState::default();
    assert!(state.view.legend, "the window opens with its legend");
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let snapshot = runner.snapshot();
    let model = snapshot.values.model.as_deref().unwrap();
    let camera = flockfield::scene::fit_camera(
        model,
        &flockfield::scene::state_of(&snapshot),
        [1280, 800],
        &state.view,
    );
    let frame = flockfield::scene::extract(
        &snapshot,
        &state.view,
        &camera,
        &flockfield::scene::Trails::new(16),
        flockfield::scene::PathOverlay::default(),
        [1280, 800],
        [0.0, 4.0],
    );
    assert!(
        frame
            .texts
            .iter()
            .any(|text| text.text.contains("outside the domain of L")),
        "{:?}",
        frame.texts.iter().map(|t| &t.text).collect::<Vec<_>>()
    );
    assert!(COLOURS.iter().any(|(what, _)| what.contains("dark discs")));
}

/// Bug: presentation mode gave no hint that P leaves it: a hint over the
/// scene says so, and goes after a few seconds.
#[test]
fn bug_presentation_mode_gave_no_hint_that_p_leaves_it() {
    let mut harness = window(Chrome::NONE);
    harness.run();
    harness
        .state_mut()
        .state
        .show_hint(PRESENTATION_HINT, 0.0, 5.0);
    harness.run();
    harness.get_by_label(PRESENTATION_HINT);
    // Past its time it is gone.
    harness
        .state_mut()
        .state
        .show_hint(PRESENTATION_HINT, -10.0, 5.0);
    harness.run();
    assert!(harness.query_by_label(PRESENTATION_HINT).is_none());
}

/// The first run plays the split and the rejoin at a quarter of the speed
/// (presenter pacing on by default), not 3 s after the window opens.
#[test]
fn the_first_run_paces_the_split() {
    assert!(flockfield::app::AppOptions::default().pacing);
}
