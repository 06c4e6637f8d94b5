//! The summary's numbers as a table: `summary.md`, and the rows the report's
//! HTML table shows (the same rows, so the page and the file agree).

use crate::quantity::{self as q, Quantity};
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

/// `value` with `quantity`'s unit, or `—` when there is no value.
fn measured(quantity: Quantity, value: Option<f64>) -> String {
    let unit = if quantity.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", quantity.unit)
    };
    optional(value, &unit)
}

/// The summary's rows: (quantity, value, the JSON field it comes from).
// A declarative table: one row per field of the summary, in the order a reader wants.
pub fn rows(summary: &Summary) -> Vec<(String, String, &'static str)> {
    let moments = summary.moments;
    let steps = &summary.steps;
    let figure = |quantity: Quantity, value: Option<f64>| {
        (
            quantity.label.to_owned(),
            measured(quantity, value),
            quantity.field,
        )
    };
    let text =
        |label: &str, value: &str, field: &'static str| (label.to_owned(), value.to_owned(), field);
    let largest_heading_error = summary
        .final_heading_error
        .iter()
        .copied()
        .max_by(|a, b| a.abs().total_cmp(&b.abs()));
    let mut rows = vec![
        text("scenario", &summary.scenario, "scenario"),
        text("attraction", &summary.attraction, "attraction"),
        text("integration method", &summary.method, "method"),
        figure(q::SIMULATED_TO, Some(summary.t_end)),
        figure(q::FORMED_AT, moments.formed_at),
        figure(q::SPLIT_AT, moments.split_at),
        figure(q::PASSED_AT, moments.passed_at),
        figure(q::REJOINED_AT, moments.rejoined_at),
        figure(q::ARRIVED_AT, moments.arrived_at),
        figure(q::CONVERGED_AT, summary.converged_at),
        text("parking", &summary.parking, "parking"),
        figure(q::FINAL_HEADING_ERROR, largest_heading_error),
        figure(q::L_INITIAL, Some(summary.L_initial)),
        figure(q::L_FINAL, Some(summary.L_final)),
        figure(q::MAX_L_INCREASE, Some(summary.max_L_increase)),
        figure(q::MIN_OBSTACLE_CLEARANCE, summary.min_obstacle_clearance),
        figure(q::MIN_WALL_CLEARANCE, summary.min_wall_clearance),
        figure(q::MIN_BOID_CLEARANCE, summary.min_boid_clearance),
        figure(q::MAX_ABS_V, Some(summary.max_abs_v)),
        figure(q::MAX_ABS_OMEGA, Some(summary.max_abs_omega)),
        figure(
            q::FINAL_FORMATION_ERROR,
            Some(summary.final_formation_error),
        ),
        figure(
            q::FINAL_LEADER_DISTANCE,
            Some(summary.final_leader_distance),
        ),
        text(
            "leader at the end",
            &format!("boid {}", summary.final_leader),
            "final_leader",
        ),
        // A count, every digit.
        text(
            q::ACCEPTED_STEPS.label,
            &steps.accepted.to_string(),
            q::ACCEPTED_STEPS.field,
        ),
        text(
            "rejected steps (error, domain, singular, rise)",
            &format!(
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
        rows.push(figure(q::MAX_DL_DT_MOTION, Some(rate)));
    }
    rows.push(text(
        "stopped early",
        summary.error.as_deref().unwrap_or("no"),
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
