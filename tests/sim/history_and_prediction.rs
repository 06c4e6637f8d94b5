//! the recorded history, the exact scrub, branches, the what-if
//! prediction (bit for bit the live run's future, latest-wins, cancellable),
//! presenter pacing and a bounded memory.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use std::sync::Arc;
use std::time::{Duration, Instant};

use flockfield::runner::history::{DEFAULT_CAP_BYTES, History, Keyframe};
use flockfield::runner::predict::{self, Status};
use flockfield::runner::{EventKind, Predictor, SimCommand, SimEvent, SimRunner};
use flockfield::sim::Ending;
use flockfield::sim::params::PerPair;
use flockfield::sim::{Flock, SimParams};

/// Runs the live simulation as the window's thread does: ticks of whole steps.
fn run_live(runner: &mut SimRunner, sim_secs: f64) {
    let end = runner.flock().time_secs() + sim_secs;
    while runner.flock().time_secs() < end {
        runner.advance(0.05, None).unwrap();
    }
}

fn params_of(runner: &mut SimRunner) -> SimParams {
    (**runner.snapshot().values.params.as_ref().unwrap()).clone()
}

#[test]
fn a_prediction_is_the_live_run_continuing_bit_for_bit() {
    for name in ["arrowhead", "circular"] {
        let mut runner = SimRunner::new(common::builtin(name)).unwrap();
        run_live(&mut runner, 7.0);
        // An edit: the prediction runs under the new values from the state now.
        let mut params = params_of(&mut runner);
        params.gains.alpha = PerPair::All(0.8);
        assert_eq!(runner.apply(SimCommand::SetParams(Box::new(params))), None);
        let prediction = runner.predict_now();
        assert!(prediction.is_final());
        assert!(prediction.steps > 100, "{name}: {} steps", prediction.steps);
        // The live run takes the same steps.
        for _ in 0..prediction.steps {
            assert_eq!(runner.apply(SimCommand::StepOnce), None);
        }
        let live = runner.flock().checkpoint();
        assert_eq!(live.time_secs, prediction.end_secs, "{name}");
        assert_eq!(
            live.state, prediction.end.state,
            "{name}: the states differ"
        );
        // Its sampled paths are the live positions at those times.
        let last = prediction.paths[0].last().unwrap();
        assert_eq!(*last, [live.state[0] as f32, live.state[1] as f32]);
    }
}

#[test]
fn the_prediction_thread_gives_the_same_prediction() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    run_live(&mut runner, 3.0);
    let here = runner.predict_now();
    let mut predictor = Predictor::spawn(Box::new(|| {})).unwrap();
    let request = runner.prediction_request();
    let id = predictor.request(
        request.checkpoint,
        request.params,
        request.model,
        request.horizon_secs,
        request.budget,
    );
    let there = wait_final(&predictor, id);
    assert_eq!(there.end.state, here.end.state);
    assert_eq!(there.outcome, here.outcome);
    assert_eq!(there.paths, here.paths);
}

