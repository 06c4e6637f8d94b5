//! The summary's numbers as a table: `summary.md`, and the rows the report's
//! HTML table shows (the same rows, so the page and the file agree).

use crate::sim::metrics::PassageSide;
use crate::simulate::Summary;

/// A number as the tables show it: 7 significant digits, in the one format
/// of every number a person reads (`crate::numbers::format_significant`: fixed
/// from 1e-3 to 1e6, scientific outside, trailing zeros dropped in both),
/// `—` for a value that is not a number.
pub fn number(value: f64) -> String {
    crate::numbers::format_significant(value, 7)
}

/// [`number`] followed by `unit`, or `—` when there is no value.
pub fn optional(value: Option<f64>, unit: &str) -> String {
    value.map_or_else(|| "—".to_owned(), |v| format!("{}{unit}", number(v)))
}

/// The summary's rows: (quantity, value, the JSON field it comes from).
// A declarative table: one row per field of the summary, in the order a reader wants.
pub fn rows(summary: &Summary) -> Vec<(String, String, &'static str)> {
    let moments = summary.moments;
    let steps = &summary.steps;
    let mut rows = vec![
        ("scenario".to_owned(), summary.scenario.clone(), "scenario"),
        (
            "attraction".to_owned(),
            summary.attraction.clone(),
            "attraction",
        ),
        (
            "integration method".to_owned(),
            summary.method.clone(),
            "method",
        ),
        (
            "simulated to".to_owned(),
            format!("{} s", number(summary.t_end)),
            "t_end",
        ),
        (
            "formed at".to_owned(),
            optional(moments.formed_at, " s"),
            "moments.formed_at",
        ),
        (
            "split at".to_owned(),
            optional(moments.split_at, " s"),
            "moments.split_at",
        ),
        (
            "passed at".to_owned(),
            optional(moments.passed_at, " s"),
            "moments.passed_at",
        ),
        (
            "rejoined at".to_owned(),
            optional(moments.rejoined_at, " s"),
            "moments.rejoined_at",
        ),
        (
            "leader arrived at".to_owned(),
            optional(moments.arrived_at, " s"),
            "moments.arrived_at",
        ),
        (
            "converged at".to_owned(),
            optional(summary.converged_at, " s"),
            "converged_at",
        ),
        ("parking".to_owned(), summary.parking.clone(), "parking"),
        (
            "largest final heading error".to_owned(),
            summary
                .final_heading_error
                .iter()
                .copied()
                .max_by(|a, b| a.abs().total_cmp(&b.abs()))
                .map_or_else(|| "—".to_owned(), |error| format!("{} rad", number(error))),
            "final_heading_error",
        ),
        ("L(0)".to_owned(), number(summary.L_initial), "L_initial"),
        (
            "L at the end".to_owned(),
            number(summary.L_final),
            "L_final",
        ),
        (
            "largest rise of L between steps".to_owned(),
            number(summary.max_L_increase),
            "max_L_increase",
        ),
        (
            "min obstacle clearance".to_owned(),
            optional(summary.min_obstacle_clearance, ""),
            "min_obstacle_clearance",
        ),
        (
            "min wall clearance".to_owned(),
            optional(summary.min_wall_clearance, ""),
            "min_wall_clearance",
        ),
        (
            "min boid clearance".to_owned(),
            optional(summary.min_boid_clearance, ""),
            "min_boid_clearance",
        ),
        ("max |v|".to_owned(), number(summary.max_abs_v), "max_abs_v"),
        (
            "max |ω|".to_owned(),
            number(summary.max_abs_omega),
            "max_abs_omega",
        ),
        (
            "final formation error".to_owned(),
            number(summary.final_formation_error),
            "final_formation_error",
        ),
        (
            "final leader distance".to_owned(),
            number(summary.final_leader_distance),
            "final_leader_distance",
        ),
        (
            "leader at the end".to_owned(),
            format!("boid {}", summary.final_leader),
            "final_leader",
        ),
        (
            "accepted steps".to_owned(),
            steps.accepted.to_string(),
            "steps.accepted",
        ),
        (
            "rejected steps (error, domain, singular, rise)".to_owned(),
            format!(
                "{}, {}, {}, {}",
                steps.rejected_error,
                steps.rejected_domain,
                steps.rejected_singular,
                steps.rejected_rise
            ),
            "steps",
        ),
    ];
    if let Some(rate) = summary.max_dL_dt_motion {
        rows.push((
            "largest ∂L/∂t from moving obstacles".to_owned(),
            number(rate),
            "max_dL_dt_motion",
        ));
    }
    rows.push((
        "stopped early".to_owned(),
        summary.error.clone().unwrap_or_else(|| "no".to_owned()),
        "error",
    ));
    rows
}

/// How a boid passed, in words.
pub fn side(side: PassageSide) -> &'static str {
    match side {
        PassageSide::Left => "left of the route",
        PassageSide::Right => "right of the route",
        PassageSide::Gap => "through the gap",
        PassageSide::DidNotPass => "did not pass",
    }
}

/// Escapes `|` so a cell cannot split a Markdown row.
fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

/// `summary.md`: the rows, then the passages and the events.
pub fn markdown(summary: &Summary) -> String {
    let mut out = format!(
        "# {}: summary\n\n| quantity | value |\n|---|---|\n",
        cell(&summary.scenario)
    );
    for (name, value, _) in rows(summary) {
        out.push_str(&format!("| {} | {} |\n", cell(&name), cell(&value)));
    }
    if !summary.passages.is_empty() {
        out.push_str(
            "\n## Passages\n\n| boid | side | at | left of the route |\n|---|---|---|---|\n",
        );
        for passage in &summary.passages {
            out.push_str(&format!(
                "| {} | {} | {} | {} |\n",
                passage.boid,
                side(passage.side),
                optional(passage.time_secs, " s"),
                optional(passage.lateral, "")
            ));
        }
    }
    if !summary.events.is_empty() {
        out.push_str("\n## Events\n\n| at | what | L before | L after |\n|---|---|---|---|\n");
        for event in &summary.events {
            out.push_str(&format!(
                "| {} s | {} | {} | {} |\n",
                number(event.time_secs),
                cell(&event.text),
                number(event.lyapunov_before),
                number(event.lyapunov_after)
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::number;

    /// Bug: summary.md and the report mixed formats (`9.921300e-5` beside
    /// `0.21831`): scientific numbers keep trailing zeros no more than fixed ones.
    #[test]
    fn bug_the_tables_mixed_number_formats() {
        assert_eq!(number(9.9213e-5), "9.9213e-5");
        assert_eq!(number(0.21831), "0.21831");
        assert_eq!(number(1.5e9), "1.5e9");
        assert_eq!(
            number(2.070_812_3e-6),
            crate::numbers::format_significant(2.070_812_3e-6, 7)
        );
    }

    #[test]
    fn numbers_have_seven_significant_digits() {
        assert_eq!(number(979.958_881_2), "979.9589");
        assert_eq!(number(12.406_981_5), "12.40698");
        assert_eq!(number(35.2), "35.2");
        assert_eq!(number(0.0), "0");
        assert_eq!(number(2.070_812_3e-6), "2.070812e-6");
        assert_eq!(number(-0.218_402_3), "-0.2184023");
        assert_eq!(number(6223.0), "6223");
        assert_eq!(number(f64::NAN), "—");
    }
}
