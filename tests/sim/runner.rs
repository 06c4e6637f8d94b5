//! The simulation thread: commands, snapshots, refusals, shutdown and crashes.

#![allow(clippy::unwrap_used)] // Test helpers: a panic is the failure report.

use crate::common;

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use flockfield::runner::{
    PredictionSettings, RunMode, RunnerError, SimCommand, SimEvent, SimHandle, SimRunner,
    SimSnapshot,
};
use flockfield::sim::{Flock, FormationPreset, FormationSpec, params::PerPair};

/// Waits (up to 10 s) until the newest snapshot satisfies `condition`.
fn wait_for(
    handle: &mut SimHandle,
    what: &str,
    condition: impl Fn(&SimSnapshot) -> bool,
) -> SimSnapshot {
    let started = Instant::now();
    loop {
        let snapshot = handle.latest().clone();
        if condition(&snapshot) {
            return snapshot;
        }
        assert!(
            started.elapsed() < Duration::from_secs(10),
            "timed out waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// Waits (up to 10 s) for the next event.
fn next_event(handle: &SimHandle) -> SimEvent {
    let started = Instant::now();
    loop {
        if let Some(event) = handle
            .drain_events(Duration::from_millis(2))
            .into_iter()
            .next()
        {
            return event;
        }
        assert!(
            started.elapsed() < Duration::from_secs(10),
            "timed out waiting for an event"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn spawn(name: &str) -> SimHandle {
    SimHandle::spawn(common::builtin(name), Box::new(|| {})).unwrap()
}

#[test]
fn runs_pauses_steps_and_resumes() {
    let mut handle = spawn("arrowhead");
    wait_for(&mut handle, "time to advance", |s| {
        s.frame.sim_time_secs > 0.05
    });
    handle.send(SimCommand::Pause(true)).unwrap();
    let paused = wait_for(&mut handle, "pause", |s| s.status.mode == RunMode::Paused);
    std::thread::sleep(Duration::from_millis(100));
    let still = handle.latest().clone();
    assert_eq!(
        still.frame.sim_time_secs, paused.frame.sim_time_secs,
        "paused time must not advance"
    );

    handle.send(SimCommand::StepOnce).unwrap();
    let stepped = wait_for(&mut handle, "one step", |s| {
        s.frame.step_index == paused.frame.step_index + 1
    });
    assert!(stepped.frame.sim_time_secs > paused.frame.sim_time_secs);
    assert_eq!(stepped.status.mode, RunMode::Paused);

    handle.send(SimCommand::Pause(false)).unwrap();
    wait_for(&mut handle, "resume", |s| {
        s.status.mode == RunMode::Running && s.frame.sim_time_secs > stepped.frame.sim_time_secs
    });
    assert!(handle.shutdown().is_none());
}

#[test]
fn speed_is_set_and_bad_speeds_are_refused() {
    let mut handle = spawn("arrowhead");
    handle.send(SimCommand::SetSpeed(20.0)).unwrap();
    wait_for(&mut handle, "speed 20", |s| s.status.speed == 20.0);
    handle.send(SimCommand::SetSpeed(f64::NAN)).unwrap();
    assert!(
        matches!(next_event(&handle), SimEvent::Refused(message) if message.contains("speed NaN"))
    );
    handle.send(SimCommand::SetSpeed(-1.0)).unwrap();
    assert!(matches!(next_event(&handle), SimEvent::Refused(_)));
    assert_eq!(handle.latest().status.speed, 20.0);
}

#[test]
fn parameter_and_formation_edits_apply_live() {
    let mut handle = spawn("arrowhead");
    let before = wait_for(&mut handle, "a snapshot", |s| s.frame.sim_time_secs > 0.0);
    let mut params = (**before.values.params.as_ref().unwrap()).clone();
    params.gains.alpha = PerPair::All(0.9);
    params.limits.v_max = 2.5;
    params.target.x = 45.0;
    handle
        .send(SimCommand::SetParams(Box::new(params.clone())))
        .unwrap();
    let edited = wait_for(&mut handle, "the edit", |s| {
        s.values.params.as_deref() == Some(&params)
    });
    let model = edited.values.model.as_ref().unwrap();
    assert!(model.alpha.iter().all(|&a| a == 0.9));
    assert_eq!(model.v_max, 2.5);
    assert_eq!(edited.frame.boids[0].target, [45.0, 24.0]);

    // A formation change moves the ghost targets at once.
    handle.send(SimCommand::Pause(true)).unwrap();
    let paused = wait_for(&mut handle, "pause", |s| s.status.mode == RunMode::Paused);
    let column = FormationSpec {
        preset: FormationPreset::Column,
        ..FormationSpec::default()
    };
    let mut reform = params.clone();
    reform.formation = column;
    handle
        .send(SimCommand::SetParams(Box::new(reform)))
        .unwrap();
    let reformed = wait_for(&mut handle, "the column", |s| {
        s.values.params.as_ref().unwrap().formation.preset == FormationPreset::Column
    });
    let leader = reformed.frame.boids[0].state;
    for (index, boid) in reformed.frame.boids.iter().enumerate().skip(1) {
        assert_eq!(
            boid.target,
            [leader.x - 3.0 * index as f64, leader.y],
            "boid {}",
            index + 1
        );
    }
    assert_eq!(reformed.frame.sim_time_secs, paused.frame.sim_time_secs);
}

#[test]
fn edits_that_leave_the_domain_are_refused_and_change_nothing() {
    let mut handle = spawn("arrowhead");
    handle.send(SimCommand::Pause(true)).unwrap();
    let before = wait_for(&mut handle, "pause", |s| s.status.mode == RunMode::Paused);
    let leader = before.frame.boids[0].state;

    // An obstacle dropped onto the leader.
    let mut params = (**before.values.params.as_ref().unwrap()).clone();
    params.obstacles[0].x = leader.x;
    params.obstacles[0].y = leader.y + 1.0;
    handle
        .send(SimCommand::SetParams(Box::new(params)))
        .unwrap();
    let SimEvent::Refused(message) = next_event(&handle) else {
        panic!("expected a refusal")
    };
    assert!(message.contains("outside the domain of L"), "{message}");
    assert!(
        message.contains("boid 1 is inside the avoidance ring of obstacle 1"),
        "{message}"
    );

    // A speed limit below a boid's current speed.
    let mut params = (**before.values.params.as_ref().unwrap()).clone();
    params.limits.v_max = 0.1;
    handle
        .send(SimCommand::SetParams(Box::new(params)))
        .unwrap();
    let SimEvent::Refused(message) = next_event(&handle) else {
        panic!("expected a refusal")
    };
    assert!(message.contains("speed limit"), "{message}");

    // A non-positive gain.
    let mut params = (**before.values.params.as_ref().unwrap()).clone();
    params.gains.beta = PerPair::All(-0.01);
    handle
        .send(SimCommand::SetParams(Box::new(params)))
        .unwrap();
    let SimEvent::Refused(message) = next_event(&handle) else {
        panic!("expected a refusal")
    };
    assert!(
        message.contains("`params.gains.beta` is -0.01"),
        "{message}"
    );

    // Larger boids that would overlap.
    let mut params = (**before.values.params.as_ref().unwrap()).clone();
    params.body.l1 = 4.0;
    handle
        .send(SimCommand::SetParams(Box::new(params)))
        .unwrap();
    let SimEvent::Refused(message) = next_event(&handle) else {
        panic!("expected a refusal")
    };
    assert!(message.contains("overlap"), "{message}");

    let after = handle.latest().clone();
    assert_eq!(after.values.params, before.values.params, "nothing changed");
    assert_eq!(after.frame.sim_time_secs, before.frame.sim_time_secs);
    assert_eq!(after.frame.boids, before.frame.boids);
}

#[test]
fn reset_and_load() {
    let mut handle = spawn("arrowhead");
    let first = wait_for(&mut handle, "time to advance", |s| {
        s.frame.sim_time_secs > 0.05
    });
    handle.send(SimCommand::Reset).unwrap();
    let reset = wait_for(&mut handle, "reset", |s| {
        s.frame.generation > first.frame.generation
    });
    assert!(reset.frame.sim_time_secs < first.frame.sim_time_secs);

    let circular = common::builtin("circular").scenario;
    handle.send(SimCommand::Load(Box::new(circular))).unwrap();
    let loaded = wait_for(&mut handle, "load", |s| {
        s.values.scenario_name == "circular"
    });
    assert_eq!(
        loaded.values.params.as_ref().unwrap().formation.preset,
        FormationPreset::Circle
    );

    let mut broken = common::builtin("circular").scenario;
    broken.scene.boids[1].x = broken.scene.boids[0].x;
    broken.scene.boids[1].y = broken.scene.boids[0].y;
    handle.send(SimCommand::Load(Box::new(broken))).unwrap();
    let SimEvent::Refused(message) = next_event(&handle) else {
        panic!("expected a refusal")
    };
    assert!(message.contains("overlap"), "{message}");
    assert_eq!(handle.latest().values.scenario_name, "circular");
}

/// The simulation thread on a built-in, with a waker that counts its calls.
fn spawn_counting_wakes(name: &str) -> (SimHandle, Arc<AtomicUsize>) {
    let wakes = Arc::new(AtomicUsize::new(0));
    let counter = wakes.clone();
    let handle = SimHandle::spawn(
        common::builtin(name),
        Box::new(move || {
            counter.fetch_add(1, Ordering::Relaxed);
        }),
    )
    .unwrap();
    (handle, wakes)
}

#[test]
fn snapshots_are_ordered_and_the_waker_runs() {
    let (mut handle, wakes) = spawn_counting_wakes("arrowhead");
    let mut last = handle.latest().clone();
    let started = Instant::now();
    let mut seen = 0;
    while started.elapsed() < Duration::from_millis(300) {
        let snapshot = handle.latest().clone();
        assert!(snapshot.frame.sequence >= last.frame.sequence);
        if snapshot.frame.sequence > last.frame.sequence {
            seen += 1;
            assert!(snapshot.frame.sim_time_secs >= last.frame.sim_time_secs);
            assert!(snapshot.frame.step_index >= last.frame.step_index);
            assert!(
                snapshot.frame.lyapunov <= last.frame.lyapunov * (1.0 + 1e-12),
                "L rose between snapshots"
            );
        }
        last = snapshot;
        std::thread::sleep(Duration::from_millis(1));
    }
    assert!(seen > 5, "only {seen} new snapshots in 300 ms");
    assert!(wakes.load(Ordering::Relaxed) >= seen);
}

#[test]
fn a_paused_simulation_publishes_and_wakes_only_when_something_changes() {
    let (mut handle, wakes) = spawn_counting_wakes("arrowhead");
    handle
        .send(SimCommand::SetPrediction(PredictionSettings {
            enabled: false,
            ..Default::default()
        }))
        .unwrap();
    handle.send(SimCommand::Pause(true)).unwrap();
    // Long enough for the pause and the cancelled prediction to be published.
    std::thread::sleep(Duration::from_millis(1500));
    assert_eq!(
        handle.latest().status.steps_per_sec,
        0.0,
        "a paused simulation reports steps/s it does not take"
    );
    let sequence = handle.latest().frame.sequence;
    let before = wakes.load(Ordering::Relaxed);
    std::thread::sleep(Duration::from_millis(1200));
    assert_eq!(
        wakes.load(Ordering::Relaxed),
        before,
        "a paused, untouched simulation woke the window"
    );
    assert_eq!(handle.latest().frame.sequence, sequence, "and published");
    // A command is a change: one step publishes and wakes.
    handle.send(SimCommand::StepOnce).unwrap();
    let started = Instant::now();
    while handle.latest().frame.sequence == sequence {
        assert!(
            started.elapsed() < Duration::from_secs(5),
            "no publish after a step"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    assert!(wakes.load(Ordering::Relaxed) > before);
}

#[test]
fn shutdown_joins_and_later_sends_fail() {
    // `shutdown` joins and reports a clean stop.
    assert!(
        spawn("arrowhead").shutdown().is_none(),
        "a clean shutdown reports no crash"
    );
    // A Shutdown command stops the thread; the handle's later sends fail.
    let handle = spawn("arrowhead");
    handle.send(SimCommand::Shutdown).unwrap();
    let started = Instant::now();
    let error = loop {
        match handle.send(SimCommand::Pause(true)) {
            Err(error) => break error,
            Ok(()) if started.elapsed() < Duration::from_secs(5) => {
                std::thread::sleep(Duration::from_millis(5));
            }
            Ok(()) => panic!("sends still succeed 5 s after Shutdown"),
        }
    };
    assert!(
        matches!(error, RunnerError::Stopped(_)),
        "{error}: the thread is gone"
    );
    // Dropping a handle also joins (no thread left behind).
    let started = Instant::now();
    drop(spawn("circular"));
    assert!(started.elapsed() < Duration::from_secs(2));
}

#[test]
fn a_panic_in_the_thread_is_reported() {
    let handle = SimHandle::spawn(
        common::builtin("arrowhead"),
        Box::new(|| panic!("waker exploded")),
    )
    .unwrap();
    assert_eq!(
        next_event(&handle),
        SimEvent::Crashed("waker exploded".to_owned())
    );
    assert_eq!(handle.crashed().as_deref(), Some("waker exploded"));
    let error = handle.send(SimCommand::Pause(true)).unwrap_err();
    assert!(error.to_string().contains("waker exploded"), "{error}");
}

#[test]
fn lockstep_runner_is_the_plain_flock_bit_for_bit() {
    let scenario = common::builtin("arrowhead");
    let mut runner = SimRunner::new(scenario.clone()).unwrap();
    let mut flock = Flock::new(&scenario).unwrap();
    // Lockstep frames land exactly on their times (the last step clipped).
    for k in 1..=100 {
        runner.advance_to(0.05 * f64::from(k)).unwrap();
        flock.advance_to(0.05 * f64::from(k)).unwrap();
        assert_eq!(flock.time_secs(), runner.flock().time_secs(), "frame {k}");
    }
    let snapshot = runner.snapshot();
    assert!((snapshot.frame.sim_time_secs - 5.0).abs() < 1e-9);
    for (index, boid) in snapshot.frame.boids.iter().enumerate() {
        assert_eq!(boid.state, flock.boid(index).unwrap(), "boid {}", index + 1);
    }
    // Live ticks take whole steps (none clipped to the tick), so the run does
    // not depend on the ticks: the same as stepping the flock freely.
    let mut runner = SimRunner::new(scenario.clone()).unwrap();
    let mut flock = Flock::new(&scenario).unwrap();
    let mut taken = 0;
    for _ in 1..=100 {
        taken += runner.advance(0.05, None).unwrap();
    }
    for _ in 0..taken {
        flock.step(f64::INFINITY).unwrap();
    }
    assert!(runner.flock().time_secs() >= 5.0);
    assert_eq!(flock.time_secs(), runner.flock().time_secs());
    let snapshot = runner.snapshot();
    for (index, boid) in snapshot.frame.boids.iter().enumerate() {
        assert_eq!(boid.state, flock.boid(index).unwrap(), "boid {}", index + 1);
    }
}

#[test]
fn a_refused_handover_says_why_on_its_first_line() {
    let mut runner = SimRunner::new(common::builtin("lane-merge")).unwrap();
    let Some(SimEvent::Refused(message)) = runner.apply(SimCommand::Handover(2)) else {
        panic!("a handover in a scenario of two flocks is refused");
    };
    let first = message.lines().next().unwrap();
    assert!(
        first.starts_with(
            "no handover to boid 3: `params.leader` is 3, but this scenario has 2 flocks"
        ),
        "{message}"
    );
    assert!(first.contains("boid 3 cannot take it here"), "{message}");
}

/// A flock too large for the set speed says it is behind, by how much; one
/// that keeps up, or is paused, says nothing.
#[test]
fn bug_a_run_that_could_not_keep_its_speed_did_not_say_it_was_behind() {
    // 150 boids: below the size whose pair rows go to the shared rayon pool,
    // which other tests of this binary keep busy.
    let boids = 150;
    assert!(boids < flockfield::sim::potential::PARALLEL_MIN_BOIDS);
    let scenario = flockfield::sim::Scenario::scaled_table_1(boids)
        .validate()
        .unwrap();
    let mut handle = SimHandle::spawn(scenario, Box::new(|| {})).unwrap();
    handle
        .send(SimCommand::SetPrediction(PredictionSettings {
            enabled: false,
            ..Default::default()
        }))
        .unwrap();
    // 150 boids take milliseconds a step: a thousand sim-s per s cannot be kept.
    handle.send(SimCommand::SetSpeed(1000.0)).unwrap();
    let behind = wait_for(&mut handle, "a measured speed", |s| {
        s.status.kept_speed.is_some()
    });
    let kept = behind.status.kept_speed.unwrap();
    assert!(
        kept < 0.5,
        "kept {kept} of 1000 sim-s per s with {boids} boids"
    );
    let text = flockfield::ui::status_ui::behind_text(&behind).unwrap();
    assert_eq!(text, format!("behind: {kept:.2}×"));
    handle.send(SimCommand::Pause(true)).unwrap();
    let paused = wait_for(&mut handle, "pause", |s| s.status.mode == RunMode::Paused);
    assert_eq!(paused.status.kept_speed, None);
    assert_eq!(flockfield::ui::status_ui::behind_text(&paused), None);
}

#[test]
fn a_run_that_keeps_its_speed_is_not_behind() {
    let mut handle = spawn("arrowhead");
    let kept = wait_for(&mut handle, "a measured speed", |s| {
        s.status.kept_speed.is_some()
    });
    let share = kept.status.kept_speed.unwrap();
    assert!(share > 0.9, "arrowhead at speed 1 kept {share} of it");
}

#[test]
fn the_scenario_in_force_has_the_loaded_start_and_the_live_values() {
    let mut runner = SimRunner::new(common::builtin("arrowhead")).unwrap();
    let loaded = runner.snapshot().values.scenario.clone().unwrap();
    let mut params = (*runner.snapshot().values.params.clone().unwrap()).clone();
    params.obstacles[0].y = 30.0;
    params.obstacles[1].radius = 2.0;
    runner.apply(SimCommand::SetParams(Box::new(params.clone())));
    let in_force = runner.snapshot().values.scenario_in_force().unwrap();
    assert_eq!(in_force.params, params, "the dragged disk where it is now");
    assert_eq!(in_force.scene, loaded.scene, "the start as loaded");
    assert_eq!(in_force.events, loaded.events);
    let still = runner.snapshot().values.scenario.clone().unwrap();
    assert_eq!(
        still.params.obstacles[0].y, 28.0,
        "the scenario as loaded keeps its values"
    );
}
