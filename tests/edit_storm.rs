//! The live-edit storm: tens of thousands of random commands sent
//! to the simulation thread while it runs.
#![allow(clippy::unwrap_used)]

mod common;

use std::time::{Duration, Instant};

use flockfield::runner::{RunnerError, SimCommand, SimEvent, SimHandle};
use flockfield::sim::params::Obstacle;

/// Resident memory of this process (bytes), from /proc.
fn resident_bytes() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: u64 = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

/// What the thread reported, counted as it arrives (nothing kept but counts).
#[derive(Default)]
struct Reports {
    /// How often the certain refusal of command k was seen (index k).
    per_command: Vec<u8>,
    refusals: u64,
    crashed: bool,
}

impl Reports {
    fn extend(&mut self, events: Vec<SimEvent>) {
        for event in events {
            match event {
                SimEvent::Refused(message) => {
                    self.refusals += 1;
                    if let Some(k) = command_of(&message) {
                        if self.per_command.len() <= k {
                            self.per_command.resize(k + 1, 0);
                        }
                        self.per_command[k] = self.per_command[k].saturating_add(1);
                    }
                }
                SimEvent::Crashed(_) => self.crashed = true,
                SimEvent::Error(_) => {}
            }
        }
    }
}

/// The command k of a certain refusal's message, from the unique number the
/// storm put in it: speed 5000 + k, a handover to boid 1001 + k, v_max = −1 − k.
fn command_of(message: &str) -> Option<usize> {
    let number = |text: &str| text.trim().parse::<f64>().ok();
    let k = if let Some(rest) = message.strip_prefix("speed ") {
        number(rest.split(" is outside").next()?)? - 5000.0
    } else if let Some(rest) = message.strip_prefix("no handover to boid ") {
        number(rest.split(':').next()?)? - 1001.0
    } else {
        let at = message.find("`params.limits.v_max` is ")?;
        let rest = &message[at + "`params.limits.v_max` is ".len()..];
        -1.0 - number(rest.split(';').next()?)?
    };
    (k >= 0.0 && k.fract() == 0.0).then_some(k as usize)
}

/// Sends `command`, retrying while the queue is full; returns the longest
/// single `send` call and how many times it said Busy.
fn send(handle: &SimHandle, command: SimCommand, events: &mut Reports) -> (Duration, u64) {
    let mut longest = Duration::ZERO;
    let mut busy = 0;
    loop {
        let began = Instant::now();
        let result = handle.send(command.clone());
        longest = longest.max(began.elapsed());
        match result {
            Ok(()) => return (longest, busy),
            Err(RunnerError::Busy) => {
                busy += 1;
                // Like the window: retry, and read the events only now and then
                // (once a "frame"), so they can pile up meanwhile.
                if busy % 50 == 0 {
                    events.extend(handle.drain_events(Duration::from_millis(1)));
                }
                std::thread::sleep(Duration::from_micros(200));
            }
            Err(other) => panic!("send failed: {other}"),
        }
    }
}

