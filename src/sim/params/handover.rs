//! Leadership handover: the parameters with another boid leading and the
//! formation keeping its shape around it.
//!
//! How it works: with boid L leading, boid i's ghost target is
//! x_L − R(φ)(a_i, b_i) (R = 1 with fixed offsets). Handing over to boid k
//! re-bases every offset on k: (a_i', b_i') = (a_i − a_k, b_i − b_k), so the
//! old leader gets (−a_k, −b_k) and k gets (0, 0). Every boid's place in the
//! formation (x_L − R a_i = x_k − R a_i' once x_k sits at its own slot) is the
//! same, in the rotated frame when the formation turns. The formation becomes
//! a `custom` list (the preset's slots, re-based).
//!
//! Two choices, stated in the README:
//! - **gains stay with the boid**: a `{ leader, followers }` pair is written
//!   out per boid first (the old leader keeps its δ = 3 of Table 1, the new
//!   one keeps its 2); lists and single numbers are unchanged;
//! - **the new leader takes the old leader's final heading** t_L3 (it now
//!   parks where the old leader would have); the old leader keeps its own.
//!
//! No barrier term involves a target or an offset, so a handover never
//! leaves the domain of L; L itself is a new function after it (its value jumps).

use super::{FormationPreset, PerBoid, SimParams};
use crate::sim::problem::{Problem, Problems};

impl SimParams {
    /// These parameters with boid `new_leader` (0-based) leading a flock of
    /// `boid_count` (see the module doc); unchanged if it already leads.
    pub fn handed_over(&self, new_leader: usize, boid_count: usize) -> Result<Self, Problems> {
        let n = boid_count;
        if new_leader >= n {
            return Err(Problems(vec![Problem::new(
                "leader",
                format!(
                    "is {}; name the new leader by its number, 1..={n}",
                    new_leader + 1
                ),
            )]));
        }
        let old = self.leader.saturating_sub(1);
        if old == new_leader {
            return Ok(self.clone());
        }
        if !self.flocks.is_empty() {
            return Err(Problems(vec![Problem::new(
                "leader",
                format!(
                    "is {}, but this scenario has {} flocks and a handover passes the lead within a single flock; boid {} cannot take it here (a file without [[params.flocks]] can hand over)",
                    new_leader + 1,
                    self.flocks.len() + 1,
                    new_leader + 1
                ),
            )]));
        }
        let offsets = self
            .formation
            .offsets_led_by(n, old)
            .map_err(|problems| problems.prefixed("formation."))?;
        let mut problems = Problems::default();
        let mut handed = self.clone();
        let [ak, bk] = offsets.get(new_leader).copied().unwrap_or([0.0, 0.0]);
        let followers = offsets
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != new_leader)
            .map(|(_, [a, b])| [a - ak, b - bk])
            .collect();
        handed.formation.preset = FormationPreset::Custom;
        handed.formation.offsets = followers;
        handed.formation.angles_deg = None;

        // Gains stay with the boid: a leader/followers pair is written out.
        for (key, gain) in [
            ("gains.delta1", &mut handed.gains.delta1),
            ("gains.delta2", &mut handed.gains.delta2),
        ] {
            if let PerBoid::Split(_) = gain {
                *gain = PerBoid::Each(gain.expand(key, n, old, &mut problems));
            }
        }
        // The new leader takes the old leader's final heading.
        let mut final_theta = handed
            .final_theta
            .expand("final_theta", n, old, &mut problems);
        if let (Some(&theta), Some(&own)) = (final_theta.get(old), final_theta.get(new_leader))
            && theta != own
        {
            final_theta[new_leader] = theta;
            handed.final_theta = PerBoid::Each(final_theta);
        }
        handed.leader = new_leader + 1;
        problems.into_result(handed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::params::LeaderAndFollowers;

    #[test]
    fn rebases_the_arrowhead_on_the_new_leader() {
        let params = SimParams::default();
        let n = 10;
        let before = params.validate(n).unwrap();
        let handed = params.handed_over(4, n).unwrap();
        let after = handed.validate(n).unwrap();
        assert_eq!(after.leader, 4);
        assert_eq!(handed.leader, 5);
        // Every boid's slot relative to the old leader's slot is unchanged:
        // a_i' − a_old' = a_i − a_old = a_i.
        let old = after.offsets[0];
        for i in 0..n {
            let relative = [after.offsets[i][0] - old[0], after.offsets[i][1] - old[1]];
            assert_eq!(relative, before.offsets[i], "boid {}", i + 1);
        }
        assert_eq!(after.offsets[4], [0.0, 0.0]);
        assert_eq!(after.offsets[0], [-6.0, 0.0]); // Boid 5's slot was (6, 0).
        // Gains stay with the boids (Table 1: boid 1 has δ = 3).
        assert_eq!(after.delta1, before.delta1);
        assert_eq!(after.delta2, before.delta2);
        assert_eq!(after.final_theta, before.final_theta);
    }

    #[test]
    fn the_new_leader_takes_the_old_leaders_final_heading() {
        let mut params = SimParams {
            final_theta: PerBoid::Split(LeaderAndFollowers {
                leader: 1.5,
                followers: 0.25,
            }),
            ..SimParams::default()
        };
        params.leader = 2;
        let handed = params.handed_over(2, 4).unwrap();
        let model = handed.validate(4).unwrap();
        assert_eq!(model.final_theta, vec![0.25, 1.5, 1.5, 0.25]);
        assert_eq!(model.leader, 2);
        // Handing back restores the shape (the offsets round-trip).
        let back = handed.handed_over(1, 4).unwrap().validate(4).unwrap();
        let original = params.validate(4).unwrap();
        assert_eq!(back.offsets, original.offsets);
    }

    #[test]
    fn refuses_a_boid_that_is_not_there() {
        let problems = SimParams::default().handed_over(10, 10).unwrap_err();
        assert!(problems.to_string().contains("1..=10"), "{problems}");
    }
}