fn wait_final(predictor: &Predictor, id: u64) -> Arc<flockfield::runner::Prediction> {
    let started = Instant::now();
    loop {
        if let Some(prediction) = predictor.latest()
            && prediction.id == id
            && prediction.is_final()
        {
            return prediction;
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "no final prediction {id}"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

#[test]
fn a_burst_of_edits_publishes_only_the_newest_prediction_and_stops_the_others() {
    let runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut predictor = Predictor::spawn(Box::new(|| {})).unwrap();
    let base = runner.prediction_request();
    let mut last = 0;
    let mut last_alpha = 0.0;
    for k in 0..25 {
        let mut params = (*base.params).clone();
        last_alpha = 0.5 + 0.01 * f64::from(k);
        params.gains.alpha = PerPair::All(last_alpha);
        let model = params.validate(10).unwrap();
        last = predictor.request(
            base.checkpoint.clone(),
            Arc::new(params),
            Arc::new(model),
            300.0,
            Some(Duration::from_secs(30)),
        );
        std::thread::sleep(Duration::from_micros(300));
    }
    let newest = wait_final(&predictor, last);
    assert!(
        newest.status == Status::Ended(Ending::Converged),
        "{:?}",
        newest.status
    );
    assert_eq!(newest.params.gains.alpha, PerPair::All(last_alpha));
    // Whatever ran for an older request stopped: every start ended, most by cancellation.
    let stats = predictor.stats();
    let ended = |s: &flockfield::runner::predict::PredictorStats| {
        (
            s.started.load(std::sync::atomic::Ordering::SeqCst),
            s.cancelled.load(std::sync::atomic::Ordering::SeqCst),
            s.finished.load(std::sync::atomic::Ordering::SeqCst),
        )
    };
    let (started, cancelled, finished) = ended(stats);
    assert_eq!(started, cancelled + finished, "a worker is still running");
    assert!(cancelled >= 1, "nothing was cancelled");
    assert_eq!(finished, 1, "only the newest ran to its end");
    // Nothing older is published afterwards.
    std::thread::sleep(Duration::from_millis(50));
    assert_eq!(predictor.latest().unwrap().id, last);
}

#[test]
fn a_scrub_shows_exactly_the_recorded_state_and_what_a_fresh_run_gives() {
    let scenario = common::builtin("arrowhead");
    let mut runner = SimRunner::new(scenario.clone()).unwrap();
    // The live state at some step boundary in the middle, to compare bit for bit.
    run_live(&mut runner, 23.0);
    let recorded = runner.flock().checkpoint();
    run_live(&mut runner, 20.0);
    let head = runner.flock().checkpoint();

    assert_eq!(runner.apply(SimCommand::Seek(recorded.time_secs)), None);
    let snapshot = runner.snapshot();
    assert!(snapshot.status.scrubbed);
    assert_eq!(snapshot.status.head_secs, head.time_secs);
    assert_eq!(runner.flock().checkpoint().state, recorded.state);

    // Between steps: what a fresh lockstep run to that time gives.
    let t = 31.337;
    assert_eq!(runner.apply(SimCommand::Seek(t)), None);
    assert_eq!(runner.flock().time_secs(), t);
    let mut fresh = SimRunner::new(scenario.clone()).unwrap();
    fresh.advance_to(t).unwrap();
    let rtol = scenario.scenario.params.integrator.rtol;
    for (a, b) in runner.flock().state().iter().zip(fresh.flock().state()) {
        assert!(
            (a - b).abs() <= 1e3 * rtol * (1.0 + b.abs()),
            "scrubbed {a} vs fresh {b}"
        );
    }

    // Out of the span: clamped to the start, and back to the live end bit for bit.
    assert_eq!(runner.apply(SimCommand::Seek(-5.0)), None);
    assert_eq!(runner.flock().time_secs(), 0.0);
    assert_eq!(runner.flock().state(), scenario.initial_state.as_slice());
    assert_eq!(runner.apply(SimCommand::Seek(1e9)), None);
    assert_eq!(runner.flock().checkpoint().state, head.state);
    assert!(!runner.snapshot().status.scrubbed);
    assert!(matches!(
        runner.apply(SimCommand::Seek(f64::NAN)),
        Some(SimEvent::Refused(_))
    ));
}

#[test]
fn a_refused_edit_at_a_scrubbed_state_changes_nothing() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    run_live(&mut runner, 30.0);
    let head = runner.flock().checkpoint();
    runner.apply(SimCommand::Seek(12.5));
    let before = runner.snapshot();
    let state = runner.flock().checkpoint();
    let mut params = params_of(&mut runner);
    params.limits.v_max = 0.1;
    let Some(SimEvent::Refused(message)) = runner.apply(SimCommand::SetParams(Box::new(params)))
    else {
        panic!("the edit was not refused")
    };
    assert!(message.contains("speed limit"), "{message}");
    assert!(message.contains("nothing changed"), "{message}");
    let after = runner.snapshot();
    assert_eq!(runner.flock().checkpoint().state, state.state);
    assert!(after.status.scrubbed, "a refusal must not branch");
    assert_eq!(after.status.branch, before.status.branch);
    assert_eq!(after.values.params, before.values.params);
    // The live end is still there.
    runner.apply(SimCommand::Seek(f64::INFINITY.min(1e9)));
    assert_eq!(runner.flock().checkpoint().state, head.state);
    // The refusal is on the timeline.
    let timeline = runner.snapshot().status.timeline.unwrap();
    assert!(
        timeline
            .events
            .iter()
            .any(|(t, kind, _)| *kind == EventKind::Refused && (*t - 12.5).abs() < 1e-9)
    );
}

#[test]
fn an_edit_at_a_scrubbed_state_branches_there() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    run_live(&mut runner, 30.0);
    runner.apply(SimCommand::Seek(10.0));
    let mut params = params_of(&mut runner);
    params.gains.alpha = PerPair::All(0.7);
    assert_eq!(
        runner.apply(SimCommand::SetParams(Box::new(params.clone()))),
        None
    );
    let snapshot = runner.snapshot();
    assert!(!snapshot.status.scrubbed);
    assert_eq!(snapshot.status.branch, 1);
    assert_eq!(snapshot.status.branch_time_secs, 10.0);
    let timeline = snapshot.status.timeline.unwrap();
    assert_eq!(timeline.head_secs, 10.0, "the old future is dropped");
    assert!(
        timeline
            .events
            .iter()
            .any(|(t, kind, _)| *kind == EventKind::Branch && *t == 10.0)
    );
    assert!(
        timeline
            .events
            .iter()
            .any(|(t, kind, _)| *kind == EventKind::Edit && *t == 10.0)
    );
    // The new branch replays exactly with its edit: run on, scrub back, compare.
    run_live(&mut runner, 5.0);
    let live = runner.flock().checkpoint();
    run_live(&mut runner, 5.0);
    runner.apply(SimCommand::Seek(live.time_secs));
    assert_eq!(runner.flock().checkpoint().state, live.state);
    assert_eq!(**runner.snapshot().values.params.as_ref().unwrap(), params);
    // Before the edit, the values then in force.
    runner.apply(SimCommand::Seek(5.0));
    assert_ne!(**runner.snapshot().values.params.as_ref().unwrap(), params);
    // Play from a scrubbed state branches too.
    runner.apply(SimCommand::Pause(false));
    assert_eq!(runner.snapshot().status.branch, 2);
}

#[test]
fn ten_minutes_of_history_for_ten_boids_fit_in_one_mib_and_a_cap_holds() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    run_live(&mut runner, 600.0);
    let bytes = runner.history().bytes();
    assert!(bytes <= 1024 * 1024, "{bytes} bytes for 10 minutes");
    assert!(
        bytes >= 300 * 400,
        "{bytes} bytes cannot hold 300 keyframes"
    );

    // A small cap: thinned, never over it, the start kept, scrubs still exact.
    let scenario = common::builtin("circular");
    let flock = Flock::new(&scenario).unwrap();
    let params = Arc::new(scenario.scenario.params.clone());
    let model = Arc::new(scenario.model.clone());
    let cap = 96 * 1024;
    let mut history = History::new(Keyframe::of(&flock, params.clone(), model.clone(), 0), cap);
    let mut flock = flock;
    let mut probe = None;
    while flock.time_secs() < 900.0 {
        flock.step(f64::INFINITY).unwrap();
        history.record_step(&flock, &params, &model);
        assert!(
            history.bytes() <= cap + 4096,
            "{} over the cap",
            history.bytes()
        );
        if probe.is_none() && flock.time_secs() > 33.3 {
            probe = Some(flock.checkpoint());
        }
    }
    let timeline = history.timeline();
    assert!(timeline.thinned);
    assert_eq!(timeline.keyframe_times[0], 0.0);
    assert!(DEFAULT_CAP_BYTES > cap);
    let probe = probe.unwrap();
    let (replayed, _, _) = history.replay_to(probe.time_secs).unwrap();
    assert_eq!(replayed.checkpoint().state, probe.state);
}

