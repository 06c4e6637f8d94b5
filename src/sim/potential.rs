//! The Lyapunov function L (paper eq. 4.3) and its exact gradient, f_1i … f_5i.
//!
//! How it works, per boid i (0-based here; boid L = `Model::leader` leads, 0
//! unless leadership was handed over, and the equations below write it as 0):
//! - target (t_i1, t_i2): the leader's fixed target, or the ghost target
//!   (x_0 − a_i, y_0 − b_i) of a follower; Δx_i = x_i − t_i1, Δy_i = y_i − t_i2;
//! - H_i = Δx² + Δy² + v² + ω²; H_N = ½ ln(H + 1) (`log`) or H / 2 (`quadratic`),
//!   with c_i = ∂H_N/∂H · 2 = 1/(H+1) or 1;
//! - G_i = ½ (Δx² + Δy² + (θ_i − t_i3)²);
//! - R_i = Σ_k α_ik/W_ik + Σ_s γ_is/U_is + Σ_{j≠i} β_ij/V_ij (the repulsion sum),
//!   plus Σ_k α_wall,ik/W_wall,ik for the walls (`sim::wall`: W = ½(|p − c_k(p)|² −
//!   (h_k + r_v)²), whose gradient p − c_k(p) enters f_1, f_2 exactly as a disk's
//!   (x_i − o_k) does);
//! - L = Σ_i H_N,i + G_i R_i.
//! - A moving obstacle (`Model::obstacle_motion`) sits at o_k(τ), τ the clock
//!   (the state's last entry, τ' = 1), so W_ik depends on t and
//!   ∂L/∂t = Σ_i G_i Σ_k α_ik/W_ik² (x_i − o_k(t))·o_k'(t) (`Workspace::f_tau`);
//!   then dL/dt = −Σ (δ_i1 v_i² + δ_i2 ω_i²) + ∂L/∂t, which may be positive.
//!
//! The gradient (the paper's f-functions) follows by the chain rule:
//! - f_1i = (c_i + R_i) Δx_i − G_i Σ_k α_ik/W_ik² (x_i − o_k1)
//!   − Σ_{j≠i} (G_i β_ij + G_j β_ji)/V_ij² (x_i − x_j), and the leader also gets
//!   −Σ_{i≥1} (c_i + R_i) Δx_i because every ghost target moves with it;
//!   f_2i likewise in y;
//! - f_3i = R_i (θ_i − t_i3);
//! - f_4i = c_i + G_i γ_i1/U_i1² and f_5i = c_i + G_i γ_i2/U_i2², so that
//!   ∂L/∂v_i = f_4i v_i and ∂L/∂ω_i = f_5i ω_i.
//!
//! The boid pairs are the O(n²) part. They are evaluated exactly (no cutoff: a
//! cutoff would break dL/dt ≤ 0), each unordered pair once, over
//! structure-of-arrays data with four independent accumulator lanes so the
//! compiler vectorises it, and split among rayon's threads (zig-zag rows, equal
//! shares of the triangle, per-task sums added at the end) above
//! [`PARALLEL_MIN_BOIDS`] boids. The loop is built for AVX2 and AVX-512 as
//! well as the baseline and the CPU picks at run time ([`PairKernel`]); every
//! build gives the same bits.

use rayon::prelude::*;

use crate::sim::domain::{Barrier, DomainViolation};
use crate::sim::model::{BetaTable, Model, Motion, RepellerKind, Rotation, barrier_value};
use crate::sim::state::{BOID_DIM, OMEGA, THETA, V, X, Y};

/// From this many boids on, the pair rows are shared among rayon's threads.
/// Below it, the threads' start-up costs more than the rows (measured with
/// `cargo bench --bench sim_step`, 2 cores).
pub const PARALLEL_MIN_BOIDS: usize = 192;

/// The pair rows of a flock of [`PARALLEL_MIN_BOIDS`] or more are split into
/// this many tasks whatever the machine's threads: the tasks' sums are added
/// in task order, so a fixed split gives the same bits on every machine (the
/// split by rayon's thread count gave a 1-thread run other last bits than a
/// 2-thread one). Two: on this project's 2 cores more tasks only cost, and a
/// second thread already costs at 1000 boids about what it saves.
pub const PAIR_TASKS: usize = 2;

/// Which build of the pair kernel an evaluation runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PairKernel {
    /// The baseline x86-64 (SSE2) build, or the only one on other CPUs.
    Baseline,
    /// The build for the vector units this CPU has, chosen at run time
    /// (AVX-512 F/DQ/VL, else AVX2 with FMA, else the baseline): the same
    /// operations in the same order, so the same bits (no FMA contraction).
    Detected,
}

/// `FLOCKFIELD_PAIR_KERNEL=baseline` runs the baseline build (to compare).
pub const PAIR_KERNEL_VARIABLE: &str = "FLOCKFIELD_PAIR_KERNEL";

impl Default for PairKernel {
    /// [`Self::Detected`], unless [`PAIR_KERNEL_VARIABLE`] says `baseline`.
    fn default() -> Self {
        static CHOSEN: std::sync::OnceLock<PairKernel> = std::sync::OnceLock::new();
        *CHOSEN.get_or_init(|| match std::env::var(PAIR_KERNEL_VARIABLE).as_deref() {
            Ok("baseline") => Self::Baseline,
            _ => Self::Detected,
        })
    }
}

impl PairKernel {
    /// The vector units the detected build uses on this CPU, in words.
    pub fn detected_units() -> &'static str {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512dq")
                && std::arch::is_x86_feature_detected!("avx512vl")
                && std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                return "AVX-512 (F, DQ, VL)";
            }
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                return "AVX2";
            }
        }
        "baseline (no wider vector units found)"
    }
}

/// Scratch space and results of one evaluation, reused between calls.
#[derive(Clone, Debug, Default)]
pub struct Workspace {
    /// The pair kernel's build ([`PairKernel::default`]: the detected one).
    pub kernel: PairKernel,
    /// L at the evaluated state.
    pub lyapunov: f64,
    /// Smallest V_ij over all pairs (∞ with fewer than two boids).
    pub min_pair_v: f64,
    /// Smallest obstacle clearance, centre distance − (ro_k + r_v) (∞ without obstacles).
    pub min_obstacle_clearance: f64,
    /// Smallest wall clearance, distance to the segment − (h_k + r_v) (∞ without walls).
    pub min_wall_clearance: f64,
    /// ∂L/∂t: how fast L changes with the moving obstacles alone (0 when none moves).
    pub f_tau: f64,
    /// ∂L/∂x_i.
    pub f1: Vec<f64>,
    /// ∂L/∂y_i.
    pub f2: Vec<f64>,
    /// ∂L/∂θ_i.
    pub f3: Vec<f64>,
    /// f_4i (∂L/∂v_i = f_4i v_i).
    pub f4: Vec<f64>,
    /// f_5i (∂L/∂ω_i = f_5i ω_i).
    pub f5: Vec<f64>,
    /// σ_i, the translational acceleration (4.1).
    pub sigma: Vec<f64>,
    /// η_i, the rotational acceleration (4.2).
    pub eta: Vec<f64>,
    /// Boid i's own terms of L, H_N,i + G_i R_i (L is their sum).
    pub terms: Vec<f64>,
    /// Target x of each boid (the ghost target for followers).
    pub target_x: Vec<f64>,
    /// Target y of each boid.
    pub target_y: Vec<f64>,
    /// Final heading t_i3 of each boid (turned with the formation, see `Rotation`).
    pub target_theta: Vec<f64>,
    /// ∂L/∂ψ, the formation heading's gradient (0 unless `Rotation::Formation`).
    pub f_psi: f64,
    /// ∂L/∂s, the slide progress's gradient (0 without a slide; see `sim::parking`).
    pub f_slide: f64,
    /// The slide's gate χ = exp(−H̄/ρ_s²) (0 without a slide).
    pub slide_gate: f64,
    xs: Vec<f64>,
    ys: Vec<f64>,
    /// G_i (3.2) per boid: the weight of boid i's barriers in L.
    pub g: Vec<f64>,
    /// ∂(G_i's heading term)/∂θ_i, formed with G_i (see `HeadingTerm`).
    heading_slope: Vec<f64>,
    pair_rows: Vec<PairRow>,
    pair_tasks: Vec<PairSums>,
    /// −Σ_{i follows L} a_i Δ_i per flock: what its ghost targets add to its leader's f_1, f_2.
    flock_pull: Vec<[f64; 2]>,
    /// Each obstacle's centre and velocity at the evaluated τ (formed once per evaluation).
    obstacles_now: Vec<[f64; 4]>,
    /// Each wall (ends, half-thickness) and its velocity at the evaluated τ.
    walls_now: Vec<([f64; 5], [f64; 2])>,
}

/// What one boid's row of the pair loop yields.
#[derive(Clone, Copy, Debug, Default)]
struct PairRow {
    /// Σ_j β_ij / V_ij.
    repulsion: f64,
    /// Σ_j (G_i β_ij + G_j β_ji)/V_ij² (x_i − x_j).
    force_x: f64,
    /// Same in y.
    force_y: f64,
    /// min_j V_ij.
    min_v: f64,
}

impl Workspace {
    /// A workspace sized for `boid_count` boids.
    pub fn new(boid_count: usize) -> Self {
        let mut workspace = Self::default();
        workspace.resize(boid_count);
        workspace
    }

