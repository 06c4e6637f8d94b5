//! The timeline along the bottom of the window: the recorded span, the
//! predicted span after it, keyframes, edits, refusals, errors, handovers and
//! scheduled events (those still ahead hollow), the run's
//! moments (split, rejoin, arrival, convergence; predicted ones hollow), the
//! branch point, the live end and a handle to drag.
//!
//! How it works: the bar maps sim time to x over the recorded span and the
//! prediction after it. A click or a drag sends `Seek(t)` (the simulation
//! shows that state exactly, from the nearest keyframe); ←/→ step through the
//! keyframes, Home and End jump to the start and to the live end (when no
//! text field has the keyboard).

use crate::runner::{EventKind, SimCommand, SimSnapshot, Timeline};
use crate::sim::metrics::Moments;
use crate::ui::{UiAction, UiState};

/// Height of the bar (points).
pub const BAR_HEIGHT: f32 = 26.0;

/// Height of the row of time labels under the bar (points).
pub const LABELS_HEIGHT: f32 = 13.0;

/// The bar has a time label at most every this many points.
const LABEL_SPACING: f32 = 70.0;

const RECORDED: egui::Color32 = egui::Color32::from_rgb(70, 90, 130);
const PREDICTED: egui::Color32 = egui::Color32::from_rgb(60, 70, 60);
const HANDLE: egui::Color32 = egui::Color32::from_rgb(255, 230, 0);
const LIVE: egui::Color32 = egui::Color32::from_rgb(255, 255, 255);

/// Colour of an event's marker.
pub fn event_color(kind: EventKind) -> egui::Color32 {
    match kind {
        EventKind::Edit => egui::Color32::from_rgb(110, 190, 255),
        EventKind::Refused => egui::Color32::from_rgb(255, 170, 70),
        EventKind::Error => egui::Color32::from_rgb(255, 80, 80),
        EventKind::Branch => egui::Color32::from_rgb(200, 140, 255),
        EventKind::Scheduled => egui::Color32::from_rgb(120, 230, 140),
        EventKind::Handover => egui::Color32::from_rgb(255, 215, 0),
    }
}

