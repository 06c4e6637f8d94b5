//! The status line: time (with the step while paused), rates, L, clearances
//! now and since reset, the formation error, and the messages.

use crate::runner::{RunMode, SimSnapshot};
use crate::ui::UiState;
use crate::ui::messages::Level;
use crate::ui::number::format_quantity;

/// A message longer than this, or of several lines, collapses to one line.
const LONG_MESSAGE_CHARS: usize = 120;

/// Sim time with enough decimals to see one step of `step_secs` move it.
pub fn format_time(t_secs: f64, step_secs: f64) -> String {
    let decimals = if step_secs > 0.0 && step_secs.is_finite() {
        ((-step_secs.log10()).ceil() as i64 + 1).clamp(2, 12) as usize
    } else {
        2
    };
    format!("t = {t_secs:.decimals$} s")
}

/// The clearances of the kinds the scene has, "obstacle 0.218, wall 0.5, boid
/// 0.0361" (a kind with nothing to clear is left out: no "obstacle —" on a
/// scene of walls alone).
fn clearances_text(obstacle: f64, wall: f64, boid: f64) -> String {
    let parts: Vec<String> = [("obstacle", obstacle), ("wall", wall), ("boid", boid)]
        .into_iter()
        .filter(|(_, value)| value.is_finite())
        .map(|(kind, value)| format!("{kind} {}", format_quantity(value, "")))
        .collect();
    if parts.is_empty() {
        "nothing to clear".to_owned()
    } else {
        parts.join(", ")
    }
}

/// Below this share of the set speed kept, the status line says it is behind.
pub const BEHIND_BELOW: f64 = 0.95;

/// "behind: 0.75×" while running below [`BEHIND_BELOW`] of the set speed.
pub fn behind_text(snapshot: &SimSnapshot) -> Option<String> {
    let kept = snapshot.status.kept_speed?;
    (snapshot.status.mode == RunMode::Running && kept < BEHIND_BELOW)
        .then(|| format!("behind: {kept:.2}×"))
}

/// The numbers of the status line: whole items, wrapped onto as many rows as
/// the window's width needs (an item never breaks; at 800 points, two rows).
/// The rows it took are kept in `state.status_rows` for the status line's
/// height, and grow only while the width stays (a number that widens for a
/// second does not move the scene up and down).
fn numbers_ui(ui: &mut egui::Ui, state: &mut UiState, snapshot: &SimSnapshot) {
    let width = ui.available_width();
    let response = ui.horizontal_wrapped(|ui| {
        ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Extend);
        if snapshot.status.mode == RunMode::Paused {
            ui.label(format!(
                "{} (paused; step h = {})",
                format_time(snapshot.frame.sim_time_secs, snapshot.frame.last_step_secs),
                format_quantity(snapshot.frame.last_step_secs, "s")
            ));
        } else {
            ui.label(format_time(snapshot.frame.sim_time_secs, 0.0));
        }
        if let (Some(text), Some(kept)) = (behind_text(snapshot), snapshot.status.kept_speed) {
            ui.separator();
            ui.colored_label(egui::Color32::from_rgb(255, 170, 60), text)
                .on_hover_text(format!(
                    "the simulation keeps {kept:.2} of the set speed ({} → {:.2} sim-s per s): \
                     its steps cost more wall time than the speed allows; a lower speed plays \
                     evenly",
                    format_quantity(snapshot.status.speed, ""),
                    kept * snapshot.status.speed,
                ));
        }
        if let Some([x, y]) = state.window.pointer_place {
            ui.separator();
            ui.label(format!("pointer x = {x}, y = {y}"))
                .on_hover_text("where B or a drag would place a start (Ctrl: the 0.5 grid)");
        }
        ui.separator();
        ui.label(format!("{:.0} steps/s", snapshot.status.steps_per_sec));
        ui.separator();
        frame_rate_ui(ui, state);
        ui.separator();
        ui.label(format!(
            "L = {}",
            format_quantity(snapshot.frame.lyapunov, "")
        ));
        ui.separator();
        let now = snapshot.frame.clearance;
        ui.label(format!(
            "clearance now: {}",
            clearances_text(now.obstacle, now.wall, now.boid)
        ));
        if let Some(metrics) = &snapshot.frame.metrics {
            ui.separator();
            ui.label(format!(
                "min since reset: {}",
                clearances_text(
                    metrics.min_obstacle_clearance,
                    metrics.min_wall_clearance,
                    metrics.min_boid_clearance
                )
            ));
            ui.separator();
            ui.label(format!(
                "formation error {}",
                format_quantity(metrics.formation_error, "")
            ));
        }
        if snapshot.status.paced && snapshot.status.mode == RunMode::Running {
            ui.separator();
            ui.colored_label(
                egui::Color32::from_rgb(255, 80, 220),
                "slowed for the split and rejoin",
            );
        }
        if let Some(timeline) = &snapshot.status.timeline {
            ui.separator();
            let mib = |bytes: usize| bytes as f64 / (1024.0 * 1024.0);
            if timeline.thinned {
                ui.colored_label(
                    egui::Color32::from_rgb(255, 200, 90),
                    format!(
                        "history at its cap ({:.0} MiB): older keyframes thinned",
                        mib(timeline.cap_bytes)
                    ),
                )
                .on_hover_text("scrubbing the oldest part replays from keyframes further apart");
            } else {
                ui.weak(format!("history {:.2} MiB", mib(timeline.bytes)));
            }
        }
    });
    let row = ui.spacing().interact_size.y + ui.spacing().item_spacing.y;
    let rows = ((response.response.rect.height() + ui.spacing().item_spacing.y) / row)
        .round()
        .max(1.0) as usize;
    let kept = match state.status_rows {
        (shown_for, kept) if (shown_for - width).abs() < 0.5 => kept.max(rows),
        _ => rows,
    };
    if state.status_rows != (width, kept) {
        state.status_rows = (width, kept);
        // The panel's height was set for fewer rows: lay it out again.
        ui.ctx()
            .request_discard("the status line's numbers took another row");
    }
}