    fn resize(&mut self, n: usize) {
        for buffer in [
            &mut self.f1,
            &mut self.f2,
            &mut self.f3,
            &mut self.f4,
            &mut self.f5,
            &mut self.sigma,
            &mut self.eta,
            &mut self.terms,
            &mut self.target_x,
            &mut self.target_y,
            &mut self.target_theta,
            &mut self.xs,
            &mut self.ys,
            &mut self.g,
            &mut self.heading_slope,
        ] {
            buffer.resize(n, 0.0);
        }
        self.pair_rows.resize(n, PairRow::default());
    }
}

// ---------------------------------------------------------------------------

// A numerical kernel, long on purpose: the per-boid, pair and obstacle terms of L and
// their gradients fused in one pass over the state (split, it would walk the state twice).
/// Evaluates L and its gradient at `state`; fails if `state` is outside D(L).
pub fn evaluate(model: &Model, state: &[f64], ws: &mut Workspace) -> Result<(), DomainViolation> {
    let n = model.boid_count;
    ws.resize(n);
    if state.len() != model.state_len() || !state[BOID_DIM * n..].iter().all(|v| v.is_finite()) {
        return Err(DomainViolation::not_finite(0));
    }
    let boid = |i: usize| &state[BOID_DIM * i..BOID_DIM * (i + 1)];
    let leader_index = model.leader;
    let turning = model.rotation != Rotation::Fixed;
    let angle = model.formation_angle(state);
    let (angle_sin, angle_cos) = angle.sin_cos();
    let slide = model.slide.as_ref();
    let progress = model.slide_progress(state);
    // The slide measures G_i's heading error on the circle (see `HeadingTerm`).
    let heading_term = model.heading_term();

    // Per-boid terms: targets, G_i, and the structure-of-arrays copies (slices of
    // length n, as in the loop of the barriers below).
    let (target_x, target_y) = (&mut ws.target_x[..n], &mut ws.target_y[..n]);
    let (target_theta, g_all) = (&mut ws.target_theta[..n], &mut ws.g[..n]);
    let heading_slopes = &mut ws.heading_slope[..n];
    let (xs, ys) = (&mut ws.xs[..n], &mut ws.ys[..n]);
    for i in 0..n {
        let s = boid(i);
        if s.iter().any(|value| !value.is_finite()) {
            return Err(DomainViolation::not_finite(i));
        }
        let followed = model.leader_position_of(i, state);
        let [tx, ty, ttheta] = model.turned_target_with(i, followed, angle, (angle_sin, angle_cos));
        // The slide moves the target −s d w_i (see `sim::parking`).
        let [tx, ty] = slide.map_or([tx, ty], |slide| slide.moved(i, progress, [tx, ty]));
        target_x[i] = tx;
        target_y[i] = ty;
        target_theta[i] = ttheta;
        let dx = s[X] - tx;
        let dy = s[Y] - ty;
        let (heading, slope) = heading_term.value_and_slope(s[THETA] - ttheta);
        g_all[i] = 0.5 * (dx * dx + dy * dy) + heading;
        heading_slopes[i] = slope;
        xs[i] = s[X];
        ys[i] = s[Y];
    }

    // The O(n²) pair terms, each unordered pair once.
    let four_rv2 = 4.0 * model.protective_radius * model.protective_radius;
    let task_count = if n >= PARALLEL_MIN_BOIDS {
        PAIR_TASKS
    } else {
        1
    };
    ws.pair_tasks.resize_with(task_count, PairSums::default);
    {
        let (xs, ys, g, beta) = (&ws.xs, &ws.ys, &ws.g, &model.beta);
        let kernel = ws.kernel;
        let run = |(task, sums): (usize, &mut PairSums)| match kernel {
            // The body inlined here, built for the baseline CPU.
            PairKernel::Baseline => {
                pair_task(task, task_count, xs, ys, g, beta, four_rv2, sums);
            }
            PairKernel::Detected => {
                pair_task_detected(task, task_count, xs, ys, g, beta, four_rv2, sums);
            }
        };
        if task_count > 1 && rayon::current_num_threads() > 1 {
            ws.pair_tasks.par_iter_mut().enumerate().for_each(run);
        } else {
            ws.pair_tasks.iter_mut().enumerate().for_each(run);
        }
    }
    let (repulsion_scale, force_scale) = match model.beta {
        // In terms of w = 2 V: 1/V = 2/w, 1/V² = 4/w²; a uniform β factors out.
        BetaTable::Uniform(beta) => (2.0 * beta, 4.0 * beta),
        BetaTable::Dense { .. } => (2.0, 4.0),
    };
    let min_w = ws
        .pair_tasks
        .iter()
        .map(|task| task.min_w)
        .fold(f64::INFINITY, f64::min);
    for (i, row) in ws.pair_rows.iter_mut().enumerate() {
        let mut sum = PairRow::default();
        for task in &ws.pair_tasks {
            sum.repulsion += task.repulsion[i];
            sum.force_x += task.force_x[i];
            sum.force_y += task.force_y[i];
        }
        *row = PairRow {
            repulsion: repulsion_scale * sum.repulsion,
            force_x: force_scale * sum.force_x,
            force_y: force_scale * sum.force_y,
            min_v: 0.5 * min_w,
        };
    }

    let v_max2 = model.v_max * model.v_max;
    let omega_max2 = model.omega_max * model.omega_max;
    let m = model.obstacle_count();
    let mut lyapunov = 0.0;
    let mut min_pair_v = f64::INFINITY;
    let mut min_obstacle_clearance = f64::INFINITY;
    let mut min_wall_clearance = f64::INFINITY;
    let mut f_tau = 0.0;
    let time = model.time_of(state);
    // The obstacles where they are at τ, once (not once per boid).
    let moving = model.moving();
    let mut obstacles_now = std::mem::take(&mut ws.obstacles_now);
    obstacles_now.clear();
    obstacles_now.extend((0..m).map(|k| {
        let [x, y, _] = model.obstacles[k];
        match model.obstacle_motion.get(k) {
            Some(motion) if moving && *motion != Motion::Fixed => {
                let ([cx, cy], [vx, vy]) = motion.at([x, y], time);
                [cx, cy, vx, vy]
            }
            _ => [x, y, 0.0, 0.0],
        }
    }));
    let mut walls_now = std::mem::take(&mut ws.walls_now);
    walls_now.clear();
    walls_now.extend((0..model.wall_count()).map(|k| {
        if moving {
            model
                .wall_at(k, time)
                .unwrap_or((model.walls[k], [0.0, 0.0]))
        } else {
            (model.walls[k], [0.0, 0.0])
        }
    }));
    ws.flock_pull.clear();
    ws.flock_pull.resize(model.flock_count(), [0.0, 0.0]);
    // ∂L/∂φ through the followers' turned targets (see `Rotation`).
    let mut angle_force = 0.0;
    // Σ_i a_i (Δ_i · w_i) and Σ_i H_i, for the slide's ∂L/∂s and gate.
    let mut slide_pull = 0.0;
    let mut h_sum = 0.0;
    // The boids' arrays as slices of length n, so that indexing by i < n needs no
    // bounds check (through `ws` each access reloaded the Vec's length).
    let pair_rows = &ws.pair_rows[..n];
    let (target_x, target_y) = (&ws.target_x[..n], &ws.target_y[..n]);
    let (g_all, heading_slopes) = (&ws.g[..n], &ws.heading_slope[..n]);
    let terms = &mut ws.terms[..n];
    let (f1, f2, f3) = (&mut ws.f1[..n], &mut ws.f2[..n], &mut ws.f3[..n]);
    let (f4, f5) = (&mut ws.f4[..n], &mut ws.f5[..n]);
    let gammas = &model.gamma[..n];
    let flock_pull = &mut ws.flock_pull;
    for i in 0..n {
        let s = boid(i);
        let row = pair_rows[i];
        if row.min_v <= 0.0 || row.min_v.is_nan() {
            return Err(pair_violation(model, state, i));
        }
        min_pair_v = min_pair_v.min(row.min_v);
        let dx = s[X] - target_x[i];
        let dy = s[Y] - target_y[i];
        let g = g_all[i];

        let u1 = 0.5 * (v_max2 - s[V] * s[V]);
        if u1 <= 0.0 {
            return Err(DomainViolation {
                boid: i,
                barrier: Barrier::Speed,
                value: u1,
                actual: s[V].abs(),
                limit: model.v_max,
            });
        }
        let u2 = 0.5 * (omega_max2 - s[OMEGA] * s[OMEGA]);
        if u2 <= 0.0 {
            return Err(DomainViolation {
                boid: i,
                barrier: Barrier::TurnRate,
                value: u2,
                actual: s[OMEGA].abs(),
                limit: model.omega_max,
            });
        }
        let [gamma1, gamma2] = gammas[i];
        let alpha_row = &model.alpha[i * m..(i + 1) * m];
        let mut pull = Repulsion {
            sum: gamma1 / u1 + gamma2 / u2 + row.repulsion,
            fx: -row.force_x,
            fy: -row.force_y,
            f_tau,
        };
        for (k, ((now, ring), alpha)) in obstacles_now
            .iter()
            .zip(&model.obstacle_rings)
            .zip(alpha_row)
            .enumerate()
        {
            // A moving obstacle where it is at τ, with its velocity o'(τ).
            let offset = [s[X] - now[0], s[Y] - now[1]];
            let clearance = pull
                .add(offset, *ring, *alpha, g, moving.then_some([now[2], now[3]]))
                .map_err(|(value, actual)| DomainViolation {
                    boid: i,
                    barrier: Barrier::Obstacle(k),
                    value,
                    actual,
                    limit: *ring,
                })?;
            min_obstacle_clearance = min_obstacle_clearance.min(clearance);
        }
        // Walls: W = ½ (|p − c(p)|² − (h + r_v)²), ∂W/∂p = p − c(p) (see `sim::wall`).
        let wall_count = model.wall_count();
        let alpha_wall_row = &model.alpha_wall[i * wall_count..(i + 1) * wall_count];
        for (k, ((now, ring), alpha)) in walls_now
            .iter()
            .zip(&model.wall_rings)
            .zip(alpha_wall_row)
            .enumerate()
        {
            // A translating segment: ∂W/∂t = −(p − c(p))·v (c moves with it).
            let (wall, velocity) = now;
            let offset = crate::sim::wall::offset(wall, [s[X], s[Y]]);
            let clearance = pull
                .add(offset, *ring, *alpha, g, moving.then_some(*velocity))
                .map_err(|(value, actual)| DomainViolation {
                    boid: i,
                    barrier: Barrier::Wall(k),
                    value,
                    actual,
                    limit: *ring,
                })?;
            min_wall_clearance = min_wall_clearance.min(clearance);
        }
        let Repulsion {
            sum: repulsion,
            mut fx,
            mut fy,
            f_tau: f_tau_now,
        } = pull;
        f_tau = f_tau_now;

        let h = dx * dx + dy * dy + s[V] * s[V] + s[OMEGA] * s[OMEGA];
        let (attraction, c) = (model.attraction.value(h), model.attraction.slope(h));
        let term = attraction + g * repulsion;
        terms[i] = term;
        lyapunov += term;
        let a = c + repulsion;
        fx += a * dx;
        fy += a * dy;
        if let Some(slide) = slide {
            let [wx, wy] = slide.directions.get(i).copied().unwrap_or([0.0, 0.0]);
            slide_pull += a * (dx * wx + dy * wy);
            h_sum += h;
        }
        let heading_slope = heading_slopes[i];
        if !model.is_leader(i) {
            // The ghost target (x_L − a_i, y_L − b_i) moves with its flock's leader.
            let pull = &mut flock_pull[model.flock_index(i)];
            pull[0] -= a * dx;
            pull[1] -= a * dy;
            if turning {
                // Δ_i = x_i − x_1 + R(φ) o_i and Δθ_i = θ_i − φ − t_i3:
                // ∂Δ_i/∂φ = R'(φ) o_i, ∂Δθ_i/∂φ = −1.
                let [oa, ob] = model.offsets[i];
                let turn_x = -angle_sin * oa - angle_cos * ob;
                let turn_y = angle_cos * oa - angle_sin * ob;
                angle_force += a * (dx * turn_x + dy * turn_y) - repulsion * heading_slope;
            }
        }
        f1[i] = fx;
        f2[i] = fy;
        f3[i] = repulsion * heading_slope;
        f4[i] = c + g * gamma1 / (u1 * u1);
        f5[i] = c + g * gamma2 / (u2 * u2);
    }
    ws.obstacles_now = obstacles_now;
    ws.walls_now = walls_now;
    for (head, pull) in model.flocks.iter().zip(&ws.flock_pull) {
        if head.leader < n {
            ws.f1[head.leader] += pull[0];
            ws.f2[head.leader] += pull[1];
        }
    }
    ws.f_slide = 0.0;
    ws.slide_gate = 0.0;
    if let Some(slide) = slide {
        lyapunov += slide.energy(progress);
        ws.f_slide = slide.gradient(progress, slide_pull);
        ws.slide_gate = slide.gate(h_sum / n.max(1) as f64);
    }
    ws.f_psi = 0.0;
    match model.rotation {
        Rotation::Fixed => {}
        Rotation::LeaderHeading => {
            if let Some(f3) = ws.f3.get_mut(leader_index) {
                *f3 += angle_force;
            }
        }
        Rotation::Formation { stiffness, .. } => {
            // ½ κ_ψ (ψ − t_13)²: ψ turns towards the leader's final heading.
            let lag = angle - model.leader_final_theta();
            lyapunov += 0.5 * stiffness * lag * lag;
            ws.f_psi = stiffness * lag + angle_force;
        }
    }
    ws.lyapunov = lyapunov;
    ws.min_pair_v = min_pair_v;
    ws.min_obstacle_clearance = min_obstacle_clearance;
    ws.min_wall_clearance = min_wall_clearance;
    ws.f_tau = f_tau;
    Ok(())
}