/// The moments with their names and colours (those of the scene's markers).
fn moments(
    moments: &Moments,
    converged_at: Option<f64>,
) -> [(&'static str, Option<f64>, egui::Color32); 4] {
    use crate::scene::marker_colors as c;
    let color = |rgb: [u8; 3]| egui::Color32::from_rgb(rgb[0], rgb[1], rgb[2]);
    [
        ("split", moments.split_at, color(c::SPLIT)),
        ("rejoin", moments.rejoined_at, color(c::REJOIN)),
        ("arrival", moments.arrived_at, color(c::ARRIVAL)),
        ("converged", converged_at, egui::Color32::WHITE),
    ]
}

/// A moment on the bar.
#[derive(Clone, Debug, PartialEq)]
pub struct MomentMark {
    /// "split", "rejoin", "arrival", "converged".
    pub name: &'static str,
    /// When (s).
    pub time_secs: f64,
    /// Its colour (the scene's marker's).
    pub color: egui::Color32,
    /// Predicted (hollow, ahead of the live end) or recorded (filled).
    pub predicted: bool,
}

/// What the bar draws, in sim time (apart from the painting, so that it can
/// be checked): the recorded span, the predicted span after it, and the moments.
#[derive(Clone, Debug, PartialEq)]
pub struct BarMarks {
    /// From the start to the live end: always drawn as recorded.
    pub recorded: (f64, f64),
    /// The prediction's span ahead of the live end, if it reaches past it.
    pub predicted: Option<(f64, f64)>,
    /// The moments: the recorded run's (filled) and the prediction's ahead of
    /// the live end (hollow).
    pub moments: Vec<MomentMark>,
}

/// The bar's marks (see [`BarMarks`]). Recorded time is drawn as recorded
/// whatever a prediction covers, and a prediction only ahead of the live end.
/// A moment the rules place in the past but the record can only tell later
/// (the split is the first crossing of the obstacles' line, known once a boid
/// crosses on the other side) is taken from a prediction that continues the
/// recorded run (the live run's future bit for bit) and drawn filled.
pub fn bar_marks(timeline: &Timeline, snapshot: &SimSnapshot) -> BarMarks {
    let recorded_until = timeline.head_secs.max(snapshot.status.head_secs);
    let recorded = (timeline.start_secs, recorded_until);
    let prediction = snapshot.status.prediction.as_deref();
    let predicted = prediction
        .filter(|p| p.end_secs > recorded_until)
        .map(|p| (p.start_secs.max(recorded_until), p.end_secs));
    let mut marks: Vec<MomentMark> = moments(&timeline.moments, timeline.converged_at)
        .into_iter()
        .filter_map(|(name, t, color)| {
            t.map(|time_secs| MomentMark {
                name,
                time_secs,
                color,
                predicted: false,
            })
        })
        .collect();
    if let Some(p) = prediction {
        let continues_the_record =
            !snapshot.status.scrubbed && p.start_secs <= recorded_until + 1e-9;
        for (name, t, color) in moments(&p.outcome.moments, p.outcome.converged_at) {
            let Some(time_secs) = t else { continue };
            let ahead = time_secs > recorded_until;
            let known = marks.iter().any(|mark| mark.name == name);
            if !known && (ahead || continues_the_record) {
                marks.push(MomentMark {
                    name,
                    time_secs,
                    color,
                    predicted: ahead,
                });
            }
        }
    }
    BarMarks {
        recorded,
        predicted,
        moments: marks,
    }
}

/// The time span the bar shows: the recorded run and the prediction after it.
pub fn shown_span(timeline: &Timeline, snapshot: &SimSnapshot) -> (f64, f64) {
    let start = timeline.start_secs;
    let mut end = timeline.head_secs.max(snapshot.status.head_secs);
    if let Some(prediction) = &snapshot.status.prediction {
        end = end.max(prediction.end_secs);
    }
    (start, end.max(start + 1.0))
}

/// The span the bar shows this frame: the run's span ([`shown_span`]) and no
/// less than what it showed before for the same run (a new prediction ending
/// sooner does not rescale the bar and move every marker); a new run (a load,
/// a reset) starts afresh.
pub fn stable_span(
    previous: Option<(u64, f64, f64)>,
    generation: u64,
    (start, end): (f64, f64),
) -> (f64, f64) {
    match previous {
        Some((shown_for, shown_start, shown_end))
            if shown_for == generation && shown_start == start =>
        {
            (start, end.max(shown_end))
        }
        _ => (start, end),
    }
}

/// Round times for the bar's labels: a step of 1, 2 or 5 × 10^k seconds with
/// labels at least `LABEL_SPACING` (70 points) apart on a bar `width` points wide, and
/// the multiples of it within the span.
pub fn label_times((start, end): (f64, f64), width: f32) -> Vec<f64> {
    let span = end - start;
    if !span.is_finite() || span <= 0.0 || width <= 0.0 {
        return Vec::new();
    }
    let most = (f64::from(width / LABEL_SPACING)).floor().max(1.0);
    let step = crate::numbers::round_step(span / most);
    let first = (start / step).ceil() as i64;
    let last = (end / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A time label: "0 s" at the start, plain numbers after it ("50", "100").
fn label_text(t: f64, first: bool) -> String {
    let number = crate::ui::number::format_significant(t, 6);
    if first { format!("{number} s") } else { number }
}

/// The keyframe time to go to from `now` with ← (`-1`) or → (`+1`).
pub fn neighbour_keyframe(timeline: &Timeline, head_secs: f64, now: f64, direction: i32) -> f64 {
    const EPS: f64 = 1e-9;
    if direction < 0 {
        timeline
            .keyframe_times
            .iter()
            .rev()
            .copied()
            .find(|&t| t < now - EPS)
            .unwrap_or(timeline.start_secs)
    } else {
        timeline
            .keyframe_times
            .iter()
            .copied()
            .find(|&t| t > now + EPS)
            .unwrap_or(head_secs)
            .min(head_secs)
    }
}

/// The timeline bar and its row of buttons; returns the seeks asked for.
pub fn timeline_ui(
    ui: &mut egui::Ui,
    state: &mut UiState,
    snapshot: &SimSnapshot,
) -> Vec<UiAction> {
    let mut actions = Vec::new();
    let Some(timeline) = snapshot.status.timeline.clone() else {
        return actions;
    };
    let now = snapshot.frame.sim_time_secs;
    let head = snapshot.status.head_secs;
    let seek = |t: f64, actions: &mut Vec<UiAction>| {
        actions.push(UiAction::Sim(SimCommand::Seek(t)));
    };
    // Keys, unless a text field has the keyboard.
    if ui.memory(|memory| memory.focused().is_none()) {
        let key = |key| ui.input_mut(|i| i.consume_key(egui::Modifiers::NONE, key));
        if key(egui::Key::ArrowLeft) {
            seek(neighbour_keyframe(&timeline, head, now, -1), &mut actions);
        } else if key(egui::Key::ArrowRight) {
            seek(neighbour_keyframe(&timeline, head, now, 1), &mut actions);
        } else if key(egui::Key::Home) {
            seek(timeline.start_secs, &mut actions);
        } else if key(egui::Key::End) {
            seek(head, &mut actions);
        }
    }
    ui.horizontal(|ui| {
        if ui
            .small_button("|<")
            .on_hover_text("the start (Home)")
            .clicked()
        {
            seek(timeline.start_secs, &mut actions);
        }
        if ui
            .small_button("<")
            .on_hover_text("previous keyframe (←)")
            .clicked()
        {
            seek(neighbour_keyframe(&timeline, head, now, -1), &mut actions);
        }
        if ui
            .small_button(">")
            .on_hover_text("next keyframe (→)")
            .clicked()
        {
            seek(neighbour_keyframe(&timeline, head, now, 1), &mut actions);
        }
        if ui
            .small_button(">|")
            .on_hover_text("the live end (End)")
            .clicked()
        {
            seek(head, &mut actions);
        }
        ui.monospace(format!("t = {now:8.2} s"));
        if snapshot.status.scrubbed {
            ui.colored_label(
                HANDLE,
                format!("viewing the past (live end {head:.2} s): play or edit to branch here"),
            );
        } else {
            ui.weak(format!(
                "recorded {:.1}–{:.1} s",
                timeline.start_secs, timeline.head_secs
            ));
        }
        if snapshot.status.branch > 0 {
            ui.weak(format!(
                "· branch {} from {:.2} s",
                snapshot.status.branch, snapshot.status.branch_time_secs
            ));
        }
    });
    bar(ui, state, snapshot, &timeline, &mut actions);
    actions
}

fn bar(
    ui: &mut egui::Ui,
    state: &mut UiState,
    snapshot: &SimSnapshot,
    timeline: &Timeline,
    actions: &mut Vec<UiAction>,
) {
    let width = ui.available_width().max(50.0);
    let (rect, response) =
        ui.allocate_exact_size(egui::vec2(width, BAR_HEIGHT), egui::Sense::click_and_drag());
    response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Slider, true, "timeline"));
    let (labels_rect, _) =
        ui.allocate_exact_size(egui::vec2(width, LABELS_HEIGHT), egui::Sense::hover());
    let generation = snapshot.frame.generation;
    let (start, end) = stable_span(
        state.timeline_span,
        generation,
        shown_span(timeline, snapshot),
    );
    state.timeline_span = Some((generation, start, end));
    let bar = Bar { rect, start, end };
    bar.labels(&ui.painter_at(labels_rect), labels_rect);
    let head = snapshot.status.head_secs;

    // A drag that begins on a scheduled event still ahead moves the event.
    let recorded_until = timeline.head_secs.max(head);
    if response.drag_started_by(egui::PointerButton::Primary)
        && let (Some(pointer), Some(schedule)) = (
            ui.input(|input| input.pointer.press_origin()),
            &snapshot.values.schedule,
        )
    {
        state.timeline_event_drag = schedule
            .events
            .iter()
            .find(|event| {
                event.at_secs > recorded_until && (bar.x_of(event.at_secs) - pointer.x).abs() <= 4.0
            })
            .map(|event| event.entry);
    }
    if let Some(entry) = state.timeline_event_drag {
        if response.drag_stopped() {
            state.timeline_event_drag = None;
            if let Some(pointer) = response.interact_pointer_pos().or(response.hover_pos()) {
                move_event(
                    state,
                    snapshot,
                    entry,
                    bar.event_time_at(pointer.x),
                    actions,
                );
            }
        }
        return paint_bar(ui, snapshot, timeline, &bar, &response, rect);
    }
    // A press seeks at once, a drag follows the pointer.
    // (the primary button: a right-click opens the schedule menu instead).
    let primary_down =
        response.is_pointer_button_down_on() && ui.input(|input| input.pointer.primary_down());
    if (primary_down || response.dragged_by(egui::PointerButton::Primary) || response.clicked())
        && let Some(pointer) = response.interact_pointer_pos()
    {
        let t = bar.t_of(pointer.x).clamp(timeline.start_secs, head);
        if state.last_seek.is_none_or(|last| (last - t).abs() > 1e-9) || response.clicked() {
            state.last_seek = Some(t);
            actions.push(UiAction::Sim(SimCommand::Seek(t)));
        }
    }
    if response.drag_stopped() {
        state.last_seek = None;
    }
    // A right-click schedules an event at its time (a scene edit: the run
    // restarts from t = 0 and the what-if runs through it).
    if response.secondary_clicked()
        && let Some(pointer) = response.interact_pointer_pos()
    {
        state.timeline_menu_secs = Some(bar.event_time_at(pointer.x));
    }
    response.context_menu(|ui| schedule_menu(ui, state, snapshot, actions));

    paint_bar(ui, snapshot, timeline, &bar, &response, rect);
}

/// Draws the bar: the spans, keyframes, events, moments, the branch point,
/// the live end and the handle, and its tooltip.
fn paint_bar(
    ui: &egui::Ui,
    snapshot: &SimSnapshot,
    timeline: &Timeline,
    bar: &Bar,
    response: &egui::Response,
    rect: egui::Rect,
) {
    let (start, end) = (bar.start, bar.end);
    let head = snapshot.status.head_secs;
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 3.0, egui::Color32::from_gray(28));
    let marks = bar_marks(timeline, snapshot);
    bar.band(&painter, marks.recorded, RECORDED);
    if let Some(span) = marks.predicted {
        bar.band(&painter, span, PREDICTED);
    }
    bar.keyframes(&painter, &timeline.keyframe_times);
    let pointer_x = response.hover_pos().map(|p| p.x);
    let mut hover: Vec<String> = Vec::new();
    for (t, kind, text) in timeline.events.iter() {
        let x = bar.x_of(*t);
        bar.triangle(&painter, x, event_color(*kind), false);
        if pointer_x.is_some_and(|px| (px - x).abs() <= 4.0) {
            hover.push(format!("{t:.2} s: {text}"));
        }
    }
    if let Some(schedule) = &snapshot.values.schedule {
        let recorded_until = timeline.head_secs.max(head);
        bar.scheduled(&painter, schedule, recorded_until, pointer_x, &mut hover);
    }
    bar.moments(&painter, &marks.moments, pointer_x, &mut hover);
    // The branch point.
    if snapshot.status.branch > 0 {
        let x = bar.x_of(snapshot.status.branch_time_secs);
        painter.line_segment(
            [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
            egui::Stroke::new(1.5, event_color(EventKind::Branch)),
        );
    }
    bar.live_end_and_handle(&painter, head, snapshot.frame.sim_time_secs);
    if let Some(px) = pointer_x {
        hover.insert(0, format!("t = {:.2} s", bar.t_of(px).clamp(start, end)));
    }
    if response.hovered() && !hover.is_empty() {
        response.clone().on_hover_text_at_pointer(hover.join("\n"));
    }
}

/// Scheduled event `entry` (its index among the scenario's `[[events]]`)
/// moved to `at` (a scene edit).
fn move_event(
    state: &mut UiState,
    snapshot: &SimSnapshot,
    entry: usize,
    at: f64,
    actions: &mut Vec<UiAction>,
) {
    let Some(mut edited) = crate::ui::scene_ui::scenario_in_force(snapshot, &state.params) else {
        return;
    };
    let Some(event) = edited.events.get_mut(entry) else {
        return;
    };
    if event.at == at {
        return;
    }
    event.at = at;
    crate::ui::scene_ui::load_edit(state, edited, actions);
}

/// The menu of a right-click on the bar: schedule a handover, a formation or
/// a gain change at its time, or remove the events there.
fn schedule_menu(
    ui: &mut egui::Ui,
    state: &mut UiState,
    snapshot: &SimSnapshot,
    actions: &mut Vec<UiAction>,
) {
    use crate::sim::events::EventSpec;
    let Some(at) = state.timeline_menu_secs else {
        ui.close();
        return;
    };
    let Some(scenario) = crate::ui::scene_ui::scenario_in_force(snapshot, &state.params) else {
        ui.close();
        return;
    };
    ui.label(format!("at t = {at} s:"));
    let mut chosen: Option<EventSpec> = None;
    let event = |changes: toml::Table, leader: Option<usize>| EventSpec {
        at,
        leader,
        changes,
    };
    let selected = state.selected;
    if ui
        .button(format!("boid {} takes the lead", selected + 1))
        .clicked()
    {
        chosen = Some(event(toml::Table::new(), Some(selected + 1)));
    }
    ui.menu_button("the formation becomes", |ui| {
        for preset in crate::sim::FormationPreset::ALL {
            if preset == crate::sim::FormationPreset::Custom {
                continue;
            }
            if ui.button(preset.name()).clicked() {
                let mut formation = toml::Table::new();
                formation.insert("preset".into(), preset.name().into());
                let mut changes = toml::Table::new();
                changes.insert("formation".into(), formation.into());
                chosen = Some(event(changes, None));
            }
        }
    });
    ui.menu_button("a gain changes", |ui| {
        let gains = &state.params.gains;
        for (key, name, value) in [
            ("alpha", "α", gains.alpha.uniform()),
            ("beta", "β", gains.beta.uniform()),
        ] {
            let Some(value) = value else { continue };
            for factor in [0.5, 2.0] {
                let new = value * factor;
                if ui.button(format!("{name} × {factor} (→ {new})")).clicked() {
                    let mut table = toml::Table::new();
                    table.insert(key.into(), new.into());
                    let mut changes = toml::Table::new();
                    changes.insert("gains".into(), table.into());
                    chosen = Some(event(changes, None));
                }
            }
        }
    });
    let here = scenario
        .events
        .iter()
        .filter(|event| (event.at - at).abs() < 1e-9)
        .count();
    let mut edited = None;
    if here > 0
        && ui
            .button(format!("remove the {here} event(s) here"))
            .clicked()
    {
        let mut without = scenario.clone();
        without.events.retain(|event| (event.at - at).abs() >= 1e-9);
        edited = Some(without);
    }
    if let Some(event) = chosen {
        let mut with = scenario.clone();
        with.events.push(event);
        with.events.sort_by(|a, b| a.at.total_cmp(&b.at));
        edited = Some(with);
    }
    if let Some(edited) = edited {
        crate::ui::scene_ui::load_edit(state, edited, actions);
        ui.close();
    }
}

/// The bar's rectangle and the span of time it shows.
struct Bar {
    rect: egui::Rect,
    start: f64,
    end: f64,
}

impl Bar {
    /// The pixel column of time `t`.
    fn x_of(&self, t: f64) -> f32 {
        self.rect.left() + ((t - self.start) / (self.end - self.start)) as f32 * self.rect.width()
    }

    /// The time at pixel column `x`.
    fn t_of(&self, x: f32) -> f64 {
        self.start + f64::from((x - self.rect.left()) / self.rect.width()) * (self.end - self.start)
    }

    /// The time an event placed at pixel column `x` gets: within the bar's
    /// span from t = 0, rounded to what a point of the bar resolves.
    fn event_time_at(&self, x: f32) -> f64 {
        let secs_per_point = (self.end - self.start) / f64::from(self.rect.width().max(1.0));
        let step = crate::numbers::view_resolution(secs_per_point);
        crate::numbers::round_to(self.t_of(x).clamp(0.0, self.end), step)
    }

    /// Round times under the bar, each under a tick ("0 s", "50", "100" …).
    fn labels(&self, painter: &egui::Painter, rect: egui::Rect) {
        let color = egui::Color32::from_gray(150);
        let font = egui::FontId::proportional(10.0);
        for (index, t) in label_times((self.start, self.end), self.rect.width())
            .into_iter()
            .enumerate()
        {
            let x = self.x_of(t);
            painter.line_segment(
                [egui::pos2(x, rect.top()), egui::pos2(x, rect.top() + 3.0)],
                egui::Stroke::new(1.0, color),
            );
            // Centred on its tick, kept inside the bar's ends.
            let text = label_text(t, index == 0);
            let galley = painter.layout_no_wrap(text, font.clone(), color);
            let left = crate::ui::label_left(x, galley.size().x, (rect.left(), rect.right()));
            painter.galley(egui::pos2(left, rect.top() + 2.0), galley, color);
        }
    }

    /// A band along the middle from one time to another (at least a pixel wide).
    fn band(&self, painter: &egui::Painter, (from, to): (f64, f64), color: egui::Color32) {
        let mid = self.rect.center().y;
        let left = self.x_of(from);
        let band = egui::Rect::from_x_y_ranges(
            left..=self.x_of(to).max(left + 1.0),
            (mid - 5.0)..=(mid + 5.0),
        );
        painter.rect_filled(band, 2.0, color);
    }

    /// Keyframes: small ticks below, at most one every 3 pixels.
    fn keyframes(&self, painter: &egui::Painter, times: &[f64]) {
        let step = (times.len() / (self.rect.width() as usize / 3).max(1)).max(1);
        for &t in times.iter().step_by(step) {
            let x = self.x_of(t);
            painter.line_segment(
                [
                    egui::pos2(x, self.rect.bottom() - 4.0),
                    egui::pos2(x, self.rect.bottom()),
                ],
                egui::Stroke::new(1.0, egui::Color32::from_gray(110)),
            );
        }
    }

    /// An event's triangle above the band at `x`: filled, or hollow (a scheduled one ahead).
    fn triangle(&self, painter: &egui::Painter, x: f32, color: egui::Color32, hollow: bool) {
        let points = vec![
            egui::pos2(x - 4.0, self.rect.top()),
            egui::pos2(x + 4.0, self.rect.top()),
            egui::pos2(x, self.rect.top() + 7.0),
        ];
        let (fill, stroke) = if hollow {
            (egui::Color32::TRANSPARENT, egui::Stroke::new(1.5, color))
        } else {
            (color, egui::Stroke::NONE)
        };
        painter.add(egui::Shape::convex_polygon(points, fill, stroke));
    }

    /// Scheduled events still ahead of the recorded run: hollow triangles.
    fn scheduled(
        &self,
        painter: &egui::Painter,
        schedule: &crate::sim::Schedule,
        recorded_until: f64,
        pointer_x: Option<f32>,
        hover: &mut Vec<String>,
    ) {
        for event in schedule
            .events
            .iter()
            .filter(|event| event.at_secs > recorded_until && event.at_secs <= self.end)
        {
            let x = self.x_of(event.at_secs);
            let kind = if event.leader.is_some() {
                EventKind::Handover
            } else {
                EventKind::Scheduled
            };
            self.triangle(painter, x, event_color(kind), true);
            if pointer_x.is_some_and(|px| (px - x).abs() <= 4.0) {
                let what = match event.leader {
                    Some(leader) => format!("boid {} takes the lead", leader + 1),
                    None => "parameter changes".to_owned(),
                };
                hover.push(format!(
                    "{:.2} s: scheduled events[{}]: {what}",
                    event.at_secs, event.entry
                ));
            }
        }
    }

    /// Moments: recorded ones filled, predicted ones hollow.
    fn moments(
        &self,
        painter: &egui::Painter,
        marks: &[MomentMark],
        pointer_x: Option<f32>,
        hover: &mut Vec<String>,
    ) {
        for mark in marks {
            let x = self.x_of(mark.time_secs);
            let at = egui::pos2(x, self.rect.center().y);
            if mark.predicted {
                painter.circle_stroke(at, 4.0, egui::Stroke::new(1.5, mark.color));
            } else {
                painter.circle_filled(at, 4.0, mark.color);
            }
            if pointer_x.is_some_and(|px| (px - x).abs() <= 4.0) {
                let predicted = if mark.predicted { "predicted " } else { "" };
                hover.push(format!("{:.2} s: {predicted}{}", mark.time_secs, mark.name));
            }
        }
    }

    /// The live end (a thin line) and the handle at the time shown.
    fn live_end_and_handle(&self, painter: &egui::Painter, head: f64, shown: f64) {
        let live = self.x_of(head);
        painter.line_segment(
            [
                egui::pos2(live, self.rect.top() + 2.0),
                egui::pos2(live, self.rect.bottom() - 2.0),
            ],
            egui::Stroke::new(1.0, LIVE),
        );
        let handle = egui::pos2(self.x_of(shown), self.rect.center().y);
        painter.rect_filled(
            egui::Rect::from_center_size(handle, egui::vec2(5.0, BAR_HEIGHT - 4.0)),
            1.5,
            HANDLE,
        );
    }
}
