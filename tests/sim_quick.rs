use std::path::Path;
use flockfield::{config, sim::Flock};

#[test]
fn quick() {
    for name in ["arrowhead", "arrowhead-log", "circular", "circular-log"] {
        let s = config::builtin(name).unwrap().unwrap();
        let mut f = Flock::new(&s).unwrap();
        println!("{name}: L0 = {:.5} rv={} wmax={}", f.lyapunov(), s.model.protective_radius, s.model.omega_max);
        let t0 = std::time::Instant::now();
        let end = if name.contains("log") { 20.0 } else { 300.0 };
        let mut tt = 0.0;
        while tt < end {
            tt += 10.0;
            let r = f.advance_to(tt);
            let b = f.boid(0).unwrap();
            let m = f.metrics();
            println!("t={tt} L={:.4} leader=({:.2},{:.2}) v={:.3} ferr={:.3} minobs={:.3} minboid={:.3} maxdL={:.2e} stats={:?} {:?}", f.lyapunov(), b.x, b.y, b.v, m.formation_error, m.min_obstacle_clearance, m.min_boid_clearance, m.max_l_increase, f.integrator_stats(), r.as_ref().err());
            if r.is_err() { break; }
        }
        println!("{:?} {:?} elapsed {:?}", f.metrics().passages.iter().map(|p| p.side).collect::<Vec<_>>(), f.metrics().converged_since, t0.elapsed());
    }
    let _ = Path::new("");
}
