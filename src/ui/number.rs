//! The panel's number field: a drag value that applies a dragged value live
//! (within the panel's range) and a typed value on commit (Enter or leaving
//! the field; Escape restores the value in force), checked against the model's
//! rule instead of being clamped. It shows the value in force in a field of
//! fixed width (six characters; the exact value on hover and while typing),
//! or `mixed` when a shared value differs between boids. The numbers are
//! written by `crate::numbers` (re-exported here).
//!
//! How it works: egui's `DragValue` with `update_while_editing(false)` reports
//! a typed value only on commit; [`number_field`] intercepts every value egui
//! would set (`from_get_set`) and decides: a drag is clamped to the panel's
//! range, a typed value is applied if the rule accepts it and refused with a
//! note otherwise, text that is not a number is refused with a note.

use std::cell::{Cell, RefCell};
use std::ops::RangeInclusive;

use crate::sim::problem::Validity;

pub use crate::numbers::{
    READING_DIGITS, SHOWN_CHARS, format_difference, format_exact, format_number, format_quantity,
    format_quantity_below, format_significant, parse_number,
};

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

/// The width of a number field (points): the widest text of [`SHOWN_CHARS`]
/// characters a value can show, in the field's font, and its padding.
pub fn number_field_width(ui: &egui::Ui) -> f32 {
    let font = ui.style().drag_value_text_style.resolve(ui.style());
    let widest = ["888888", "-88.88", "-8e-88"]
        .into_iter()
        .map(|text| {
            ui.fonts_mut(|fonts| {
                fonts
                    .layout_no_wrap(text.to_owned(), font.clone(), egui::Color32::WHITE)
                    .size()
                    .x
            })
        })
        .fold(0.0, f32::max);
    widest + 2.0 * ui.spacing().button_padding.x
}

/// Share of its value a number moves per pixel dragged: 100 px take α from
/// 0.7 to about 1.15, and a gain of 1e-4 moves as finely as one of 100.
const DRAG_SHARE_PER_PIXEL: f64 = 0.005;

/// The drag speed for `value` in `range`: [`DRAG_SHARE_PER_PIXEL`] of the
/// value per pixel, and at least 1/30000 of a finite range's span (so a
/// value at 0 can still be dragged off it).
fn drag_speed(range: &RangeInclusive<f64>, value: f64) -> f64 {
    let span = (range.end() - range.start()).abs();
    let floor = if span.is_finite() && span > 0.0 {
        span / 30_000.0
    } else {
        1e-3
    };
    (value.abs() * DRAG_SHARE_PER_PIXEL).max(floor)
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
    let typed: RefCell<Option<String>> = RefCell::new(None);
    let mixed = rule.mixed;
    let (width, height) = (number_field_width(ui), ui.spacing().interact_size.y);
    // In a cell of the field's width (as `add_sized`, but with the field's own
    // `ui`, whose next id is the field's: `add_sized` hid it in a child, so the
    // text a click opened was the rounded one, and leaving the field applied it).
    let layout = egui::Layout::centered_and_justified(ui.layout().main_dir());
    let (response, editing) = ui
        .allocate_ui_with_layout(egui::vec2(width, height), layout, |ui| {
            // The field being typed in shows the exact value; at rest it shows
            // the value rounded to its width (the exact one on hover).
            let editing = {
                let id = ui.next_auto_id();
                ui.memory(|memory| memory.has_focus(id))
            };
            let field = egui::DragValue::from_get_set(|set| {
                if let Some(new) = set {
                    attempted.set(Some(new));
                }
                old
            })
            .speed(drag_speed(rule.drag, old))
            .update_while_editing(false)
            .min_size(egui::vec2(width, height))
            .custom_formatter(move |shown, _| {
                if mixed {
                    "mixed".to_owned()
                } else if editing {
                    format_exact(shown)
                } else {
                    format_number(shown)
                }
            })
            .custom_parser(|text| {
                typed.replace(Some(text.trim().to_owned()));
                let parsed = parse_number(text);
                if parsed.is_none() {
                    unparsed.replace(Some(text.trim().to_owned()));
                }
                parsed
            });
            (ui.add(field), editing)
        })
        .inner;
    if escape_pressed(ui, &response) {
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
            format_exact(old)
        ));
    }
    if let Some(new) = attempted.get() {
        let typed = typed.borrow();
        apply_attempt(
            new,
            old,
            value,
            &rule,
            &response,
            &mut edit,
            typed.as_deref(),
        );
    }
    let typed = !(response.dragged() || response.drag_stopped());
    if typed && once_per_commit(ui, response.id, &edit, attempted.get()) {
        edit = NumberEdit::default();
    }
    let response = if !mixed && !editing && format_number(old) != format_exact(old) {
        response.on_hover_text(format!("{} = {}", rule.name, format_exact(old)))
    } else {
        response
    };
    (response, edit)
}