#[test]
fn pacing_slows_the_split_and_rejoin_and_only_them() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    runner.apply(SimCommand::SetPacing(true));
    runner.apply(SimCommand::SetSpeed(8.0));
    let prediction = runner.predict_now();
    let split = prediction.outcome.moments.split_at.unwrap();
    let rejoin = prediction.outcome.moments.rejoined_at.unwrap();
    assert!(split < rejoin);
    runner.note_prediction(&prediction);
    let mut slowed = Vec::new();
    while runner.flock().time_secs() < rejoin + 10.0 {
        runner.advance(0.05, None).unwrap();
        slowed.push((runner.flock().time_secs(), runner.effective_speed()));
    }
    for (t, speed) in slowed {
        let inside = t >= split - 2.0 && t <= rejoin + 2.0;
        assert_eq!(
            speed,
            if inside { 2.0 } else { 8.0 },
            "at t = {t} (split {split}, rejoin {rejoin})"
        );
    }
    runner.apply(SimCommand::SetPacing(false));
    assert_eq!(runner.effective_speed(), 8.0);
}

/// After the rejoin, a prediction that sees no split ahead leaves the speed
/// alone: the split behind it is no reason to slow what follows.
#[test]
fn bug_pacing_stayed_slowed_after_the_rejoin_when_an_edit_predicted_again() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    runner.apply(SimCommand::SetPacing(true));
    runner.apply(SimCommand::SetSpeed(8.0));
    runner.advance_to(74.0).unwrap();
    let moments = runner.flock().metrics().moments;
    assert!(moments.split_at.is_some() && moments.rejoined_at.is_some_and(|t| t < 72.0));
    // An edit (a gain nudged, as a drag would) asks for a new prediction from 74 s.
    let mut params = params_of(&mut runner);
    params.gains.alpha = PerPair::All(0.71);
    runner.apply(SimCommand::SetParams(Box::new(params)));
    let prediction = runner.predict_now();
    assert_eq!(prediction.outcome.moments.split_at, None);
    runner.note_prediction(&prediction);
    for _ in 0..40 {
        runner.advance(0.25, None).unwrap();
        assert!(
            !runner.paced() && runner.effective_speed() == 8.0,
            "slowed at t = {} with no split ahead (the last rejoined at {:?})",
            runner.flock().time_secs(),
            moments.rejoined_at
        );
    }
}