/// The window's frame rate; its tooltip says where a frame's time goes.
fn frame_rate_ui(ui: &mut egui::Ui, state: &UiState) {
    let (text, scaled) = if state.window.field_every > 1 {
        (
            format!(
                "{:.0} frames/s (field 1/{}, every {}th frame)",
                state.window.frames_per_sec, state.window.field_scale, state.window.field_every
            ),
            format!(
                "the heat map is drawn at 1/{} resolution on every {}th frame (the boids on \
                 every frame): even that coarse, it kept the window below 15 frames/s\n\n",
                state.window.field_scale, state.window.field_every
            ),
        )
    } else if state.window.field_scale > 1 {
        (
            format!(
                "{:.0} frames/s (field 1/{})",
                state.window.frames_per_sec, state.window.field_scale
            ),
            format!(
                "the heat map is drawn at 1/{} resolution: the window is below 30 frames/s\n\n",
                state.window.field_scale
            ),
        )
    } else {
        (
            format!("{:.0} frames/s", state.window.frames_per_sec),
            String::new(),
        )
    };
    let breakdown = state.window.frame_breakdown.map_or_else(
        || "where a frame's time goes shows after a second of drawing".to_owned(),
        |breakdown| breakdown.describe(),
    );
    ui.label(text).on_hover_ui(|ui| {
        ui.label(egui::RichText::new(format!("{scaled}{breakdown}")).monospace());
    });
}

/// The status line's height (points) for `style` with its numbers on
/// `number_rows` rows: those and one message row, whatever it shows (the scene
/// above never moves when a message comes or goes), and the panel's margins.
/// Unfolded messages make it taller, by the user's click.
pub fn status_height(style: &egui::Style, number_rows: usize) -> f32 {
    let rows = number_rows.max(1) as f32 + 1.0;
    let row = style.spacing.interact_size.y;
    rows * row + (rows - 1.0) * style.spacing.item_spacing.y + 2.0 * 8.0
}

/// Whether the status line shows every message (the user unfolded them).
pub fn unfolded(state: &UiState) -> bool {
    state.messages.iter().any(|message| message.expanded)
}

/// The colour of a message of `level`.
fn color_of(level: Level) -> egui::Color32 {
    match level {
        Level::Info => egui::Color32::from_rgb(170, 220, 170),
        Level::Refusal => egui::Color32::from_rgb(255, 200, 90),
        Level::Note => egui::Color32::from_rgb(150, 200, 255),
        Level::Error => egui::Color32::from_rgb(255, 110, 110),
    }
}