/// Boid i's repulsion sum Σ α/W and its force, added to one repeller at a time: a disk
/// and a wall are the same barrier W = ½ (|p − c|² − ring²) about their nearest point c.
struct Repulsion {
    sum: f64,
    fx: f64,
    fy: f64,
    f_tau: f64,
}

impl Repulsion {
    /// Adds α/W for the repeller at `offset` = p − c (moving with `velocity`, if it
    /// moves); returns the clearance |p − c| − ring, or (W, |p − c|) outside D(L).
    #[inline(always)]
    fn add(
        &mut self,
        [ox, oy]: [f64; 2],
        ring: f64,
        alpha: f64,
        g: f64,
        velocity: Option<[f64; 2]>,
    ) -> Result<f64, (f64, f64)> {
        let distance2 = ox * ox + oy * oy;
        let w = 0.5 * (distance2 - ring * ring);
        if w <= 0.0 {
            return Err((w, distance2.sqrt()));
        }
        let inv_w = 1.0 / w;
        self.sum += alpha * inv_w;
        let coef = g * alpha * inv_w * inv_w;
        self.fx -= coef * ox;
        self.fy -= coef * oy;
        if let Some([vx, vy]) = velocity {
            // ∂(G α/W)/∂t = −G α/W² ∂W/∂t with ∂W/∂t = −(p − c)·c'.
            self.f_tau += coef * (ox * vx + oy * vy);
        }
        Ok(distance2.sqrt() - ring)
    }
}

/// The slow path: finds which pair of boid `i` overlaps.
fn pair_violation(model: &Model, state: &[f64], i: usize) -> DomainViolation {
    match model.check_domain(state) {
        Err(violation) => violation,
        // Rounding may put V at exactly 0 in one formula and not the other.
        Ok(()) => DomainViolation {
            boid: i,
            barrier: Barrier::Boid(i),
            value: 0.0,
            actual: 2.0 * model.protective_radius,
            limit: 2.0 * model.protective_radius,
        },
    }
}

/// Lanes of the pair loop: independent accumulators that the compiler vectorises.
const LANES: usize = 4;

/// Sums of one task of the symmetric pair loop, in terms of w = 2 V:
/// Σ β/w and Σ weight/w² (x_i − x_j) per boid, and the smallest w.
#[derive(Clone, Debug, Default)]
struct PairSums {
    repulsion: Vec<f64>,
    force_x: Vec<f64>,
    force_y: Vec<f64>,
    min_w: f64,
}

// A numerical kernel, long on purpose: the four-lane pair loop of one task (split, the
// lanes' accumulators would leave registers).
/// [`pair_task`] built for AVX-512 and for AVX2 + FMA as well as the
/// baseline, the build chosen at run time by the CPU's features (the
/// `multiversion` crate). The four lanes and their order are the source's;
/// Rust contracts no multiply-add into an FMA, so every build gives the same bits.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma"
))]
#[allow(clippy::too_many_arguments)] // One structure-of-arrays view of the flock.
fn pair_task_detected(
    task: usize,
    task_count: usize,
    xs: &[f64],
    ys: &[f64],
    g: &[f64],
    beta: &BetaTable,
    four_rv2: f64,
    sums: &mut PairSums,
) {
    pair_task(task, task_count, xs, ys, g, beta, four_rv2, sums);
}

