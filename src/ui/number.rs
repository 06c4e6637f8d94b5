//! The panel's number field: a drag value that applies a dragged value live
//! (within the panel's range) and a typed value on commit (Enter or leaving
//! the field; Escape restores the value in force), checked against the model's
//! rule instead of being clamped. It shows the value in force with enough
//! digits to tell it, or `mixed` when a shared value differs between boids.
//!
//! How it works: egui's `DragValue` with `update_while_editing(false)` reports
//! a typed value only on commit; [`number_field`] intercepts every value egui
//! would set (`from_get_set`) and decides: a drag is clamped to the panel's
//! range, a typed value is applied if the rule accepts it and refused with a
//! note otherwise, text that is not a number is refused with a note.

use std::cell::{Cell, RefCell};
use std::ops::RangeInclusive;

use crate::sim::problem::Validity;

/// What one number must be, and how far a drag goes.
#[derive(Clone, Copy, Debug)]
pub struct NumberRule<'a> {
    /// The quantity in messages: "α", "v_max", "obstacle 2's radius".
    pub name: &'a str,
    /// The model's rule for typed values.
    pub valid: &'a Validity,
    /// How far a drag goes.
    pub drag: &'a RangeInclusive<f64>,
    /// Show `mixed` instead of the value (a shared value that differs between boids).
    pub mixed: bool,
}

/// What happened in a number field this frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NumberEdit {
    /// The value was changed (by a drag or an accepted typed value).
    pub changed: bool,
    /// A typed value was refused: why, for the status line.
    pub refused: Option<String>,
}

/// The value as the panel shows it: the shortest text that reads back to it,
/// in scientific notation below 1e-3 and from 1e6 on.
pub fn format_number(value: f64) -> String {
    let magnitude = value.abs();
    if value == 0.0 {
        "0".to_owned()
    } else if !value.is_finite() || !(1e-3..1e6).contains(&magnitude) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

/// Reads a typed number: `0.6`, `1e-6`, ` 3 `, `1_000`; `None` if it is not one.
pub fn parse_number(text: &str) -> Option<f64> {
    let cleaned: String = text.trim().chars().filter(|c| *c != '_').collect();
    cleaned.parse::<f64>().ok()
}

/// The drag speed for a value in `range`: about 1/300 of its span per pixel.
fn drag_speed(range: &RangeInclusive<f64>, value: f64) -> f64 {
    let span = (range.end() - range.start()).abs();
    if span.is_finite() && span < 1e3 {
        span / 300.0
    } else {
        (value.abs() * 0.01).max(0.01)
    }
}

/// A number field for `value` under `rule`; returns egui's response and what happened.
pub fn number_field(
    ui: &mut egui::Ui,
    value: &mut f64,
    rule: NumberRule<'_>,
) -> (egui::Response, NumberEdit) {
    let old = *value;
    let attempted: Cell<Option<f64>> = Cell::new(None);
    let unparsed: RefCell<Option<String>> = RefCell::new(None);
    let mixed = rule.mixed;
    let response = ui.add(
        egui::DragValue::from_get_set(|set| {
            if let Some(new) = set {
                attempted.set(Some(new));
            }
            old
        })
        .speed(drag_speed(rule.drag, old))
        .update_while_editing(false)
        .custom_formatter(move |shown, _| {
            if mixed {
                "mixed".to_owned()
            } else {
                format_number(shown)
            }
        })
        .custom_parser(|text| {
            let parsed = parse_number(text);
            if parsed.is_none() {
                unparsed.replace(Some(text.trim().to_owned()));
            }
            parsed
        }),
    );
    // egui 0.37 applies the typed text in the frame after Escape took the
    // focus away (it checks for Escape only in the frame of the key): remember
    // the Escape for one frame and drop what that next frame would apply.
    let escape_id = response.id.with("escaped");
    let escaped = ui
        .data_mut(|data| data.remove_temp::<bool>(escape_id))
        .unwrap_or(false);
    if (response.has_focus() || response.lost_focus())
        && ui.input(|input| input.key_pressed(egui::Key::Escape))
    {
        ui.data_mut(|data| data.insert_temp(escape_id, true));
    }
    if escaped || ui.input(|input| input.key_pressed(egui::Key::Escape)) {
        attempted.set(None);
        unparsed.replace(None);
    }
    let mut edit = NumberEdit::default();
    if let Some(text) = unparsed.into_inner()
        && text != "mixed"
    {
        edit.refused = Some(format!(
            "{}: `{text}` is not a number; kept {}",
            rule.name,
            format_number(old)
        ));
    }
    if let Some(new) = attempted.get() {
        if response.dragged() || response.drag_stopped() {
            let clamped = new.clamp(*rule.drag.start(), *rule.drag.end());
            edit.changed = clamped != old || mixed;
            *value = clamped;
        } else if rule.valid.accepts(new) {
            edit.changed = new != old || mixed;
            *value = new;
        } else {
            edit.refused = Some(format!(
                "{}: {} is not allowed (it must be {}); kept {}",
                rule.name,
                format_number(new),
                rule.valid.describe(),
                format_number(old)
            ));
        }
    }
    (response, edit)
}

/// A label and a number field named by it (the label is also its accessible name).
pub fn labelled_number_field(
    ui: &mut egui::Ui,
    label: &str,
    value: &mut f64,
    rule: NumberRule<'_>,
) -> (egui::Response, NumberEdit) {
    let name = ui.label(label);
    let (response, edit) = number_field(ui, value, rule);
    (response.labelled_by(name.id), edit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_show_enough_digits_to_tell_the_value() {
        assert_eq!(format_number(0.6), "0.6");
        assert_eq!(format_number(0.0001), "1e-4");
        assert_eq!(format_number(1e-6), "1e-6");
        assert_eq!(format_number(0.000_001_5), "1.5e-6");
        assert_eq!(format_number(3.0), "3");
        assert_eq!(format_number(0.14), "0.14");
        assert_eq!(format_number(1e9), "1e9");
        assert_eq!(format_number(0.0), "0");
        assert_eq!(format_number(-2.5), "-2.5");
        for value in [0.6, 1e-6, 0.1 + 0.2, 123_456.789, 7.0 / 3.0] {
            assert_eq!(parse_number(&format_number(value)), Some(value), "{value}");
        }
    }

    #[test]
    fn typed_text_is_read_leniently_and_letters_are_not_numbers() {
        assert_eq!(parse_number(" 1e9 "), Some(1e9));
        assert_eq!(parse_number("1_000"), Some(1000.0));
        assert_eq!(parse_number("abc"), None);
        assert_eq!(parse_number(""), None);
    }
}