/// The status line (see the module doc); expired messages go. Folded, it
/// shows the newest message on one line (its first line, and how many more
/// there are); a click unfolds every message in full.
pub fn status_ui(ui: &mut egui::Ui, state: &mut UiState, snapshot: &SimSnapshot) {
    numbers_ui(ui, state, snapshot);
    let now = ui.input(|input| input.time);
    state.messages.tick(now);
    if let Some(secs) = state.messages.next_expiry(now) {
        // A window at rest draws once more when the message is due to go.
        ui.ctx()
            .request_repaint_after(std::time::Duration::from_secs_f64(secs));
    }
    let stopped = snapshot
        .status
        .error
        .as_ref()
        .map(|error| format!("stopped: {error} (reset or edit to go on)"));
    let unfolded = unfolded(state);
    let count = state.messages.len();
    let mut dismissed = None;
    let mut fold = None;
    let row = ui.spacing().interact_size.y;
    ui.allocate_ui_with_layout(
        egui::vec2(ui.available_width(), row),
        egui::Layout::left_to_right(egui::Align::Center),
        |ui| {
            // The row is there, empty or not.
            ui.set_min_height(row);
            ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Truncate);
            let Some((index, newest)) = state.messages.iter().enumerate().last() else {
                // Nothing said (the stop's message dismissed): the stop itself.
                if let Some(stopped) = &stopped {
                    ui.colored_label(color_of(Level::Error), first_line(stopped))
                        .on_hover_text(stopped);
                }
                return;
            };
            if unfolded {
                return;
            }
            // The newest message first, whatever older one (the stop's) still
            // stands: the row says what just happened.
            if newest.level == Level::Error
                && ui.small_button("×").on_hover_text("dismiss").clicked()
            {
                dismissed = Some(index);
            }
            let folded = first_line(&newest.text);
            let more = count - 1;
            let hint = match (folded.len() < newest.text.len(), more) {
                (false, 0) => String::new(),
                (_, 0) => " … (click for all)".to_owned(),
                (_, more) => format!(" … (+{more} more) (click for all)"),
            };
            let stop_elsewhere = stopped.as_ref().is_some_and(|stopped| {
                !stopped.contains(first_line(&newest.text).trim_start_matches("simulation error: "))
            });
            if let Some(stopped) = stopped.as_ref().filter(|_| stop_elsewhere) {
                // A short reminder of the stop, its words on hover.
                ui.colored_label(color_of(Level::Error), "stopped")
                    .on_hover_text(stopped);
                ui.separator();
            }
            let response = ui.add(
                egui::Label::new(
                    egui::RichText::new(format!("{folded}{hint}")).color(color_of(newest.level)),
                )
                .truncate()
                .sense(egui::Sense::click()),
            );
            if !hint.is_empty() && response.clicked() {
                fold = Some(true);
            }
        },
    );
    if unfolded {
        all_messages_ui(ui, state, &mut dismissed, &mut fold);
    }
    if let Some(expanded) = fold {
        for message in state.messages.iter_mut() {
            message.expanded = expanded;
        }
    }
    if let Some(index) = dismissed {
        state.messages.dismiss(index);
    }
}

/// Every message in full (unfolded), each with its dismiss button (errors) and a
/// click that folds them again.
fn all_messages_ui(
    ui: &mut egui::Ui,
    state: &UiState,
    dismissed: &mut Option<usize>,
    fold: &mut Option<bool>,
) {
    for (index, message) in state.messages.iter().enumerate() {
        ui.horizontal_wrapped(|ui| {
            if message.level == Level::Error
                && ui.small_button("×").on_hover_text("dismiss").clicked()
            {
                *dismissed = Some(index);
            }
            let response = ui.add(
                egui::Label::new(egui::RichText::new(&message.text).color(color_of(message.level)))
                    .sense(egui::Sense::click()),
            );
            if response.on_hover_text("click to fold").clicked() {
                *fold = Some(false);
            }
        });
    }
}

/// The first line of `text`, cut at [`LONG_MESSAGE_CHARS`].
fn first_line(text: &str) -> String {
    text.lines()
        .next()
        .unwrap_or_default()
        .chars()
        .take(LONG_MESSAGE_CHARS)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_single_step_moves_the_shown_time() {
        assert_eq!(format_time(0.0001, 0.0001), "t = 0.00010 s");
        assert_eq!(format_time(0.0002, 0.0001), "t = 0.00020 s");
        assert_eq!(format_time(12.5, 0.0), "t = 12.50 s");
        assert_eq!(format_time(3.0, 0.02), "t = 3.000 s");
    }
}
