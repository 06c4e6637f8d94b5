//! flockfield: a flock of car-like robots steered by the Lyapunov-based control
//! scheme of "Flocking of Multi-agents in Constrained Environments", splitting
//! around obstacles and rejoining, simulated exactly and drawn live or headless.
//!
//! This page is the map of the crate (`cargo doc --open`); the README is the
//! user's manual. Each module's own doc says what it holds and which test
//! guards it.
//!
//! # Layers
//!
//! ```text
//!  cli, main ──▶ simulate, sweep, figures, report, headless, invariants, app
//!                    │                                   │
//!                    ▼                                   ▼
//!  config (files) ─▶ sim (pure: f64, nalgebra)      ui (egui panel), scene ─▶ render (wgpu)
//!                    ▲                                   │
//!                    └──── runner (the sim thread) ◀─────┘
//! ```
//!
//! - [`sim`] is the simulation and nothing else: it never names wgpu, winit,
//!   egui or glam (CI greps for them, `tests/sim/architecture.rs` checks its
//!   imports have no cycle). Bottom to top: `problem`, `state`, `attraction`,
//!   `method`; `model` (the validated numbers of one run), `wall`, `domain`
//!   (the domain of L and how each barrier is worded); `potential` (L and its
//!   gradient), `control` (σ, η and the closed loop), `jacobian` (its
//!   structured Jacobian); `integrate` and `dense` (the steps and the solution
//!   between them); `metrics` (what a run reports), `ending` (how a run ended:
//!   the one stall rule); `params` (the scenario's live values, with `spec`,
//!   `per_boid`, `formation`, `handover`), `parking`, `events`, `reach` (how
//!   far an edit may move a repeller), `scenario` (the built-ins), `random`.
//! - [`config`] reads and writes scenario files (TOML) with every problem
//!   named by file, line and key; [`io`] writes files atomically (PNG, GIF,
//!   MP4 on worker threads); [`numbers`] is the one number formatter of
//!   everything a person reads, [`quantity`] the one table of what each
//!   figure of a run is called, with its unit.
//! - [`simulate`] runs a scenario to its summary and CSV (the rows formatted
//!   and written on a thread of their own, fed by a bounded channel), [`sweep`] maps the
//!   gain space over many runs (resumable shards on disk, a Slurm plan, a
//!   status read from the shards' files), [`figures`] and [`report`] draw the paper's
//!   figures and a web page, [`invariants`] checks random scenarios (a run
//!   the simulation stops counts as broken, with its reason).
//! - [`runner`] runs [`sim`] on a thread for the window; [`ui`] is the egui
//!   panel, [`scene`] makes a snapshot a drawing, [`render`] the wgpu
//!   renderer draws it, [`headless`] the offscreen frames of `render`, [`app`]
//!   the window that ties them.
//!
//! # The simulation
//!
//! - `sim::potential` evaluates L (4.3) and its exact gradient, the paper's
//!   f_1i … f_5i, including the leader's coupling through every ghost target
//!   and the cross terms G_j β_ji / V_ji². A unit test compares them with
//!   fourth-order central differences of L at random in-domain states
//!   (relative error ≤ 1e-6) for both attraction forms, per-pair gains and the
//!   parallel path. The O(n²) pair terms are exact (no cutoff: a cutoff would
//!   break dL/dt ≤ 0); the pair loop runs over structure-of-arrays rows in four
//!   vector lanes, and over rayon's threads from 192 boids on.
//! - `sim::control` turns the gradient into σ (4.1) and η (4.2) (the print's
//!   `l_l` is l_1) and the closed-loop field; a test checks
//!   dL/dt = −Σ (δ_i1 v_i² + δ_i2 ω_i²) exactly (plus ∂L/∂t when obstacles
//!   move).
//! - `sim::wall` is a wall segment's geometry (nearest point, the barrier's
//!   gradient); walls enter `potential`, `jacobian`'s obstacle sums, `domain`
//!   and the heat map like disks.
//! - `sim::integrate` has three adaptive embedded pairs: Dormand–Prince 5(4),
//!   the L-stable Rosenbrock 2(3) pair of MATLAB's `ode23s`, and Hairer &
//!   Wanner's RODAS 4(3) (`auto` gives it to the stiff `log` runs). Any step
//!   whose stages or result leave the domain of L is rejected and retried
//!   four times smaller, and so is one whose result comes closer to a barrier
//!   than f64 resolves (its value within 1024 of its own rounding,
//!   `Model::unresolved_barrier`; three steps in a row pressed there end the
//!   run); a step on which L rises by more than four of its roundings
//!   (`integrate::l_rounding`, which counts ψ and s too) is rejected and
//!   halved. A watchdog ends a run after 10⁵ trials without a step of progress
//!   (`IntegrateError::NoProgress`), so no run loops. Every stop message
//!   prints the last accepted state's numbers and names only a barrier that
//!   state is near (`Model::barrier_near`); `SimError::Unguarded` is the
//!   scheme's own exit from D(L): a boid on its target, where G_i weighs all
//!   its barriers to nothing (eq. 4.3), so a follower closing on a ghost
//!   target that moves at its own limit reaches that limit in finite time. The Rosenbrock methods take their
//!   Jacobian from `sim::jacobian`: a forward difference whose columns are
//!   structured (a move of boid j's state changes only boid j, its pairs and
//!   the leader), about three field evaluations instead of 5 n. `sim::lu`
//!   factorises their matrix W in place, in buffers made once per run: a
//!   boid's kinematics read only its own θ, v, ω, so the 3 n kinematic
//!   unknowns are eliminated per boid and the dense LU (nalgebra's own
//!   elimination steps) is on the Schur complement of the 2 n speeds; the
//!   shape is checked on each factorisation, and W is factorised whole where
//!   it does not hold.
//! - `sim::parking` is how the flock parks: the paper's scheme, or the slide
//!   (`parking = "slide"`): every target starts d back along its final
//!   heading and slides in, driven by a progress state s that descends L
//!   through a gate, so the heading follows the controlled point like a
//!   trailer and L stays a Lyapunov function (no switch, no clock); with it
//!   G_i measures the heading error on the circle (`HeadingTerm`); unit tests
//!   check ∂L/∂s against differences of L and dL/dt exactly. `figures` and
//!   `report` run a scenario with a non-zero t_i3 in both modes and draw the
//!   other's headings dashed (`figures::record::parking_comparison`).
//! - `sim::swarm` writes well-posed large flocks (`generate --boids N`):
//!   every boid at rest in its slot, slots 3 r_v apart, the disks and the
//!   target scaled with the flock; `sim::random` writes random scenarios.
//! - `sim::dense` is each accepted step's continuous solution (Dormand–Prince's
//!   4th-order extension, RODAS's 3rd-order one, cubic Hermite for ode23s), a
//!   root finder (Illinois) and a minimiser (Brent) on it.
//! - `sim::metrics` observes a run step by step and locates, on the dense
//!   output, the moments (formed, split, passed, rejoined, arrived,
//!   converged) and the continuous minima of every clearance and maxima of
//!   |v|, |ω|: the same observer serves `simulate`, the sweep, the what-if
//!   and the figures, so a run gives one answer at any sampling. The
//!   passages are measured along each flock's route (from its leader's start
//!   towards its target) and the obstacles' line across it, so a scene turned
//!   or shifted as a whole has the same moments.
//! - `sim::events` holds the scheduled events (`[[events]]`),
//!   `sim::params::handover` the re-basing of a handover; the `Flock` clips its
//!   step to land on each event's time and applies it as a live edit.
//!   `Flock::checkpoint` / `Flock::restore` continue a run bit for bit.
//!
//! # The window: two threads
//!
//! ```text
//!  main thread (winit loop, egui, wgpu)                    sim thread ("sim")
//!    panel ── SimCommand (bounded channel, never blocks) ──▶ SimRunner: commands, then steps
//!    render ◀── SimSnapshot (triple buffer, latest wins) ──  (wall dt × speed, capped work per tick)
//!    status ◀── SimEvent (bounded, drained ≤ 2 ms/frame) ──  refused edits, errors, crash
//!    redraw ◀── waker(): EventLoopProxy::send_event ───────  after a publish (paused: only a change)
//! ```
//!
//! The window draws only when something changed: running, every frame; paused
//! and at rest, on input, a new snapshot, a prediction's or a job's progress, or
//! a timer of egui's (a tooltip's delay, a message to expire), and otherwise
//! sleeps (`ControlFlow::Wait`/`WaitUntil`; 0.001 of a core). Each frame's
//! stages are timed (`ui::frame_times`: the status line's tooltip on
//! "frames/s"). On a CPU rasterizer egui's panels cost as much as the scene, so
//! egui runs and draws 10 times a second, or at once on input, and its drawing
//! is kept in a texture and copied into each frame's panel rectangles
//! (`app::painter::Painter::paint_with_kept_ui`); the heat map is drawn only
//! where the scene shows (`FrameData::field_area`), and while its inputs stay
//! the same it is drawn once and copied (`render::SceneRenderer::keep_field`).
//! Large flocks are held to budgets: the heat map's resolution to a budget of
//! field terms per frame (`render::upsample::budget_scale`, `render
//! --field-scale`), below 15 frames/s at its coarsest to every 4th frame
//! (`FrameData::field_hold`), the trails to a budget of points
//! (`scene::TRAIL_POINT_BUDGET`) and the predicted paths to a budget of
//! pieces (`scene::overlay::PATH_PIECE_BUDGET`: a longer piece each).
//!
//! - [`runner`] runs the core on a thread named `sim` with a capped clock (the
//!   simulation slows down rather than spirals) and reports a panic through
//!   the handle; without the thread (`SimRunner`) the same core runs in
//!   lockstep, deterministically. While paused it publishes (and wakes the
//!   window) only when something changed. `runner::history` records the run
//!   (keyframes every 2 s of sim time, every edit and refusal, under a byte
//!   cap) and replays any time exactly; `SimRunner` keeps the live end while
//!   the user looks at the past and branches when play or an edit continues
//!   from there. `runner::predict` is the what-if: the same `Flock::step` from
//!   a checkpoint with the values in force, on its own thread (`Predictor`),
//!   cancelled by a newer request.
//! - [`ui`] is the egui panel: it reads the newest snapshot and returns
//!   actions; it never touches the simulation's state. `ui::timeline_ui` is
//!   the bar along the bottom (a right-click schedules an event),
//!   `ui::prediction_ui` the what-if section, `ui::scene_ui` the scene's start.
//!   A scene edit (`sim::scene_edit`) is a load of the edited scenario: the
//!   runner validates it as a file and restarts from t = 0; the panel files
//!   it as one undo step (`UndoStep::Scene`).
//! - [`scene`] turns a snapshot into a drawing ([`render::FrameData`]): the
//!   only place where simulation data becomes f32/glam. Its parts are named
//!   by what they draw: `view` (the settings the panel edits), `trails`,
//!   `colour_range`, `framing` (bounds and camera fits), `overlay` (predicted
//!   and pinned paths), `shapes` (disks, rings, segments, capsules), `robot`,
//!   `palette`, `chrome` (colour bar, legend).
//! - [`render`] draws a [`render::FrameData`] into any texture view and knows
//!   nothing of the simulation: `heatmap` is a full-screen triangle whose
//!   fragment shader evaluates the field (CPU twin: `sim::potential::field_at`
//!   over `sim::potential::barrier_sums`; the module doc maps each WGSL
//!   function to its twin and to the paper's equation), `instances` draws
//!   every shape as instanced quads in one draw call, `text` lays out glyphs
//!   over an atlas, `upsample` draws the heat map smaller and stretches it
//!   when the window is slow. Every GPU struct has named fields (`gpu_data`),
//!   every code a shader compares against is a Rust enum whose WGSL constant
//!   `tests/gpu/shaders.rs` checks, and what steers the heat map's control
//!   flow is a pipeline constant, never a uniform (a uniform there made Mesa
//!   22.3's lavapipe recompile the shader every frame;
//!   `tests/memory_while_drawing.rs` guards it). `render::gpu` picks the
//!   adapter and turns any wgpu validation error during a frame into an error
//!   naming the adapter.
//! - [`app`] is the window, one room per job: `mod.rs` the winit
//!   `ApplicationHandler` (wiring only), `window.rs` the frame as a list of
//!   named steps, `actions.rs` what it does for each of the panel's actions,
//!   `surface.rs` the surface, `input.rs` what a click picks and what a drag
//!   edits, `scene_handles.rs` the scene editor's handles (starts, headings,
//!   slots) and their drags, `painter.rs` the scene then egui into one target,
//!   `offscreen.rs` the same drawing offscreen (tests, screenshots, the PNG
//!   export), `recording.rs` the Record button, `job.rs` the background jobs.
//!   Closing the window drops the `SimHandle`, which sends `Shutdown` and
//!   joins.
//!
//! # Adding a parameter
//!
//! One declaration carries each live number's key, meaning, unit, default,
//! validity rule and panel range: a `const ParamSpec` in
//! `src/sim/params/spec.rs`. The walk "add a gain κ that σ uses and the panel
//! edits" touches:
//!
//! 1. `src/sim/params/spec.rs`: `pub const KAPPA: ParamSpec = ParamSpec { key:
//!    "gains.kappa", … }` and `&KAPPA` in `LIVE` (its `section` puts the row in
//!    the panel and makes it a sweep axis; nothing else to write for either);
//! 2. `src/sim/params/mod.rs`: the field `kappa` in `Gains`,
//!    `kappa: spec::KAPPA.default.scalar()` in its `Default`, and
//!    `kappa: self.gains.kappa` where `validate` builds the `Model`
//!    (validation by the spec's rule is automatic);
//! 3. `src/sim/model.rs` (the `Model` field) and `src/sim/control.rs` (the
//!    formula in σ);
//! 4. if the heat map draws it: its field in `render::gpu_data::FieldParams`
//!    and the term in `shaders/heatmap.wgsl` (the GPU = CPU test in
//!    `render::heatmap` then fails until both agree).
//!
//! Forgetting the declaration fails `tests/ui/params_spec.rs` (it serialises
//! `SimParams` and names every key without one); a declaration whose row does
//! not show fails the same file's egui_kittest check.
//!
//! # Tests
//!
//! `cargo test --locked` runs the unit tests beside the code and six test
//! binaries by layer: `tests/sim` (the paper's scenarios and Tables 1–2, the
//! integrator, the Jacobian, walls, flocks, moving obstacles, handover,
//! scenario errors, the runner, history and prediction, random scenarios),
//! `tests/cli` (every subcommand through the binary, hostile input, full
//! disks, the fuzzers), `tests/ui` (the panel through egui_kittest), `tests/gpu`
//! (goldens on lavapipe and llvmpipe, the app offscreen and under Xvfb,
//! shaders, video), and two that measure this process's memory alone:
//! `tests/memory_while_drawing.rs` and `tests/edit_storm.rs`. GPU tests skip
//! with a warning without an adapter, except under `CI`, where that fails.
//! Benchmarks: `cargo bench --bench sim_step` (criterion).
#![warn(missing_docs)]

pub mod app;
pub mod cli;
pub mod config;
pub mod figures;
pub mod headless;
pub mod invariants;
pub mod io;
pub mod numbers;
pub mod quantity;
pub mod render;
pub mod report;
pub mod runner;
pub mod scene;
pub mod sim;
pub mod simulate;
pub mod sweep;
pub mod ui;
