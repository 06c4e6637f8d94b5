//! egui_kittest starts a sweep, cancels one, and
//! clicks a cell of the map, and checks the commands sent.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use std::sync::Arc;
use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use flockfield::runner::{SimCommand, SimRunner};
use flockfield::sim::params::PerPair;
use flockfield::sweep::background::SweepJob;
use flockfield::sweep::{AxisSpec, Metric, Sweep};
use flockfield::ui::UiAction;

use crate::harness::{Draws, Panel, build, messages, press_and_release_at};

fn harness() -> Harness<'static, Panel> {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut harness = build(runner.snapshot(), egui::vec2(420.0, 2600.0), Draws::Panel);
    harness.run();
    harness.get_by_label("Sweep (map the gains)").click();
    harness.run();
    harness
}

fn small_sweep(t_end: f64, counts: (usize, usize)) -> Sweep {
    Sweep::new(
        common::builtin("arrowhead"),
        &[
            AxisSpec::parse(&format!("gains.beta=0.005:0.02:{}", counts.0)).unwrap(),
            AxisSpec::parse(&format!("gains.alpha=0.4:1.2:{}", counts.1)).unwrap(),
        ],
        t_end,
        Metric::FinalLeaderDistance,
        10_000,
    )
    .unwrap()
}

#[test]
fn run_sweep_asks_for_the_sweep_on_the_panel_axes() {
    let mut harness = harness();
    harness.get_by_label("Run sweep").click();
    harness.run();
    let requests: Vec<_> = std::mem::take(&mut harness.state_mut().actions)
        .into_iter()
        .filter_map(|a| match a {
            UiAction::StartSweep(request) => Some(request),
            _ => None,
        })
        .collect();
    assert_eq!(requests.len(), 1);
    let request = &requests[0];
    // Rows (the second parameter) first, then the columns.
    let texts: Vec<String> = request.axes.iter().map(ToString::to_string).collect();
    assert_eq!(
        texts,
        ["gains.beta=0.002:0.05:12:log", "gains.alpha=0.2:2:12"]
    );
    assert_eq!(request.metric, Metric::ConvergedAt);
    assert_eq!(request.t_end_secs, 300.0);
    // The window builds the same sweep from it.
    let sweep = Sweep::new(
        common::builtin("arrowhead"),
        &request.axes,
        300.0,
        request.metric,
        40_000,
    )
    .unwrap();
    assert_eq!(sweep.cell_count(), 144);
}

