//! The status line: time (with the step while paused), rates, L, clearances
//! now and since reset, the formation error, and the messages.

use crate::runner::{RunMode, SimSnapshot};
use crate::ui::UiState;
use crate::ui::messages::Level;
use crate::ui::number::format_number;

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

/// "0.218", or "—" when there is nothing to clear.
fn clearance(value: f64) -> String {
    if value.is_finite() {
        format!("{value:.3}")
    } else {
        "—".to_owned()
    }
}

/// The numbers of the status line.
fn numbers_ui(ui: &mut egui::Ui, state: &UiState, snapshot: &SimSnapshot) {
    ui.horizontal_wrapped(|ui| {
        if snapshot.mode == RunMode::Paused {
            ui.label(format!(
                "{} (paused; last step h = {} s)",
                format_time(snapshot.sim_time_secs, snapshot.last_step_secs),
                format_number(snapshot.last_step_secs)
            ));
        } else {
            ui.label(format_time(snapshot.sim_time_secs, 0.0));
        }
        ui.separator();
        ui.label(format!("{:.0} steps/s", snapshot.steps_per_sec));
        ui.separator();
        ui.label(format!("{:.0} frames/s", state.frames_per_sec));
        if state.field_scale > 1 {
            ui.label(format!(
                "(heat map at 1/{} resolution: below 30 frames/s)",
                state.field_scale
            ));
        }
        ui.separator();
        ui.label(format!("L = {:.4}", snapshot.lyapunov));
        ui.separator();
        ui.label(format!(
            "clearance now: obstacle {}, boid {}",
            clearance(snapshot.clearance.obstacle),
            clearance(snapshot.clearance.boid)
        ));
        if let Some(metrics) = &snapshot.metrics {
            ui.separator();
            ui.label(format!(
                "min since reset: obstacle {}, boid {}",
                clearance(metrics.min_obstacle_clearance),
                clearance(metrics.min_boid_clearance)
            ));
            ui.separator();
            ui.label(format!("formation error {:.3}", metrics.formation_error));
        }
        if snapshot.paced {
            ui.separator();
            ui.colored_label(
                egui::Color32::from_rgb(255, 80, 220),
                "slowed for the split and rejoin",
            );
        }
        if let Some(timeline) = &snapshot.timeline {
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
}

/// The status line (see the module doc); expired messages go.
pub fn status_ui(ui: &mut egui::Ui, state: &mut UiState, snapshot: &SimSnapshot) {
    numbers_ui(ui, state, snapshot);
    if let Some(error) = &snapshot.error {
        ui.colored_label(
            egui::Color32::from_rgb(255, 110, 110),
            format!("stopped: {error} (reset or edit to go on)"),
        );
    }
    let now = ui.input(|input| input.time);
    state.messages.tick(now);
    let mut dismissed = None;
    for (index, message) in state.messages.iter_mut().enumerate() {
        let color = match message.level {
            Level::Info => egui::Color32::from_rgb(170, 220, 170),
            Level::Refusal => egui::Color32::from_rgb(255, 200, 90),
            Level::Note => egui::Color32::from_rgb(150, 200, 255),
            Level::Error => egui::Color32::from_rgb(255, 110, 110),
        };
        ui.horizontal(|ui| {
            if message.level == Level::Error
                && ui.small_button("×").on_hover_text("dismiss").clicked()
            {
                dismissed = Some(index);
            }
            let long =
                message.text.contains('\n') || message.text.chars().count() > LONG_MESSAGE_CHARS;
            if long && !message.expanded {
                let first: String = message
                    .text
                    .lines()
                    .next()
                    .unwrap_or_default()
                    .chars()
                    .take(LONG_MESSAGE_CHARS)
                    .collect();
                let response = ui.add(
                    egui::Label::new(
                        egui::RichText::new(format!("{first} … (click for all)")).color(color),
                    )
                    .sense(egui::Sense::click()),
                );
                if response.clicked() {
                    message.expanded = true;
                }
            } else if long {
                let response = ui.add(
                    egui::Label::new(egui::RichText::new(&message.text).color(color))
                        .sense(egui::Sense::click()),
                );
                if response.on_hover_text("click to fold").clicked() {
                    message.expanded = false;
                }
            } else {
                ui.colored_label(color, &message.text);
            }
        });
    }
    if let Some(index) = dismissed {
        state.messages.dismiss(index);
    }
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