/// Task `task` of `task_count`: rows i in a zig-zag order (t, 2T−1−t, 2T+t, …)
/// so that the triangle j > i splits into equal shares; each pair adds to
/// both its boids. Inlined into each build of [`pair_task_detected`] and,
/// for the baseline, into [`evaluate`].
#[allow(clippy::too_many_arguments)] // One structure-of-arrays view of the flock.
#[inline(always)]
fn pair_task(
    task: usize,
    task_count: usize,
    xs: &[f64],
    ys: &[f64],
    g: &[f64],
    beta: &BetaTable,
    four_rv2: f64,
    sums: &mut PairSums,
) {
    let n = xs.len();
    for buffer in [&mut sums.repulsion, &mut sums.force_x, &mut sums.force_y] {
        buffer.clear();
        buffer.resize(n, 0.0);
    }
    let mut min_w = [f64::INFINITY; LANES];
    let rows = (0..n).filter(|i| {
        let (round, slot) = (i / task_count, i % task_count);
        if round % 2 == 0 {
            slot == task
        } else {
            slot == task_count - 1 - task
        }
    });
    for i in rows {
        let (xi, yi, gi) = (xs[i], ys[i], g[i]);
        let others = i + 1..n;
        let mut row = Lanes::new();
        let (repulsion, force_x, force_y) = (
            &mut sums.repulsion[others.clone()],
            &mut sums.force_x[others.clone()],
            &mut sums.force_y[others.clone()],
        );
        let (xs_j, ys_j, g_j) = (&xs[others.clone()], &ys[others.clone()], &g[others.clone()]);
        match beta {
            BetaTable::Uniform(_) => {
                let (xc, xr) = xs_j.as_chunks::<LANES>();
                let (yc, yr) = ys_j.as_chunks::<LANES>();
                let (gc, gr) = g_j.as_chunks::<LANES>();
                let (rc, rr) = repulsion.as_chunks_mut::<LANES>();
                let (fxc, fxr) = force_x.as_chunks_mut::<LANES>();
                let (fyc, fyr) = force_y.as_chunks_mut::<LANES>();
                let chunks = xc
                    .iter()
                    .zip(yc)
                    .zip(gc)
                    .zip(rc.iter_mut().zip(fxc).zip(fyc));
                // The lanes' accumulators as locals, indexed by constants only, so that
                // they stay in vector registers (`Lanes::add`'s arithmetic, operation for
                // operation: β = 1 and β · 1/w = 1/w exactly). Written out on purpose:
                // calling `Lanes::add` on a local copy of the lanes measured 25 % slower
                // (`controls/1000` 1.17 ms against 0.93 ms, 2 cores).
                let (mut acc_r, mut acc_x, mut acc_y, mut acc_w) =
                    (row.repulsion, row.force_x, row.force_y, row.min_w);
                for (((x, y), gj), ((r, fx), fy)) in chunks {
                    let dx: [f64; LANES] = std::array::from_fn(|lane| xi - x[lane]);
                    let dy: [f64; LANES] = std::array::from_fn(|lane| yi - y[lane]);
                    let w: [f64; LANES] = std::array::from_fn(|lane| {
                        dx[lane] * dx[lane] + dy[lane] * dy[lane] - four_rv2
                    });
                    let inv: [f64; LANES] = std::array::from_fn(|lane| 1.0 / w[lane]);
                    let coef: [f64; LANES] =
                        std::array::from_fn(|lane| (gi + gj[lane]) * inv[lane] * inv[lane]);
                    let force_x: [f64; LANES] = std::array::from_fn(|lane| coef[lane] * dx[lane]);
                    let force_y: [f64; LANES] = std::array::from_fn(|lane| coef[lane] * dy[lane]);
                    for lane in 0..LANES {
                        acc_r[lane] += inv[lane];
                        acc_x[lane] += force_x[lane];
                        acc_y[lane] += force_y[lane];
                        acc_w[lane] = if w[lane] < acc_w[lane] {
                            w[lane]
                        } else {
                            acc_w[lane]
                        };
                    }
                    // j's shares as whole four-lane loads and stores (written lane by
                    // lane they were scalar, with shuffles: 60 % of the loop's time).
                    *r = std::array::from_fn(|lane| r[lane] + inv[lane]);
                    *fx = std::array::from_fn(|lane| fx[lane] - force_x[lane]);
                    *fy = std::array::from_fn(|lane| fy[lane] - force_y[lane]);
                }
                (row.repulsion, row.force_x, row.force_y, row.min_w) = (acc_r, acc_x, acc_y, acc_w);
                let rest = xr
                    .iter()
                    .zip(yr)
                    .zip(gr)
                    .zip(rr.iter_mut().zip(fxr).zip(fyr));
                for (lane, (((x, y), gj), ((r, fx), fy))) in rest.enumerate() {
                    let pair = row.add(lane, xi - x, yi - y, 1.0, 1.0, gi + gj, four_rv2);
                    *r += pair.repulsion_ji;
                    *fx -= pair.force_x;
                    *fy -= pair.force_y;
                }
            }
            BetaTable::Dense { rows, transposed } => {
                let beta_ij = &rows[i * n + i + 1..(i + 1) * n];
                let beta_ji = &transposed[i * n + i + 1..(i + 1) * n];
                let pairs = xs_j
                    .iter()
                    .zip(ys_j)
                    .zip(g_j)
                    .zip(beta_ij.iter().zip(beta_ji));
                let outputs = repulsion
                    .iter_mut()
                    .zip(force_x.iter_mut())
                    .zip(force_y.iter_mut());
                for (index, ((((x, y), gj), (b_ij, b_ji)), ((r, fx), fy))) in
                    pairs.zip(outputs).enumerate()
                {
                    let weight = gi * b_ij + gj * b_ji;
                    let pair = row.add(
                        index % LANES,
                        xi - x,
                        yi - y,
                        *b_ij,
                        *b_ji,
                        weight,
                        four_rv2,
                    );
                    *r += pair.repulsion_ji;
                    *fx -= pair.force_x;
                    *fy -= pair.force_y;
                }
            }
        }
        sums.repulsion[i] += row.repulsion.iter().sum::<f64>();
        sums.force_x[i] += row.force_x.iter().sum::<f64>();
        sums.force_y[i] += row.force_y.iter().sum::<f64>();
        for (lane, value) in row.min_w.iter().enumerate() {
            min_w[lane] = min_w[lane].min(*value);
        }
    }
    sums.min_w = min_w.iter().copied().fold(f64::INFINITY, f64::min);
}

/// What one pair gives its second boid j.
struct PairShare {
    repulsion_ji: f64,
    force_x: f64,
    force_y: f64,
}

/// Per-lane accumulators of the first boid i of a row.
struct Lanes {
    repulsion: [f64; LANES],
    force_x: [f64; LANES],
    force_y: [f64; LANES],
    min_w: [f64; LANES],
}

impl Lanes {
    fn new() -> Self {
        Self {
            repulsion: [0.0; LANES],
            force_x: [0.0; LANES],
            force_y: [0.0; LANES],
            min_w: [f64::INFINITY; LANES],
        }
    }

    /// One pair (i, j) in `lane`: adds i's share and returns j's. `weight` is
    /// G_i β_ij + G_j β_ji, the same for both; with w = d² − 4 r_v² = 2 V.
    #[allow(clippy::too_many_arguments)] // The scalars of one pair.
    #[inline(always)]
    fn add(
        &mut self,
        lane: usize,
        dx: f64,
        dy: f64,
        beta_ij: f64,
        beta_ji: f64,
        weight: f64,
        four_rv2: f64,
    ) -> PairShare {
        let w = dx * dx + dy * dy - four_rv2;
        let inv = 1.0 / w;
        self.repulsion[lane] += beta_ij * inv;
        let coef = weight * inv * inv;
        let (force_x, force_y) = (coef * dx, coef * dy);
        self.force_x[lane] += force_x;
        self.force_y[lane] += force_y;
        self.min_w[lane] = if w < self.min_w[lane] {
            w
        } else {
            self.min_w[lane]
        };
        PairShare {
            repulsion_ji: beta_ji * inv,
            force_x,
            force_y,
        }
    }
}

// ---------------------------------------------------------------------------

/// L at `state`, or why `state` is outside D(L).
pub fn lyapunov(model: &Model, state: &[f64]) -> Result<f64, DomainViolation> {
    let mut ws = Workspace::new(model.boid_count);
    evaluate(model, state, &mut ws)?;
    Ok(ws.lyapunov)
}

/// The barrier sums of boid `boid` at `point`, the others where `state` has
/// them and the obstacles where they are at `state`'s time: what R_i (3.3,
/// 3.4) adds up besides the speed terms. `None` inside a ring (outside D(L)).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BarrierSums {
    /// Σ_k α_ik / W_ik over the disks.
    pub disks: f64,
    /// Σ_k α_wall,ik / W_ik over the walls.
    pub walls: f64,
    /// Σ_{j≠i} β_ij / V_ij over the other boids.
    pub boids: f64,
}

impl BarrierSums {
    /// The disks' and walls' sum together.
    pub fn obstacles(&self) -> f64 {
        self.disks + self.walls
    }
}

/// The one reading of the disks', walls' and boids' barriers at a point
/// (the CPU field, the what-if's stall rule); `sim::potential::evaluate`
/// fuses the same terms with their gradients in its own loop for speed, and
/// `shaders/heatmap.wgsl` (`obstacle_terms`, `boid_terms`) mirrors this.
pub fn barrier_sums(
    model: &Model,
    state: &[f64],
    boid: usize,
    point: [f64; 2],
) -> Option<BarrierSums> {
    let n = model.boid_count;
    let mut sums = BarrierSums::default();
    for repeller in model.repellers_at(model.time_of(state)) {
        let w = barrier(repeller.offset(point), repeller.ring)?;
        let gain = model.repeller_gain(boid, repeller.kind)?;
        match repeller.kind {
            RepellerKind::Disk(_) => sums.disks += gain / w,
            RepellerKind::Wall(_) => sums.walls += gain / w,
        }
    }
    let two_rv = 2.0 * model.protective_radius;
    for j in (0..n).filter(|&j| j != boid) {
        let offset = [
            point[0] - state.get(BOID_DIM * j + X)?,
            point[1] - state.get(BOID_DIM * j + Y)?,
        ];
        let v = barrier(offset, two_rv)?;
        sums.boids += model.beta.get(n, boid, j) / v;
    }
    Some(sums)
}

/// [`barrier_value`] where it is positive; `None` on or inside the ring.
fn barrier(offset: [f64; 2], ring: f64) -> Option<f64> {
    let w = barrier_value(offset, ring);
    (w > 0.0).then_some(w)
}

/// How boid i is, for its own terms of L: where, how far its heading is off
/// its target's (Δθ_i = θ_i − t_i3), and its speeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// (x_i, y_i).
    pub position: [f64; 2],
    /// Δθ_i.
    pub heading_error: f64,
    /// v_i.
    pub v: f64,
    /// ω_i.
    pub omega: f64,
}