#[test]
fn a_storm_of_live_edits_leaves_a_valid_simulation_and_reports_every_refusal_once() {
    let arrowhead = common::builtin("arrowhead");
    let circular = common::builtin("circular");
    let mut handle = SimHandle::spawn(arrowhead.clone(), Box::new(|| {})).unwrap();
    // Warm up (the first prediction, the history's first keyframes), then measure.
    std::thread::sleep(Duration::from_millis(300));
    let mut events = Reports::default();
    events.extend(handle.drain_events(Duration::from_millis(5)));
    let resident_before = resident_bytes();

    let mut rng = fastrand::Rng::with_seed(15);
    // FLOCKFIELD_STORM_COMMANDS sends more (a bigger storm outside CI).
    let commands: u64 = std::env::var("FLOCKFIELD_STORM_COMMANDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000);
    // Commands that must be refused (each with a unique number in its message).
    let mut must_refuse: Vec<usize> = Vec::new();
    let (mut longest_send, mut busy_total) = (Duration::ZERO, 0u64);
    let base = arrowhead.scenario.params.clone();
    let storm_began = Instant::now();
    for k in 0..commands {
        let command = match rng.u8(0..16) {
            // A valid gain edit.
            0..=2 => {
                let mut params = base.clone();
                params.gains.alpha = flockfield::sim::params::PerPair::All(0.3 + rng.f64());
                SimCommand::SetParams(Box::new(params))
            }
            // A gain that is not allowed (refused by validation).
            3 => {
                let mut params = base.clone();
                params.limits.v_max = -1.0 - k as f64;
                must_refuse.push(k as usize);
                SimCommand::SetParams(Box::new(params))
            }
            // An obstacle dropped on the leader (outside the domain of L, or not).
            4 => {
                let snapshot = handle.latest().clone();
                let leader = snapshot.frame.boids[0].state;
                let mut params = base.clone();
                params
                    .obstacles
                    .push(Obstacle::fixed(leader.x, leader.y, 1.0));
                SimCommand::SetParams(Box::new(params))
            }
            // A handover to a boid that does not exist.
            5 => {
                let boid = 1000 + k as usize;
                must_refuse.push(k as usize);
                SimCommand::Handover(boid)
            }
            6 => SimCommand::Handover(rng.usize(0..10)),
            7 => SimCommand::Pause(rng.bool()),
            8 => SimCommand::StepOnce,
            // A speed out of range, or in range.
            9 => {
                let speed = 5000.0 + k as f64;
                must_refuse.push(k as usize);
                SimCommand::SetSpeed(speed)
            }
            10 => SimCommand::SetSpeed(0.1 + 49.0 * rng.f64()),
            11 => SimCommand::Seek(60.0 * rng.f64()),
            12 if rng.u8(0..20) == 0 => SimCommand::Reset,
            13 if rng.u8(0..20) == 0 => SimCommand::Load(Box::new(
                if rng.bool() { &circular } else { &arrowhead }
                    .scenario
                    .clone(),
            )),
            _ => SimCommand::Pause(false),
        };
        let (longest, busy) = send(&handle, command, &mut events);
        longest_send = longest_send.max(longest);
        busy_total += busy;
        // Drained seldom, so the event queue (256) fills: no refusal may be lost then.
        if k % 1024 == 0 {
            events.extend(handle.drain_events(Duration::from_micros(200)));
        }
    }
    let storm_took = storm_began.elapsed();
    // Back to the scenario and let it run.
    let (longest, _) = send(
        &handle,
        SimCommand::Load(Box::new(arrowhead.scenario.clone())),
        &mut events,
    );
    longest_send = longest_send.max(longest);
    send(&handle, SimCommand::SetSpeed(4.0), &mut events);
    send(&handle, SimCommand::Pause(false), &mut events);
    let settle = Instant::now();
    while settle.elapsed() < Duration::from_secs(2) {
        events.extend(handle.drain_events(Duration::from_millis(20)));
    }
    let snapshot = handle.latest().clone();
    let resident_after = resident_bytes();

    // Every certain refusal reported, exactly once.
    for &k in &must_refuse {
        let count = events.per_command.get(k).copied().unwrap_or(0);
        assert_eq!(
            count, 1,
            "the refusal of command {k} was reported {count} times"
        );
    }
    assert!(!events.crashed, "the thread crashed");
    assert_eq!(handle.crashed(), None);

    // A valid, running simulation.
    assert!(snapshot.frame.sim_time_secs > 0.0, "the run did not go on");
    assert!(snapshot.frame.lyapunov.is_finite());
    let model = snapshot.values.model.clone().unwrap();
    let state: Vec<f64> = snapshot
        .frame
        .boids
        .iter()
        .flat_map(|b| {
            [
                b.state.x,
                b.state.y,
                b.state.theta,
                b.state.v,
                b.state.omega,
            ]
        })
        .chain(snapshot.frame.extra_state.iter().copied())
        .collect();
    model.check_domain(&state).unwrap();
    assert!(
        snapshot
            .frame
            .boids
            .iter()
            .all(|b| b.sigma.is_finite() && b.eta.is_finite())
    );

    // The sender never waited: the queue filled (`send` said Busy) and every
    // call returned at once (a second would be a block; scheduling noise is ms).
    assert!(busy_total > 0, "the storm never filled the command queue");
    assert!(
        longest_send < Duration::from_secs(1),
        "a send took {longest_send:?}"
    );
    let grown = resident_after as f64 - resident_before as f64;
    eprintln!(
        "storm: {commands} commands in {:.2} s, {} certain refusals of {} refusals reported, {busy_total} Busy answers, longest send {longest_send:?}, resident {:.1} → {:.1} MB",
        storm_took.as_secs_f64(),
        must_refuse.len(),
        events.refusals,
        resident_before as f64 / 1e6,
        resident_after as f64 / 1e6
    );
    // Memory back to where it started (the Load cleared the history; 16 MB of
    // allocator slack allowed).
    assert!(
        grown < 16e6,
        "resident memory grew by {:.1} MB",
        grown / 1e6
    );
    handle.shutdown();
}