#[test]
fn a_large_flock_predicts_under_its_budget_and_says_how_far_it_got() {
    let scenario = flockfield::sim::Scenario::scaled_table_1(120)
        .validate()
        .unwrap();
    let runner = SimRunner::new(scenario).unwrap();
    let mut request = runner.prediction_request();
    request.budget = Some(Duration::from_millis(150));
    let mut progress = 0;
    let prediction = predict::predict(&request, &|| false, &mut |_| progress += 1);
    assert_eq!(prediction.status, Status::Budget);
    assert!(prediction.end_secs > 0.0);
    assert!(prediction.wall < Duration::from_secs(2));
    let text = prediction.progress_text(0.0);
    assert!(text.contains("budget ran out"), "{text}");
    assert!(progress >= 1, "no progress was reported");
    // Cut short, it diagnoses nothing it did not reach.
    assert_eq!(prediction.outcome.stall, None);
}

/// Bug: swarm-1000's what-if said "the time budget ran out at t = 0.9 s",
/// then "the leader stalls at (0.25, −0.00), 162.39 from its target", while
/// the live leader moved on: a prediction cut short by its 3 s budget was
/// judged for a stall over the little it had run. By default a prediction now
/// has no budget: it goes on in the background to its horizon, publishing its
/// progress as it goes.
#[test]
fn bug_a_large_flocks_prediction_reported_a_stall_after_its_budget_ran_out() {
    let scenario = flockfield::sim::Scenario::scaled_table_1(120)
        .validate()
        .unwrap();
    let runner = SimRunner::new(scenario).unwrap();
    let mut request = runner.prediction_request();
    assert_eq!(request.budget, None, "no budget by default");
    request.horizon_secs = 8.0;
    // A report after every step: how many come does not depend on the machine's speed.
    request.progress_every = std::time::Duration::ZERO;
    let mut progress = Vec::new();
    let prediction = predict::predict(&request, &|| false, &mut |partial| {
        progress.push(partial.end_secs);
    });
    assert!(matches!(
        prediction.status,
        Status::Ended(Ending::Unfinished | Ending::Stalled)
    ));
    assert!(prediction.end_secs >= 8.0 - 1e-9, "{}", prediction.end_secs);
    assert!(!progress.is_empty(), "no progress was published");
    assert!(
        progress.windows(2).all(|pair| pair[0] <= pair[1]),
        "{progress:?}"
    );
}

#[test]
fn live_ticks_of_whole_steps_keep_the_speed_right_when_steps_are_long() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    run_live(&mut runner, 250.0);
    let max_step = runner.flock().model().max_step_secs;
    assert!(
        runner.flock().next_step_secs() > 0.05,
        "the steps are short here"
    );
    let start = runner.flock().time_secs();
    for tick in 1..=300 {
        runner.advance(0.01, None).unwrap();
        let ahead = runner.flock().time_secs() - (start + 0.01 * f64::from(tick));
        assert!(
            (-(max_step + 0.01)..=max_step + 1e-9).contains(&ahead),
            "tick {tick}: {ahead} s off the clock"
        );
    }
}

#[test]
fn a_tick_that_adds_no_keyframe_or_event_shares_the_timeline_lists() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    run_live(&mut runner, 3.0);
    let before = runner.snapshot().status.timeline.unwrap();
    // One step: the head moves, the keyframes (every 2 s) and events do not.
    runner.apply(SimCommand::StepOnce);
    let after = runner.snapshot().status.timeline.unwrap();
    assert!(after.head_secs > before.head_secs);
    assert!(Arc::ptr_eq(&before.keyframe_times, &after.keyframe_times));
    assert!(Arc::ptr_eq(&before.events, &after.events));
    // A new keyframe and an event are published.
    run_live(&mut runner, 2.5);
    let mut params = params_of(&mut runner);
    params.gains.alpha = PerPair::All(0.7);
    runner.apply(SimCommand::SetParams(Box::new(params)));
    let later = runner.snapshot().status.timeline.unwrap();
    assert!(later.keyframe_times.len() > after.keyframe_times.len());
    assert!(later.events.len() > after.events.len());
}

