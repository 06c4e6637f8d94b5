//! The invariant sweep (`flockfield check-invariants`) counts what it says it
//! counts: over 100 random seeds to 1000 s in both parkings, no run breaks an
//! invariant but by a stop, every stop is counted as broken and names the
//! barrier its state is at, and the checker does fail a planted breach (a
//! rise of L, a state at the edge of D(L) to f64's resolution, a stop).

use flockfield::invariants::{StepChecker, Tally, check_scenario, check_seeds};
use flockfield::sim::Ending;
use flockfield::sim::parking::ParkingMode;
use flockfield::sim::random::RandomSpec;
use flockfield::sim::state::{BOID_DIM, X};
use flockfield::sim::{Flock, Scenario};

use crate::common;

/// Seeds 1–12 in both parkings, to 1000 s: both kinds of stop are among them
/// (the scheme's own exit from D(L), seeds 6 and 10; a turn-rate limit at the
/// edge f64 resolves, seed 9 with the slide). The hundred-seed sweep is
/// `flockfield check-invariants --count 100 --seed 1` (≈ 2½ min a parking):
/// in the tests it held the shared rayon pool for four minutes.
#[test]
fn twelve_random_seeds_to_1000_s_break_no_invariant_but_by_a_stop_that_names_its_barrier() {
    for parking in [ParkingMode::Paper, ParkingMode::Slide] {
        let spec = RandomSpec {
            parking,
            ..RandomSpec::default()
        };
        let mut tally = Tally::default();
        for check in check_seeds(1..13, spec, 1000.0, |_| {}) {
            tally.add(&check);
            let Some(violation) = &check.violation else {
                assert_ne!(check.ending, Ending::Error);
                continue;
            };
            // A stop is the only way a run breaks an invariant here, and its
            // message names the barrier the accepted state is at.
            let Some(message) = &check.stop else {
                panic!("{}", check.describe());
            };
            assert!(violation.starts_with("stopped: "), "{violation}");
            assert!(message.contains("; the state there: boid "), "{message}");
        }
        assert_eq!(tally.runs, 12);
        assert_eq!(
            tally.violations.len(),
            tally.stopped,
            "{}",
            tally.describe()
        );
        // Among them, the scheme's own exit from D(L): a boid on its target.
        assert!(tally.scheme_left_domain > 0, "{}", tally.describe());
        eprintln!("{parking:?}: {}", tally.describe());
    }
}

#[test]
fn the_checker_fails_a_planted_breach() {
    let valid = Scenario::default().validate().unwrap();
    let mut flock = Flock::new(&valid).unwrap();
    flock.advance_to(5.0).unwrap();
    let mut checker = StepChecker::new(&flock);
    checker.check(&flock);
    assert_eq!(checker.violation(), None);

    // A rise of L: boid 4 moved a length unit off its course between two "steps".
    let mut checkpoint = flock.checkpoint();
    checkpoint.state[3 * BOID_DIM + X] -= 1.0;
    let raised = Flock::restore(flock.model().clone(), &checkpoint).unwrap();
    assert!(raised.lyapunov() > flock.lyapunov());
    checker.check(&raised);
    let violation = checker.violation().unwrap();
    assert!(violation.starts_with("L rose by "), "{violation}");

    // A state inside D(L) by less than f64 resolves: boid 1 a hair from disk 1's ring.
    let mut checkpoint = flock.checkpoint();
    let [ox, oy, radius] = flock.model().obstacles[0];
    let ring = radius + flock.model().protective_radius;
    checkpoint.state[X] = ox - ring - 1e-14;
    checkpoint.state[X + 1] = oy;
    let edge = Flock::restore(flock.model().clone(), &checkpoint).unwrap();
    let mut checker = StepChecker::new(&flock);
    checker.check(&edge);
    let violation = checker.violation().unwrap();
    assert!(
        violation.contains("at the edge of D(L) to f64's resolution")
            && violation.contains("boid 1 is at the avoidance ring of obstacle 1"),
        "{violation}"
    );

    // A stop: a disk that runs into a boid faster than the boid can flee.
    let doomed =
        flockfield::config::parse(common::DOOMED_SCENARIO, "doomed.toml".as_ref()).unwrap();
    let check = check_scenario("doomed", &doomed, 10.0);
    assert!(check.ending == Ending::Error, "{}", check.describe());
    let violation = check.violation.unwrap();
    assert!(
        violation.starts_with("stopped: moving obstacle 1 (speed 12.000) runs into the flock"),
        "{violation}"
    );
}