impl Pose {
    /// At `position`, at rest (v = ω = 0) and on its target's heading.
    pub fn at_rest(position: [f64; 2]) -> Self {
        Self {
            position,
            heading_error: 0.0,
            v: 0.0,
            omega: 0.0,
        }
    }
}

/// Boid i's own terms of L (4.3): H_N,i + G_i (R_i + Σ_s γ_is/U_is).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoidTerms {
    /// The attraction H_N,i.
    pub attraction: f64,
    /// G_i, which weighs every barrier.
    pub g: f64,
    /// Σ_s γ_is / U_is: the speed limits.
    pub speeds: f64,
    /// Σ α/W over the disks and walls and Σ β/V over the other boids.
    pub sums: BarrierSums,
}

impl BoidTerms {
    /// Their sum: boid i's share of L.
    pub fn total(&self) -> f64 {
        self.attraction + self.g * (self.speeds + self.sums.obstacles() + self.sums.boids)
    }
}

/// The one reading of boid `boid`'s own terms of L at `pose` (the CPU field,
/// the what-if's stall rule), the other boids and its (ghost) target where
/// `state` has them; `sim::potential::evaluate` fuses the same terms with
/// their gradients in its own loop for speed. `None` outside the domain.
pub fn boid_terms(model: &Model, state: &[f64], boid: usize, pose: Pose) -> Option<BoidTerms> {
    if boid >= model.boid_count || state.len() != model.state_len() {
        return None;
    }
    let leader = model.leader_position_of(boid, state);
    let [tx, ty, _] = model.turned_target_of(boid, leader, model.formation_angle(state));
    let [tx, ty] = match &model.slide {
        Some(slide) => slide.moved(boid, model.slide_progress(state), [tx, ty]),
        None => [tx, ty],
    };
    let Pose {
        position: [x, y],
        heading_error,
        v,
        omega,
    } = pose;
    let (dx, dy) = (x - tx, y - ty);
    let h = dx * dx + dy * dy + v * v + omega * omega;
    let (heading, _) = model.heading_term().value_and_slope(heading_error);
    let [gamma1, gamma2] = *model.gamma.get(boid)?;
    let u1 = 0.5 * (model.v_max * model.v_max - v * v);
    let u2 = 0.5 * (model.omega_max * model.omega_max - omega * omega);
    if u1 <= 0.0 || u2 <= 0.0 {
        return None;
    }
    Some(BoidTerms {
        attraction: model.attraction.value(h),
        g: 0.5 * (dx * dx + dy * dy) + heading,
        speeds: gamma1 / u1 + gamma2 / u2,
        sums: barrier_sums(model, state, boid, [x, y])?,
    })
}

/// What boid `boid` would feel at `point` at rest (v = ω = 0) and with
/// θ = t_i3: its attraction to its (ghost) target plus
/// G_i(p) (Σ_k α_ik/W_ik(p) + Σ_{j≠i} β_ij/V_ij(p) + Σ_s γ_is/U_is), the other
/// boids where `state` has them. `None` outside the domain (inside a ring).
///
/// This is the CPU twin of the heat-map shader.
pub fn field_at(model: &Model, state: &[f64], boid: usize, point: [f64; 2]) -> Option<f64> {
    boid_terms(model, state, boid, Pose::at_rest(point)).map(|terms| terms.total())
}