#[test]
fn lockstep_frames_keep_only_their_landing_times_and_scrub_back_exactly() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let mut states = Vec::new();
    for frame in 1..=300 {
        runner.advance_to(0.1 * f64::from(frame)).unwrap();
        states.push(runner.flock().checkpoint());
    }
    // 30 s of frames every 0.1 s: keyframes every 2 s plus 8 bytes a landing,
    // not a keyframe a frame.
    let bytes = runner.history().bytes();
    assert!(bytes < 60 * 1024, "{bytes} bytes for 300 frames");
    // Any frame, between keyframes, comes back bit for bit.
    for frame in [7usize, 133, 255] {
        let recorded = &states[frame - 1];
        runner.apply(SimCommand::Seek(recorded.time_secs));
        assert_eq!(
            runner.flock().checkpoint().state,
            recorded.state,
            "frame {frame}"
        );
    }
}

#[test]
fn a_prediction_meets_the_scheduled_events_ahead_and_lists_them() {
    let mut runner = SimRunner::new(common::builtin("handover")).unwrap();
    run_live(&mut runner, 107.0);
    let prediction = runner.predict_now();
    assert_eq!(prediction.status, Status::Ended(Ending::Converged));
    let passed = &prediction.outcome.events_passed;
    assert_eq!(passed.len(), 1, "{passed:?}");
    assert_eq!(passed[0].time_secs, 200.0);
    assert!(passed[0].handover);
    let converged = prediction.outcome.converged_at.unwrap();
    assert!(
        converged > 200.0,
        "converged after the handover: {converged}"
    );
    assert!(prediction.end_secs >= converged, "{}", prediction.end_secs);
}

/// Bug: handover opened with "not converged within the horizon (300 s)":
/// its convergence is at 326 s, after the handover at 200 s. The default
/// horizon counts from the last scheduled event ahead, so the first
/// prediction, from t = 0, meets the convergence after it.
#[test]
fn bug_handover_opened_not_converged_within_the_default_horizon() {
    let runner = SimRunner::new(common::builtin("handover")).unwrap();
    let request = runner.prediction_request();
    assert_eq!(request.horizon_secs, predict::DEFAULT_HORIZON_SECS);
    let prediction = runner.predict_now();
    assert_eq!(
        prediction.status,
        Status::Ended(Ending::Converged),
        "{}",
        prediction.progress_text(0.0)
    );
    let converged = prediction.outcome.converged_at.unwrap();
    assert!(
        converged > predict::DEFAULT_HORIZON_SECS,
        "the case is a convergence past 300 s: {converged}"
    );
    assert_eq!(prediction.horizon_end_secs(request.horizon_secs), 500.0);
}

#[test]
fn the_outcome_is_told_from_the_time_shown_while_the_run_plays_on() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    run_live(&mut runner, 20.0);
    let prediction = runner.predict_now();
    let converged = prediction.outcome.converged_at.unwrap();
    let text = prediction.progress_text(20.0);
    assert!(
        text.contains(&format!(
            "converged at t = {converged:.1} s (in {:.1} s)",
            converged - 20.0
        )),
        "{text}"
    );
    let later = prediction.progress_text(converged + 30.0);
    assert!(later.contains("(reached)"), "{later}");
}

#[test]
fn walls_have_their_tightest_approach_in_the_prediction() {
    let mut runner = SimRunner::new(common::builtin("lane-merge")).unwrap();
    let prediction = runner.predict_now();
    let approach = prediction
        .outcome
        .wall_approach
        .expect("lane-merge has walls");
    assert!(
        approach.clearance > 0.0 && approach.clearance < 2.0,
        "{approach:?}"
    );
    assert!(
        prediction.outcome.obstacle_approach.is_none(),
        "no disks there"
    );
    // The same as the live run's minimum over the same span.
    run_live(&mut runner, prediction.end_secs);
    let live = runner.snapshot().frame.metrics.unwrap().min_wall_clearance;
    assert!(
        (live - approach.clearance).abs() < 0.05,
        "{live} vs {approach:?}"
    );
}
