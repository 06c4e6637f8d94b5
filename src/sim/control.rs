//! The controls σ_i (4.1) and η_i (4.2), and the closed-loop vector field.
//!
//! How it works: with the gradient f_1i … f_5i of L from
//! [`potential::evaluate`], the paper's controls are
//! σ_i = −(δ_i1 v_i + f_1i cos θ_i + f_2i sin θ_i) / f_4i and
//! η_i = −(δ_i2 ω_i + (l_1/2)(−f_1i sin θ_i + f_2i cos θ_i) + f_3i) / f_5i
//! (the print's `l_l` is l_1). Substituted into the kinodynamics (2.1) they give
//! dL/dt = −Σ_i (δ_i1 v_i² + δ_i2 ω_i²) ≤ 0.

use crate::sim::domain::DomainViolation;
use crate::sim::model::Model;
use crate::sim::potential::{self, Workspace};
use crate::sim::state::{BOID_DIM, OMEGA, THETA, V, X, Y};

/// Evaluates L, its gradient and the controls at `state`, and writes the
/// closed-loop time derivative of the state into `out`.
pub fn derivative(
    model: &Model,
    state: &[f64],
    ws: &mut Workspace,
    out: &mut [f64],
) -> Result<(), DomainViolation> {
    potential::evaluate(model, state, ws)?;
    let half_l1 = 0.5 * model.l1;
    let n = model.boid_count;
    // Slices of length n: indexing by i < n needs no bounds check.
    let (delta1, delta2) = (&model.delta1[..n], &model.delta2[..n]);
    let (sigmas, etas) = (&mut ws.sigma[..n], &mut ws.eta[..n]);
    let (f1s, f2s, f3s) = (&ws.f1[..n], &ws.f2[..n], &ws.f3[..n]);
    let (f4s, f5s) = (&ws.f4[..n], &ws.f5[..n]);
    for i in 0..n {
        let s = &state[BOID_DIM * i..BOID_DIM * (i + 1)];
        let (sin, cos) = s[THETA].sin_cos();
        let (f1, f2, f3, f4, f5) = (f1s[i], f2s[i], f3s[i], f4s[i], f5s[i]);
        let sigma = -(delta1[i] * s[V] + f1 * cos + f2 * sin) / f4;
        let eta = -(delta2[i] * s[OMEGA] + half_l1 * (-f1 * sin + f2 * cos) + f3) / f5;
        sigmas[i] = sigma;
        etas[i] = eta;
        if let Some(d) = out.get_mut(BOID_DIM * i..BOID_DIM * (i + 1)) {
            d[X] = s[V] * cos - half_l1 * s[OMEGA] * sin;
            d[Y] = s[V] * sin + half_l1 * s[OMEGA] * cos;
            d[THETA] = s[OMEGA];
            d[V] = sigma;
            d[OMEGA] = eta;
        }
    }
    if let Some(clock) = model.clock_index()
        && let Some(d) = out.get_mut(clock)
    {
        // τ' = 1: the clock of the moving obstacles.
        *d = 1.0;
    }
    if let crate::sim::model::Rotation::Formation { rate, .. } = model.rotation {
        // ψ' = −k_ψ ∂L/∂ψ: the formation heading descends L.
        if let Some(d) = out.get_mut(BOID_DIM * model.boid_count) {
            *d = -rate * ws.f_psi;
        }
    }
    if let Some(slide) = &model.slide
        && let Some(d) = model.slide_index().and_then(|index| out.get_mut(index))
    {
        // s' = −k_s χ ∂L/∂s / (κ_s d²): the slide descends L through its gate.
        *d = slide.progress_rate(ws.slide_gate, ws.f_slide);
    }
    Ok(())
}

/// dL/dt along the closed loop at the last evaluated state: Σ_i f_1i ẋ_i + f_2i ẏ_i +
/// f_3i θ̇_i + f_4i v_i σ_i + f_5i ω_i η_i, plus ∂L/∂ψ ψ' with a turning formation and
/// ∂L/∂s s' with a slide. Equals −Σ (δ_i1 v_i² + δ_i2 ω_i²), less k_ψ (∂L/∂ψ)² with a
/// turning formation and k_s χ (∂L/∂s)² / (κ_s d²) with a slide.
pub fn lyapunov_rate(model: &Model, state: &[f64], ws: &Workspace, derivative: &[f64]) -> f64 {
    let psi = model
        .psi_index()
        .and_then(|index| derivative.get(index))
        .map_or(0.0, |d| ws.f_psi * d);
    let clock = model
        .clock_index()
        .and_then(|index| derivative.get(index))
        .map_or(0.0, |d| ws.f_tau * d);
    let slide = model
        .slide_index()
        .and_then(|index| derivative.get(index))
        .map_or(0.0, |d| ws.f_slide * d);
    psi + clock
        + slide
        + (0..model.boid_count)
            .map(|i| {
                let s = &state[BOID_DIM * i..BOID_DIM * (i + 1)];
                let d = &derivative[BOID_DIM * i..BOID_DIM * (i + 1)];
                ws.f1[i] * d[X]
                    + ws.f2[i] * d[Y]
                    + ws.f3[i] * d[THETA]
                    + ws.f4[i] * s[V] * d[V]
                    + ws.f5[i] * s[OMEGA] * d[OMEGA]
            })
            .sum::<f64>()
}