/// The flock's field at `point`: the minimum over boids of [`field_at`], or
/// `None` inside any obstacle's or boid's ring. CPU twin of the heat map's flock mode.
pub fn flock_field_at(model: &Model, state: &[f64], point: [f64; 2]) -> Option<f64> {
    let four_rv2 = 4.0 * model.protective_radius * model.protective_radius;
    for j in 0..model.boid_count {
        let bx = point[0] - state.get(BOID_DIM * j + X)?;
        let by = point[1] - state.get(BOID_DIM * j + Y)?;
        if bx * bx + by * by <= four_rv2 {
            return None;
        }
    }
    (0..model.boid_count)
        .map(|i| field_at(model, state, i, point))
        .try_fold(f64::INFINITY, |best, field| {
            field.map(|value| best.min(value))
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Attraction;
    use crate::sim::params::{PerBoid, PerPair};
    use crate::sim::scenario::Scenario;
    use crate::sim::state::BOID_DIM;

    /// SplitMix64: a tiny deterministic generator for test states.
    struct Rng(u64);

    impl Rng {
        fn next_f64(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 53) as f64
        }

        fn uniform(&mut self, low: f64, high: f64) -> f64 {
            low + (high - low) * self.next_f64()
        }
    }

    /// A random state near Table 1's start, inside D(L).
    fn random_state(model: &Model, base: &[f64], rng: &mut Rng) -> Vec<f64> {
        random_state_within(model, base, rng, 1.0)
    }

    /// A random state inside D(L) with positions moved by at most `reach` from `base`.
    fn random_state_within(model: &Model, base: &[f64], rng: &mut Rng, reach: f64) -> Vec<f64> {
        for _ in 0..10_000 {
            let mut state = base.to_vec();
            for block in state.chunks_exact_mut(BOID_DIM) {
                block[X] += rng.uniform(-reach, reach);
                block[Y] += rng.uniform(-reach, reach);
                block[THETA] = rng.uniform(-3.0, 3.0);
                block[V] = rng.uniform(-0.9, 0.9) * model.v_max;
                block[OMEGA] = rng.uniform(-0.9, 0.9) * model.omega_max;
            }
            // The formation heading ψ, where the model has one.
            for psi in state.iter_mut().skip(BOID_DIM * model.boid_count) {
                *psi = rng.uniform(-3.0, 3.0);
            }
            // Keep a margin from the barriers, where finite differences of 1/W cannot resolve anything.
            let mut ws = Workspace::new(model.boid_count);
            if evaluate(model, &state, &mut ws).is_ok()
                && ws.min_pair_v > 0.1
                && ws.min_obstacle_clearance > 0.1
            {
                return state;
            }
        }
        panic!("no random state inside D(L) within {reach} of the base state");
    }

    /// Step of the finite differences along component `index`.
    fn fd_step(state: &[f64], index: usize) -> f64 {
        2e-5 * state[index].abs().max(1.0)
    }

    /// Relative error of `numeric` against `analytic`, where the rounding of
    /// the differences of L (about ε |L| / h) counts as part of the scale.
    fn relative_error(analytic: f64, numeric: f64, lyapunov: f64, h: f64) -> f64 {
        let rounding = 10.0 * f64::EPSILON * lyapunov.abs() / h;
        (numeric - analytic).abs() / (analytic.abs() + rounding / 1e-6)
    }

    /// Fourth-order central difference of L along component `index`.
    fn numeric_derivative(model: &Model, state: &[f64], index: usize) -> f64 {
        let h = fd_step(state, index);
        let at = |offset: f64| {
            let mut moved = state.to_vec();
            moved[index] += offset;
            lyapunov(model, &moved).unwrap()
        };
        (8.0 * (at(h) - at(-h)) - (at(2.0 * h) - at(-2.0 * h))) / (12.0 * h)
    }

    /// Compares f_1i … f_5i with finite differences of L at random states.
    fn check_gradient(scenario: &Scenario, seed: u64, state_count: usize) {
        let valid = scenario.validate().unwrap();
        let model = &valid.model;
        let mut rng = Rng(seed);
        let mut ws = Workspace::new(model.boid_count);
        let mut worst: f64 = 0.0;
        for _ in 0..state_count {
            let state = random_state(model, &valid.initial_state, &mut rng);
            evaluate(model, &state, &mut ws).unwrap();
            for i in 0..model.boid_count {
                let s = &state[BOID_DIM * i..BOID_DIM * (i + 1)];
                let analytic = [
                    ws.f1[i],
                    ws.f2[i],
                    ws.f3[i],
                    ws.f4[i] * s[V],
                    ws.f5[i] * s[OMEGA],
                ];
                for (component, expected) in analytic.iter().enumerate() {
                    let index = BOID_DIM * i + component;
                    let numeric = numeric_derivative(model, &state, index);
                    let error =
                        relative_error(*expected, numeric, ws.lyapunov, fd_step(&state, index));
                    worst = worst.max(error);
                    assert!(
                        error <= 1e-6,
                        "{:?}: boid {} component {component}: analytic {expected} vs numeric {numeric} (relative error {error:e})",
                        model.attraction,
                        i + 1
                    );
                }
            }
            if model.rotation.extra_states() == 1 {
                let index = BOID_DIM * model.boid_count;
                let numeric = numeric_derivative(model, &state, index);
                let error = relative_error(ws.f_psi, numeric, ws.lyapunov, fd_step(&state, index));
                worst = worst.max(error);
                assert!(
                    error <= 1e-6,
                    "{:?}: ∂L/∂ψ analytic {} vs numeric {numeric} (relative error {error:e})",
                    model.attraction,
                    ws.f_psi
                );
            }
        }
        if let Some(index) = model.slide_index() {
            let state = random_state(model, &valid.initial_state, &mut rng);
            evaluate(model, &state, &mut ws).unwrap();
            let numeric = numeric_derivative(model, &state, index);
            let error = relative_error(ws.f_slide, numeric, ws.lyapunov, fd_step(&state, index));
            worst = worst.max(error);
            assert!(
                error <= 1e-6,
                "{:?}: ∂L/∂s analytic {} vs numeric {numeric} (relative error {error:e})",
                model.attraction,
                ws.f_slide
            );
        }
        assert!(worst > 0.0, "the comparison must have compared something");
    }

    /// Σ (δ_i1 v_i² + δ_i2 ω_i²) and k_ψ (∂L/∂ψ)² (0 without a formation heading) at `state`.
    fn boid_and_heading_dissipation(model: &Model, state: &[f64], ws: &Workspace) -> (f64, f64) {
        let boids = (0..model.boid_count)
            .map(|i| {
                let s = &state[BOID_DIM * i..BOID_DIM * (i + 1)];
                model.delta1[i] * s[V] * s[V] + model.delta2[i] * s[OMEGA] * s[OMEGA]
            })
            .sum();
        let heading = match model.rotation {
            Rotation::Formation { rate, .. } => rate * ws.f_psi * ws.f_psi,
            _ => 0.0,
        };
        (boids, heading)
    }

    /// Table 1 parked by the slide, each boid with its own final heading (so
    /// every follower's target slides too, w_i = ê_i − ê_L ≠ 0), optionally
    /// with a turning formation.
    fn sliding_scenario(rotate: crate::sim::params::FormationRotate) -> Scenario {
        let mut scenario = turning_scenario(rotate);
        scenario.params.parking = crate::sim::parking::ParkingMode::Slide;
        scenario.params.slide.distance = 3.0;
        scenario
    }

    #[test]
    fn gradient_holds_with_the_slide() {
        use crate::sim::params::FormationRotate;
        for rotate in [FormationRotate::Fixed, FormationRotate::Formation] {
            for attraction in [Attraction::Log, Attraction::Quadratic] {
                let mut scenario = sliding_scenario(rotate);
                scenario.params.attraction = attraction;
                assert!(scenario.validate().unwrap().model.slide.is_some());
                check_gradient(&scenario, 23, 6);
            }
        }
    }

    /// dL/dt = −Σ (δ_i1 v_i² + δ_i2 ω_i²) − k_s χ (∂L/∂s)² / (κ_s d²) (− k_ψ (∂L/∂ψ)²):
    /// the slide keeps L a Lyapunov function, with no switch and no clock.
    #[test]
    fn the_slide_dissipates_exactly() {
        use crate::sim::params::FormationRotate;
        for rotate in [FormationRotate::Fixed, FormationRotate::Formation] {
            let mut scenario = sliding_scenario(rotate);
            // A gate that is open at the random states, so the slide's share is not 0.
            scenario.params.slide.radius = 30.0;
            let valid = scenario.validate().unwrap();
            let model = &valid.model;
            let slide = model.slide.as_ref().unwrap();
            assert_eq!(valid.initial_state.len(), model.state_len());
            assert_eq!(
                valid.initial_state.last(),
                Some(&1.0),
                "a slide starts at s = 1"
            );
            let mut rng = Rng(29);
            let mut ws = Workspace::new(model.boid_count);
            let mut derivative = vec![0.0; valid.initial_state.len()];
            let mut slide_share: f64 = 0.0;
            for _ in 0..20 {
                let state = random_state(model, &valid.initial_state, &mut rng);
                crate::sim::control::derivative(model, &state, &mut ws, &mut derivative).unwrap();
                let rate = crate::sim::control::lyapunov_rate(model, &state, &ws, &derivative);
                let (boids, heading) = boid_and_heading_dissipation(model, &state, &ws);
                let gliding = slide.rate * ws.slide_gate * ws.f_slide * ws.f_slide
                    / (slide.stiffness * slide.distance * slide.distance);
                slide_share = slide_share.max(gliding);
                let expected = -(boids + heading + gliding);
                assert!(
                    (rate - expected).abs() <= 1e-9 * expected.abs().max(1.0),
                    "{rotate:?}: dL/dt = {rate}, expected {expected}"
                );
            }
            assert!(
                slide_share > 1e-6,
                "the slide's share was compared: {slide_share}"
            );
        }
    }

    /// Table 1 with its offsets turning (`rotate`), non-zero final headings
    /// (the leader's π/2) and per-pair gains.
    fn turning_scenario(rotate: crate::sim::params::FormationRotate) -> Scenario {
        let mut scenario = Scenario::default();
        let n = scenario.boid_count();
        scenario.params.formation.rotate = rotate;
        scenario.params.formation.rotate_stiffness = 3.0;
        scenario.params.formation.rotate_rate = 0.7;
        let mut thetas: Vec<f64> = (0..n).map(|i| 0.1 * i as f64 - 0.3).collect();
        thetas[0] = std::f64::consts::FRAC_PI_2;
        scenario.params.final_theta = PerBoid::Each(thetas);
        scenario
    }

    #[test]
    fn gradient_holds_with_turning_offsets() {
        use crate::sim::params::FormationRotate;
        for rotate in [FormationRotate::Formation, FormationRotate::LeaderHeading] {
            for attraction in [Attraction::Log, Attraction::Quadratic] {
                let mut scenario = turning_scenario(rotate);
                scenario.params.attraction = attraction;
                check_gradient(&scenario, 21, 6);
            }
        }
    }

    /// Table 1 split into two flocks: boids 6–10 are flock 2, led by boid 6 to
    /// (40, 10) in a wedge; the disks stay, β between every pair.
    fn two_flock_scenario() -> Scenario {
        use crate::sim::params::{FlockSpec, FormationPreset, FormationSpec, Target};
        let mut scenario = Scenario::default();
        scenario.params.flocks = vec![FlockSpec {
            boids: vec![6, 7, 8, 9, 10],
            leader: 6,
            target: Target {
                x: 40.0,
                y: 10.0,
                radius: 0.5,
            },
            formation: FormationSpec {
                preset: FormationPreset::Wedge,
                ..FormationSpec::default()
            },
        }];
        scenario
    }

    /// Several flocks: each leader gets its own followers' ghost-target sum
    /// and no other's; the f's are the gradient of L (both attractions, the
    /// lane-merge built-in with its walls too), and dL/dt = −Σ δ v² exactly.
    #[test]
    fn gradient_and_dissipation_hold_with_several_flocks() {
        let lane_merge = crate::config::builtin("lane-merge")
            .unwrap()
            .unwrap()
            .scenario;
        for base in [two_flock_scenario(), lane_merge] {
            let mut scenario = base;
            for attraction in [Attraction::Log, Attraction::Quadratic] {
                scenario.params.attraction = attraction;
                check_gradient(&scenario, 61, 4);
            }
            let valid = scenario.validate().unwrap();
            let model = &valid.model;
            assert_eq!(model.flock_count(), 2);
            assert_eq!(model.leader_of(7), 5, "boid 8 follows boid 6");
            assert_eq!(model.leader_of(3), 0, "boid 4 follows boid 1");
            let mut rng = Rng(63);
            let mut ws = Workspace::new(model.boid_count);
            let mut derivative = vec![0.0; valid.initial_state.len()];
            for _ in 0..10 {
                let state = random_state(model, &valid.initial_state, &mut rng);
                crate::sim::control::derivative(model, &state, &mut ws, &mut derivative).unwrap();
                let rate = crate::sim::control::lyapunov_rate(model, &state, &ws, &derivative);
                let expected: f64 = -(0..model.boid_count)
                    .map(|i| {
                        let s = &state[BOID_DIM * i..BOID_DIM * (i + 1)];
                        model.delta1[i] * s[V] * s[V] + model.delta2[i] * s[OMEGA] * s[OMEGA]
                    })
                    .sum::<f64>();
                assert!(
                    (rate - expected).abs() <= 1e-9 * expected.abs().max(1.0),
                    "dL/dt = {rate} vs {expected}"
                );
                // Flock 2's followers chase slots around boid 6, not boid 1.
                let [a, b] = model.offsets[7];
                assert_eq!(ws.target_x[7], state[BOID_DIM * 5 + X] - a);
                assert_eq!(ws.target_y[7], state[BOID_DIM * 5 + Y] - b);
            }
        }
    }

    /// Leadership handed over to boid 5 (offsets re-based, the leader's
    /// coupling on boid index 4): the f's are still the gradient of L, with
    /// fixed and with turning offsets, and dL/dt = −Σ δ v² exactly.
    #[test]
    fn gradient_holds_with_another_leader() {
        use crate::sim::params::FormationRotate;
        for rotate in [
            FormationRotate::Fixed,
            FormationRotate::Formation,
            FormationRotate::LeaderHeading,
        ] {
            let mut scenario = turning_scenario(rotate);
            scenario.params = scenario.params.handed_over(4, 10).unwrap();
            assert_eq!(scenario.validate().unwrap().model.leader, 4);
            for attraction in [Attraction::Log, Attraction::Quadratic] {
                scenario.params.attraction = attraction;
                check_gradient(&scenario, 31, 4);
            }
            let valid = scenario.validate().unwrap();
            let model = &valid.model;
            let mut rng = Rng(5);
            let mut ws = Workspace::new(model.boid_count);
            let mut derivative = vec![0.0; valid.initial_state.len()];
            for _ in 0..10 {
                let state = random_state(model, &valid.initial_state, &mut rng);
                crate::sim::control::derivative(model, &state, &mut ws, &mut derivative).unwrap();
                let rate = crate::sim::control::lyapunov_rate(model, &state, &ws, &derivative);
                let (boids, heading) = boid_and_heading_dissipation(model, &state, &ws);
                let expected = -(boids + heading);
                assert!(
                    (rate - expected).abs() <= 1e-9 * expected.abs().max(1.0),
                    "{rotate:?}: dL/dt = {rate} vs {expected}"
                );
            }
        }
    }

    /// Table 1 with three walls: one above the flock (its middle nearest), one
    /// whose end cap is nearest to the lower boids, one a point (zero length),
    /// per-pair wall gains.
    fn walled_scenario() -> Scenario {
        use crate::sim::params::Wall;
        let mut scenario = Scenario::default();
        let n = scenario.boid_count();
        scenario.params.walls = vec![
            Wall::fixed([-4.0, 35.0], [14.0, 35.5], 0.3),
            Wall::fixed([13.0, 16.0], [22.0, 12.0], 0.5),
            Wall::fixed([-3.0, 24.0], [-3.0, 24.0], 0.4),
        ];
        scenario.params.gains.alpha_wall = PerPair::Each(
            (0..n)
                .map(|i| vec![0.05, 0.02 + 0.01 * i as f64, 0.3])
                .collect(),
        );
        scenario
    }

    #[test]
    fn gradient_holds_with_walls() {
        let scenario = walled_scenario();
        let valid = scenario.validate().unwrap();
        // The walls are felt: L differs from the run without them.
        let bare = Scenario::default().validate().unwrap();
        assert!(
            lyapunov(&valid.model, &valid.initial_state).unwrap()
                > lyapunov(&bare.model, &bare.initial_state).unwrap()
        );
        for attraction in [Attraction::Log, Attraction::Quadratic] {
            let mut scenario = walled_scenario();
            scenario.params.attraction = attraction;
            check_gradient(&scenario, 41, 6);
        }
        // dL/dt = −Σ δ v² exactly with walls.
        let model = &valid.model;
        let mut rng = Rng(43);
        let mut ws = Workspace::new(model.boid_count);
        let mut derivative = vec![0.0; valid.initial_state.len()];
        for _ in 0..10 {
            let state = random_state(model, &valid.initial_state, &mut rng);
            crate::sim::control::derivative(model, &state, &mut ws, &mut derivative).unwrap();
            assert!(ws.min_wall_clearance.is_finite());
            let rate = crate::sim::control::lyapunov_rate(model, &state, &ws, &derivative);
            let expected: f64 = -(0..model.boid_count)
                .map(|i| {
                    let s = &state[BOID_DIM * i..BOID_DIM * (i + 1)];
                    model.delta1[i] * s[V] * s[V] + model.delta2[i] * s[OMEGA] * s[OMEGA]
                })
                .sum::<f64>();
            assert!(
                (rate - expected).abs() <= 1e-9 * expected.abs().max(1.0),
                "dL/dt = {rate} vs {expected}"
            );
        }
    }

    /// Table 1 with a disk on each kind of path: a line, back and forth, an orbit.
    fn moving_scenario() -> Scenario {
        use crate::sim::params::{Obstacle, Orbit, Wall};
        let mut scenario = Scenario::default();
        // A wall sliding down towards the flock's way, and one going round.
        scenario.params.walls.push(Wall {
            velocity: Some([0.2, -0.8]),
            ..Wall::fixed([32.0, 40.0], [38.0, 42.0], 0.3)
        });
        scenario.params.walls.push(Wall {
            orbit: Some(Orbit {
                centre: [15.0, 45.0],
                radius: 3.0,
                period: 25.0,
            }),
            ..Wall::fixed([18.0, 45.0], [18.0, 49.0], 0.25)
        });
        scenario.params.obstacles.push(Obstacle {
            velocity: Some([0.3, -1.0]),
            ..Obstacle::fixed(30.0, 45.0, 1.5)
        });
        scenario.params.obstacles.push(Obstacle {
            velocity: Some([1.0, 0.5]),
            bounce_to: Some([20.0, 8.0]),
            ..Obstacle::fixed(14.0, 5.0, 1.0)
        });
        scenario.params.obstacles.push(Obstacle {
            orbit: Some(Orbit {
                centre: [-8.0, 24.0],
                radius: 4.0,
                period: -20.0,
            }),
            ..Obstacle::fixed(-8.0, 28.0, 1.0)
        });
        scenario
    }

    /// With moving obstacles the f's are still the gradient of L in the boids'
    /// numbers, ∂L/∂t (the clock's entry) matches a finite difference in t,
    /// and dL/dt = −Σ δ v² + ∂L/∂t exactly.
    #[test]
    fn moving_obstacles_give_the_exact_time_derivative_of_l() {
        for attraction in [Attraction::Log, Attraction::Quadratic] {
            let mut scenario = moving_scenario();
            scenario.params.attraction = attraction;
            check_gradient(&scenario, 51, 4);
        }
        let valid = moving_scenario().validate().unwrap();
        let model = &valid.model;
        assert!(model.moving());
        let clock = model.clock_index().unwrap();
        assert_eq!(clock, valid.initial_state.len() - 1);
        let mut rng = Rng(53);
        let mut ws = Workspace::new(model.boid_count);
        let mut derivative = vec![0.0; valid.initial_state.len()];
        let mut compared = 0;
        for _ in 0..12 {
            let mut state = random_state(model, &valid.initial_state, &mut rng);
            state[clock] = rng.uniform(0.0, 30.0);
            if evaluate(model, &state, &mut ws).is_err() {
                continue;
            }
            let numeric = numeric_derivative(model, &state, clock);
            let error = relative_error(ws.f_tau, numeric, ws.lyapunov, fd_step(&state, clock));
            assert!(
                error <= 1e-6,
                "∂L/∂t {} vs numeric {numeric} ({error:e})",
                ws.f_tau
            );
            crate::sim::control::derivative(model, &state, &mut ws, &mut derivative).unwrap();
            assert_eq!(derivative[clock], 1.0);
            let rate = crate::sim::control::lyapunov_rate(model, &state, &ws, &derivative);
            let boids: f64 = (0..model.boid_count)
                .map(|i| {
                    let s = &state[BOID_DIM * i..BOID_DIM * (i + 1)];
                    model.delta1[i] * s[V] * s[V] + model.delta2[i] * s[OMEGA] * s[OMEGA]
                })
                .sum();
            let expected = -boids + ws.f_tau;
            assert!(
                (rate - expected).abs() <= 1e-9 * expected.abs().max(1.0),
                "dL/dt = {rate} vs −Σ δ v² + ∂L/∂t = {expected}"
            );
            compared += 1;
        }
        assert!(
            compared >= 6,
            "only {compared} states were inside the domain"
        );
    }

    /// Points on both sides of an end cap's line (τ = 0) and in the middle:
    /// the wall's gradient is C¹ across the line, so central differences of W
    /// a step away from it agree with p − c(p).
    #[test]
    fn a_walls_gradient_is_exact_at_the_middle_and_at_the_caps() {
        let wall = [0.0, 0.0, 10.0, 0.0, 0.5];
        let ring = 1.5;
        let w = |p: [f64; 2]| {
            let [ox, oy] = crate::sim::wall::offset(&wall, p);
            0.5 * (ox * ox + oy * oy - ring * ring)
        };
        for p in [
            [5.0, 3.0],
            [-0.2, 2.5],
            [0.2, 2.5],
            [-2.0, -1.5],
            [11.0, 2.0],
        ] {
            let h = 1e-5;
            let numeric = [
                (w([p[0] + h, p[1]]) - w([p[0] - h, p[1]])) / (2.0 * h),
                (w([p[0], p[1] + h]) - w([p[0], p[1] - h])) / (2.0 * h),
            ];
            let analytic = crate::sim::wall::offset(&wall, p);
            for (a, b) in analytic.iter().zip(numeric) {
                assert!(
                    (a - b).abs() <= 1e-8 * a.abs().max(1.0),
                    "{p:?}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn turning_offsets_dissipate_exactly() {
        use crate::sim::params::FormationRotate;
        for rotate in [FormationRotate::Formation, FormationRotate::LeaderHeading] {
            let valid = turning_scenario(rotate).validate().unwrap();
            let model = &valid.model;
            assert_eq!(valid.initial_state.len(), model.state_len());
            let mut rng = Rng(17);
            let mut ws = Workspace::new(model.boid_count);
            let mut derivative = vec![0.0; valid.initial_state.len()];
            for _ in 0..20 {
                let state = random_state(model, &valid.initial_state, &mut rng);
                crate::sim::control::derivative(model, &state, &mut ws, &mut derivative).unwrap();
                let rate = crate::sim::control::lyapunov_rate(model, &state, &ws, &derivative);
                let (boids, heading) = boid_and_heading_dissipation(model, &state, &ws);
                let expected = -(boids + heading);
                assert!(
                    (rate - expected).abs() <= 1e-9 * expected.abs().max(1.0),
                    "{rotate:?}: dL/dt = {rate}, −Σ δ v² − k_ψ (∂L/∂ψ)² = {expected}"
                );
            }
        }
    }

    /// At ψ = 0 = t_13 a turning formation is the paper's, bit for bit: the
    /// same targets, the same L, the same f's.
    #[test]
    fn a_formation_heading_of_zero_is_the_paper_bit_for_bit() {
        let fixed = Scenario::default().validate().unwrap();
        let mut scenario = Scenario::default();
        scenario.params.formation.rotate = crate::sim::params::FormationRotate::Formation;
        let turning = scenario.validate().unwrap();
        assert_eq!(turning.initial_state.len(), fixed.initial_state.len() + 1);
        let mut rng = Rng(23);
        let (mut a, mut b) = (Workspace::new(10), Workspace::new(10));
        for _ in 0..5 {
            let state = random_state(&fixed.model, &fixed.initial_state, &mut rng);
            let mut with_psi = state.clone();
            with_psi.push(0.0);
            evaluate(&fixed.model, &state, &mut a).unwrap();
            evaluate(&turning.model, &with_psi, &mut b).unwrap();
            assert_eq!(a.lyapunov.to_bits(), b.lyapunov.to_bits());
            for (x, y) in [
                (&a.f1, &b.f1),
                (&a.f2, &b.f2),
                (&a.f3, &b.f3),
                (&a.f4, &b.f4),
                (&a.f5, &b.f5),
                (&a.target_x, &b.target_x),
                (&a.target_y, &b.target_y),
            ] {
                let bits = |v: &Vec<f64>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(x), bits(y));
            }
        }
    }

    #[test]
    fn f_functions_are_the_gradient_of_l_for_both_attraction_forms() {
        for attraction in [Attraction::Log, Attraction::Quadratic] {
            let mut scenario = Scenario::default();
            scenario.params.attraction = attraction;
            check_gradient(&scenario, 7, 8);
        }
    }

    #[test]
    fn gradient_holds_with_per_pair_gains_and_nonzero_final_orientations() {
        let mut rng = Rng(99);
        let mut scenario = Scenario::default();
        let n = scenario.boid_count();
        let mut table = |columns: usize| -> Vec<Vec<f64>> {
            (0..n)
                .map(|_| (0..columns).map(|_| rng.uniform(0.005, 0.8)).collect())
                .collect()
        };
        scenario.params.gains.alpha = PerPair::Each(table(2));
        scenario.params.gains.beta = PerPair::Each(table(n));
        scenario.params.gains.gamma = PerPair::Each(table(2));
        scenario.params.final_theta = PerBoid::Each((0..n).map(|i| 0.1 * i as f64 - 0.3).collect());
        for attraction in [Attraction::Log, Attraction::Quadratic] {
            scenario.params.attraction = attraction;
            check_gradient(&scenario, 3, 4);
        }
    }

    #[test]
    fn gradient_holds_on_the_parallel_path() {
        let scenario = Scenario::scaled_table_1(PARALLEL_MIN_BOIDS + 8);
        let valid = scenario.validate().unwrap();
        let model = &valid.model;
        let mut rng = Rng(5);
        // The lattice is 3 apart and 2 r_v = 2.34: small moves keep every pair apart.
        let state = random_state_within(model, &valid.initial_state, &mut rng, 0.25);
        let mut ws = Workspace::new(model.boid_count);
        evaluate(model, &state, &mut ws).unwrap();
        for i in [0, 1, 57, model.boid_count - 1] {
            for (component, expected) in [ws.f1[i], ws.f2[i], ws.f3[i]].into_iter().enumerate() {
                let index = BOID_DIM * i + component;
                let numeric = numeric_derivative(model, &state, index);
                let error = relative_error(expected, numeric, ws.lyapunov, fd_step(&state, index));
                assert!(
                    error <= 1e-6,
                    "boid {i} component {component}: {expected} vs {numeric}"
                );
            }
        }
    }

    #[test]
    fn the_vector_builds_of_the_pair_kernel_give_the_baseline_bits() {
        // Uniform β on both paths (10 boids, and past the parallel threshold),
        // and a dense β table.
        let mut dense = Scenario::default();
        let n = dense.scene.boids.len();
        dense.params.gains.beta = PerPair::Each(
            (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| 0.005 + 0.001 * ((i * n + j) % 7) as f64)
                        .collect()
                })
                .collect(),
        );
        for scenario in [
            Scenario::default(),
            Scenario::scaled_table_1(PARALLEL_MIN_BOIDS + 13),
            dense,
        ] {
            let valid = scenario.validate().unwrap();
            let model = &valid.model;
            let mut rng = Rng(17);
            for _ in 0..5 {
                let state = random_state_within(model, &valid.initial_state, &mut rng, 0.25);
                let mut results = Vec::new();
                for kernel in [PairKernel::Baseline, PairKernel::Detected] {
                    let mut ws = Workspace::new(model.boid_count);
                    ws.kernel = kernel;
                    evaluate(model, &state, &mut ws).unwrap();
                    let bits =
                        |values: &[f64]| values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                    results.push((
                        ws.lyapunov.to_bits(),
                        ws.min_pair_v.to_bits(),
                        [
                            bits(&ws.f1),
                            bits(&ws.f2),
                            bits(&ws.f3),
                            bits(&ws.f4),
                            bits(&ws.f5),
                        ],
                    ));
                }
                assert!(
                    results[0] == results[1],
                    "{} boids: the {} build differs from the baseline",
                    model.boid_count,
                    PairKernel::detected_units()
                );
            }
        }
    }

    #[test]
    fn a_large_flocks_evaluation_has_the_same_bits_on_any_number_of_threads() {
        let valid = Scenario::scaled_table_1(PARALLEL_MIN_BOIDS + 40)
            .validate()
            .unwrap();
        let model = &valid.model;
        let state = random_state_within(model, &valid.initial_state, &mut Rng(23), 0.25);
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut ws = Workspace::new(model.boid_count);
                evaluate(model, &state, &mut ws).unwrap();
                let bits = |values: &[f64]| values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                (
                    ws.lyapunov.to_bits(),
                    [bits(&ws.f1), bits(&ws.f2), bits(&ws.f3)],
                )
            })
        };
        let one = on(1);
        for threads in [2, 3, 4] {
            assert!(on(threads) == one, "{threads} threads differ from one");
        }
    }

    #[test]
    fn closed_loop_dissipates_exactly_delta_v_squared() {
        let valid = Scenario::default().validate().unwrap();
        let model = &valid.model;
        let mut rng = Rng(11);
        let mut ws = Workspace::new(model.boid_count);
        let mut derivative = vec![0.0; valid.initial_state.len()];
        for _ in 0..20 {
            let state = random_state(model, &valid.initial_state, &mut rng);
            crate::sim::control::derivative(model, &state, &mut ws, &mut derivative).unwrap();
            let rate = crate::sim::control::lyapunov_rate(model, &state, &ws, &derivative);
            let expected: f64 = -(0..model.boid_count)
                .map(|i| {
                    let s = &state[BOID_DIM * i..BOID_DIM * (i + 1)];
                    model.delta1[i] * s[V] * s[V] + model.delta2[i] * s[OMEGA] * s[OMEGA]
                })
                .sum::<f64>();
            assert!(
                (rate - expected).abs() <= 1e-9 * expected.abs().max(1.0),
                "dL/dt = {rate}, −Σ δ v² = {expected}"
            );
        }
    }

    #[test]
    fn evaluation_refuses_states_outside_the_domain() {
        let valid = Scenario::default().validate().unwrap();
        let model = &valid.model;
        let mut ws = Workspace::new(model.boid_count);
        let mut state = valid.initial_state.clone();
        state[X] = 25.0;
        state[Y] = 27.0;
        let violation = evaluate(model, &state, &mut ws).unwrap_err();
        assert_eq!(
            (violation.boid, violation.barrier),
            (0, Barrier::Obstacle(0))
        );
        let mut state = valid.initial_state.clone();
        state[BOID_DIM + X] = 8.5;
        state[BOID_DIM + Y] = 24.5;
        let violation = evaluate(model, &state, &mut ws).unwrap_err();
        assert!(matches!(violation.barrier, Barrier::Boid(_)), "{violation}");
        let mut state = valid.initial_state.clone();
        state[V] = 3.0;
        assert_eq!(
            evaluate(model, &state, &mut ws).unwrap_err().barrier,
            Barrier::Speed
        );
        let mut state = valid.initial_state.clone();
        state[OMEGA] = -22.0;
        assert_eq!(
            evaluate(model, &state, &mut ws).unwrap_err().barrier,
            Barrier::TurnRate
        );
    }

    #[test]
    fn field_equals_the_own_terms_of_l_of_a_resting_boid() {
        let valid = Scenario::default().validate().unwrap();
        let model = &valid.model;
        let mut ws = Workspace::new(model.boid_count);
        for (i, point) in [(3, [14.0, 31.5]), (0, [20.0, 24.0]), (9, [-3.0, 12.0])] {
            // Put boid i at rest at the point with θ = t_i3: its own terms of L are the field there.
            let mut state = valid.initial_state.clone();
            state[BOID_DIM * i + X] = point[0];
            state[BOID_DIM * i + Y] = point[1];
            state[BOID_DIM * i + THETA] = model.final_theta[i];
            state[BOID_DIM * i + V] = 0.0;
            state[BOID_DIM * i + OMEGA] = 0.0;
            evaluate(model, &state, &mut ws).unwrap();
            let field = field_at(model, &state, i, point).unwrap();
            assert!(
                (field - ws.terms[i]).abs() < 1e-12 * field.abs().max(1.0),
                "boid {i}: field {field} vs its terms of L {}",
                ws.terms[i]
            );
        }
        assert!(
            field_at(model, &valid.initial_state, 0, [25.0, 28.0]).is_none(),
            "inside obstacle 1"
        );
        assert!(
            field_at(model, &valid.initial_state, 0, [8.0, 27.5]).is_none(),
            "inside boid 2's ring"
        );
    }
}