/// Whether Escape dropped what the field was typing, this pass or the one before.
///
/// egui 0.37 applies the typed text in the frame after Escape took the focus away
/// (it checks for Escape only in the frame of the key): the Escape is remembered for
/// one frame, so what that next frame would apply is dropped too.
fn escape_pressed(ui: &egui::Ui, response: &egui::Response) -> bool {
    let escape_id = response.id.with("escaped");
    let escaped = ui
        .data_mut(|data| data.remove_temp::<bool>(escape_id))
        .unwrap_or(false);
    let now = ui.input(|input| input.key_pressed(egui::Key::Escape));
    if (response.has_focus() || response.lost_focus()) && now {
        ui.data_mut(|data| data.insert_temp(escape_id, true));
    }
    escaped || now
}

/// Takes the value `new` the field attempted: a drag clamped to the drag range, a
/// typed value if the rule accepts it (otherwise refused, keeping `old`, in
/// words that quote what was `typed`).
fn apply_attempt(
    new: f64,
    old: f64,
    value: &mut f64,
    rule: &NumberRule<'_>,
    response: &egui::Response,
    edit: &mut NumberEdit,
    typed: Option<&str>,
) {
    let mixed = rule.mixed;
    if response.dragged() || response.drag_stopped() {
        let clamped = new.clamp(*rule.drag.start(), *rule.drag.end());
        edit.changed = clamped != old || mixed;
        *value = clamped;
    } else if rule.valid.accepts(new) {
        edit.changed = new != old || mixed;
        *value = new;
    } else {
        let exact = format_exact(new);
        // What was typed, and what it reads as where that differs (`1e400` is inf).
        let shown = match typed {
            Some(text) if text != exact => format!("`{text}` (= {exact})"),
            _ => exact,
        };
        edit.refused = Some(format!(
            "{}: {shown} is not allowed (it must be {}); kept {}",
            rule.name,
            rule.valid.describe(),
            format_exact(old)
        ));
    }
}

/// Whether this typed commit repeats the one of the pass before: egui 0.37's
/// `DragValue` applies the typed text when Enter takes the focus away and
/// again in the next pass (its "lost focus last frame" path), which showed
/// every refusal twice. The repeat is dropped here.
fn once_per_commit(ui: &egui::Ui, id: egui::Id, edit: &NumberEdit, attempted: Option<f64>) -> bool {
    let key = match (&edit.refused, attempted) {
        (Some(refused), _) => refused.clone(),
        (None, Some(value)) => format!("{:x}", value.to_bits()),
        (None, None) => return false,
    };
    let pass = ui.ctx().cumulative_pass_nr();
    let memory = id.with("committed");
    let repeat = ui
        .data(|data| data.get_temp::<(String, u64)>(memory))
        .is_some_and(|(last, at)| last == key && pass <= at + 1);
    ui.data_mut(|data| data.insert_temp(memory, (key, pass)));
    repeat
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