#[test]
fn cancel_stops_a_running_sweep() {
    let mut harness = harness();
    let job = SweepJob::start(small_sweep(300.0, (30, 30)), 1, Box::new(|| {})).unwrap();
    harness.state_mut().state.sweep.job = Some(job.clone());
    harness.run();
    harness.get_by_label("Cancel").click();
    harness.run();
    let cancel = std::mem::take(&mut harness.state_mut().actions)
        .into_iter()
        .any(|a| a == UiAction::CancelSweep);
    assert!(cancel, "Cancel sent nothing");
    // What the window does with it.
    job.cancel();
    let started = Instant::now();
    while !job.view().finished {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the sweep did not stop"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    let view = job.view();
    assert!(view.cancelled);
    assert!(view.done < 900, "it ran every cell: {}", view.done);
    harness.run();
    harness.get_by_label_contains("cancelled:");
}

#[test]
fn clicking_a_cell_applies_its_values_as_one_edit() {
    let mut harness = harness();
    let job = SweepJob::run_here(small_sweep(20.0, (2, 3)), 2);
    assert!(job.view().finished);
    harness.state_mut().state.sweep.job = Some(Arc::clone(&job));
    harness.run();
    harness.get_by_label_contains("6 cells in");
    let map = harness.get_by_label("sweep map").rect();
    // The top-right cell: the last alpha (column 2) and the last beta (row 1, drawn on top).
    let at = egui::pos2(
        map.right() - 0.5 * map.width() / 3.0,
        map.top() + 0.25 * map.height(),
    );
    press_and_release_at(&mut harness, at);
    let actions = std::mem::take(&mut harness.state_mut().actions);
    let commands: Vec<&SimCommand> = actions
        .iter()
        .filter_map(|a| match a {
            UiAction::Sim(command) => Some(command),
            _ => None,
        })
        .collect();
    // Bug: the cell was applied at the current t (61.6 s), so what followed
    // was not that cell's run: it starts from t = 0 (a reset), then the values.
    assert!(
        matches!(
            commands.as_slice(),
            [SimCommand::Reset, SimCommand::SetParams(_)]
        ),
        "{commands:?}"
    );
    let edits: Vec<_> = commands
        .iter()
        .filter_map(|command| match command {
            SimCommand::SetParams(params) => Some((**params).clone()),
            _ => None,
        })
        .collect();
    assert_eq!(edits.len(), 1, "one click, one edit");
    assert_eq!(edits[0].gains.alpha, PerPair::All(1.2));
    assert_eq!(edits[0].gains.beta, PerPair::All(0.02));
    // Everything else is the values in force.
    let mut expected = harness.state().state.params.clone();
    expected.gains.alpha = PerPair::All(1.2);
    expected.gains.beta = PerPair::All(0.02);
    assert_eq!(edits[0], expected);
    // The status line says what was applied, and the map marks the cell.
    let cell = harness
        .state()
        .state
        .sweep
        .applied
        .expect("the applied cell");
    assert_eq!(job.sweep.values(cell), [0.02, 1.2]);
    let said = messages(&harness);
    assert!(
        said.iter()
            .any(|m| m.contains("applied the sweep's cell from t = 0")
                && m.contains("gains.beta (β) = 0.02, gains.alpha (α) = 1.2")),
        "{said:?}"
    );
    // Sent to a run at 12 s: it is at t = 0 with the cell's values, as the sweep ran it.
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    while runner.flock().time_secs() < 12.0 {
        runner.advance(0.5, None).unwrap();
    }
    for action in actions {
        if let UiAction::Sim(command) = action {
            assert!(runner.apply(command).is_none(), "refused");
        }
    }
    assert_eq!(runner.flock().time_secs(), 0.0);
    assert_eq!(
        runner
            .snapshot()
            .values
            .params
            .as_ref()
            .unwrap()
            .gains
            .alpha,
        PerPair::All(1.2)
    );
    harness.run();
}

/// Bug: the map's caption read "converged at (s): inf … -inf" when no cell had
/// a value: it says there is none.
#[test]
fn bug_the_map_caption_read_inf_when_no_cell_had_a_value() {
    let mut harness = harness();
    // 20 s: arrowhead converges at 172 s, so no cell has a convergence time.
    let job = SweepJob::run_here(small_sweep(20.0, (2, 2)), 2);
    harness.state_mut().state.sweep.job = Some(Arc::clone(&job));
    harness.state_mut().state.sweep.metric = Metric::ConvergedAt;
    harness.run();
    let caption = harness.get_by_label_contains("converged at (s):");
    let text = format!(
        "{:?}",
        caption
            .accesskit_node()
            .label()
            .or(caption.accesskit_node().value())
    );
    assert!(text.contains("no cell has a value"), "{text}");
    assert!(!text.contains("inf"), "{text}");
}

/// Bug: the x labels sat at the cell edges at the ends and at a cell centre
/// in the middle: each is centred under its tick (a cell's centre), moved
/// only as far as keeps it inside the map.
#[test]
fn bug_the_map_x_labels_sat_at_cell_edges_at_the_ends() {
    use flockfield::ui::label_left;
    // A map from x = 50 to 350 of three cells; labels 24 wide.
    let (left, right, cell) = (50.0, 350.0, 100.0);
    for k in 0..3 {
        let tick = left + (k as f32 + 0.5) * cell;
        let start = label_left(tick, 24.0, (0.0, right));
        assert_eq!(
            start + 12.0,
            tick,
            "label {k} is not centred under its tick"
        );
    }
    // A label wider than the room right of the last tick stays inside.
    assert_eq!(label_left(340.0, 40.0, (0.0, right)), 310.0);
}

#[test]
fn the_sweep_map_fits_the_panel_and_names_its_axes() {
    let mut harness = harness();
    let job = SweepJob::run_here(small_sweep(20.0, (2, 3)), 2);
    harness.state_mut().state.sweep.job = Some(Arc::clone(&job));
    harness.run();
    let map = harness.get_by_label("sweep map").rect();
    let panel = harness.ctx.content_rect();
    let scroll_bar = harness.ctx.global_style().spacing.scroll.bar_width;
    assert!(
        map.right() <= panel.right() - scroll_bar,
        "{map:?} in {panel:?}"
    );
    assert!(
        map.left() > panel.left() + 30.0,
        "room for the y ticks: {map:?}"
    );
}

/// A sweep "on a cluster": shard 0 of 2 complete, shard 1 stopped with its
/// first `kept` rows (as a killed task leaves them), in `dir/shard_K`.
fn sharded_on_disk(dir: &std::path::Path, sweep: &Sweep, kept: usize) {
    use flockfield::sweep::{Shard, SweepOptions};
    let stop = std::sync::atomic::AtomicBool::new(false);
    for index in 0..2 {
        let options = SweepOptions {
            out_dir: dir.join(format!("shard_{index}")),
            jobs: 1,
            shard: Shard { index, count: 2 },
        };
        flockfield::sweep::run(sweep, &options, &stop, &|_, _| {}, &|_, _| {}).unwrap();
    }
    let shard = dir.join("shard_1");
    let text = std::fs::read_to_string(shard.join("sweep.csv")).unwrap();
    let partial: Vec<&str> = text.lines().take(1 + kept).collect();
    std::fs::write(shard.join("sweep.partial.csv"), partial.join("\n") + "\n").unwrap();
    std::fs::remove_file(shard.join("sweep.csv")).unwrap();
}

#[test]
fn a_sweep_directory_opened_in_the_panel_maps_the_cells_done_so_far_and_a_click_loads_one() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = small_sweep(20.0, (3, 4));
    sharded_on_disk(dir.path(), &sweep, 2);
    let mut harness = harness();
    let path = dir.path().to_str().unwrap().to_owned();
    harness.get_by_label("sweep dir").focus();
    harness.run();
    harness.get_by_label("sweep dir").type_text(&path);
    harness.run();
    harness.get_by_label("Open sweep").click();
    harness.run();
    // 6 cells of shard 0 and the first 2 of shard 1.
    harness.get_by_label(&format!("8 of 12 cells done in {path} (Reload for more)"));
    let job = harness.state().state.sweep.job.clone().unwrap();
    assert_eq!(
        job.sweep.id(),
        sweep.id(),
        "the sweep rebuilt from its files"
    );
    let view = job.view();
    let done: Vec<usize> = (0..12)
        .filter(|&cell| view.points[cell].is_some())
        .collect();
    // Shard 0 has the even cells, shard 1 kept its first two (1 and 3).
    assert_eq!(done, [0, 1, 2, 3, 4, 6, 8, 10]);
    // Each cell's numbers are those a run of the whole sweep gives.
    let whole = SweepJob::run_here(small_sweep(20.0, (3, 4)), 2).view();
    for &cell in &done {
        assert_eq!(
            format!("{:?}", view.points[cell]),
            format!("{:?}", whole.points[cell]),
            "cell {cell}"
        );
    }
    // A click on cell 1 (bottom row, second column) loads that cell's scenario.
    let map = harness.get_by_label("sweep map").rect();
    let at = egui::pos2(
        map.left() + 1.5 / 4.0 * map.width(),
        map.bottom() - 0.5 / 3.0 * map.height(),
    );
    press_and_release_at(&mut harness, at);
    let loads: Vec<flockfield::sim::Scenario> = std::mem::take(&mut harness.state_mut().actions)
        .into_iter()
        .filter_map(|a| match a {
            UiAction::Sim(SimCommand::Load(scenario)) => Some(*scenario),
            _ => None,
        })
        .collect();
    assert_eq!(loads, [sweep.cell_scenario(1)]);
    // A directory that is no sweep says so.
    harness.state_mut().state.sweep.open_dir.clear();
    harness.run();
    harness.get_by_label("sweep dir").focus();
    harness.run();
    harness
        .get_by_label("sweep dir")
        .type_text("/nonexistent/sweep");
    harness.run();
    harness.get_by_label("Open sweep").click();
    harness.run();
    let said = messages(&harness);
    assert!(
        said.iter()
            .any(|m| m.starts_with("cannot open the sweep: /nonexistent/sweep")),
        "{said:?}"
    );
}
