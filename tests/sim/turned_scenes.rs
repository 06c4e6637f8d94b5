//! A scene turned or shifted as a whole is the same run: Table 1 turned by
//! 90° and 217° about the origin and shifted by (1000, −500) (positions,
//! headings, final headings, the formation's offsets, the target and the
//! disks) has the same moments and the same minima, since every moment is
//! measured along the flock's own route, not along the world's x axis.

use flockfield::sim::params::{FormationSpec, Obstacle, PerBoid};
use flockfield::sim::{Flock, Scenario, metrics::Metrics};

/// `scenario` turned by `angle` (rad) about the origin, then shifted by `shift`.
fn turned(scenario: &Scenario, angle: f64, shift: [f64; 2]) -> Scenario {
    let valid = scenario.validate().unwrap();
    let (sin, cos) = angle.sin_cos();
    let rotate = |[x, y]: [f64; 2]| [cos * x - sin * y, sin * x + cos * y];
    let place = |p: [f64; 2]| {
        let [x, y] = rotate(p);
        [x + shift[0], y + shift[1]]
    };
    let mut out = scenario.clone();
    for boid in &mut out.scene.boids {
        [boid.x, boid.y] = place([boid.x, boid.y]);
        boid.theta += angle;
    }
    out.params.final_theta = PerBoid::Each(
        valid
            .model
            .final_theta
            .iter()
            .map(|theta| theta + angle)
            .collect(),
    );
    // The offsets (a_i, b_i) of boids 2..n turn with the scene (the ghost
    // target is x_1 − a_i, y_1 − b_i).
    out.params.formation = FormationSpec::custom(
        valid.model.offsets[1..]
            .iter()
            .map(|offset| rotate(*offset))
            .collect(),
    );
    [out.params.target.x, out.params.target.y] =
        place([scenario.params.target.x, scenario.params.target.y]);
    out.params.obstacles = scenario
        .params
        .obstacles
        .iter()
        .map(|obstacle| {
            let [x, y] = place([obstacle.x, obstacle.y]);
            Obstacle::fixed(x, y, obstacle.radius)
        })
        .collect();
    out.params.integrator.rtol = 1e-10;
    out.params.integrator.atol = 1e-12;
    out
}

fn metrics_to(scenario: &Scenario, t_end: f64) -> Metrics {
    let mut flock = Flock::new(&scenario.validate().unwrap()).unwrap();
    flock.advance_to(t_end).unwrap();
    flock.metrics().clone()
}

#[test]
fn table_1_turned_or_shifted_has_the_same_moments_and_minima() {
    let table_1 = turned(&Scenario::default(), 0.0, [0.0, 0.0]);
    let reference = metrics_to(&table_1, 300.0);
    let moments = |m: &Metrics| {
        let m = m.moments;
        [
            m.formed_at,
            m.split_at,
            m.passed_at,
            m.rejoined_at,
            m.arrived_at,
        ]
    };
    let sides = |m: &Metrics| m.passages.iter().map(|p| p.side).collect::<Vec<_>>();
    // Table 1 splits, passes and rejoins.
    assert!(
        moments(&reference)[1..].iter().all(Option::is_some),
        "{:?}",
        reference.moments
    );
    for (degrees, shift) in [
        (90.0, [0.0, 0.0]),
        (217.0, [0.0, 0.0]),
        (217.0, [1000.0, -500.0]),
    ] {
        let run = metrics_to(
            &turned(&Scenario::default(), f64::to_radians(degrees), shift),
            300.0,
        );
        let what = format!("turned by {degrees}°, shifted by {shift:?}");
        for (a, b) in moments(&reference).into_iter().zip(moments(&run)) {
            match (a, b) {
                (Some(a), Some(b)) => assert!((a - b).abs() < 1e-4, "{what}: {a} vs {b}"),
                _ => assert_eq!(a, b, "{what}: {:?} vs {:?}", reference.moments, run.moments),
            }
        }
        assert_eq!(sides(&reference), sides(&run), "{what}");
        for (a, b) in [
            (reference.min_obstacle_clearance, run.min_obstacle_clearance),
            (reference.min_boid_clearance, run.min_boid_clearance),
            (reference.max_abs_v, run.max_abs_v),
            (reference.max_abs_omega, run.max_abs_omega),
        ] {
            assert!((a - b).abs() <= 1e-6 * a.abs(), "{what}: {a} vs {b}");
        }
        assert!(
            (reference.converged_since.unwrap() - run.converged_since.unwrap()).abs() < 1e-4,
            "{what}"
        );
    }
}
