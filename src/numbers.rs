//! How every number a person reads is written, in the window, the status
//! line, the files and the figures: one routine ([`format_in`]) that rounds to
//! significant digits, drops trailing zeros, never writes `-0`, and switches
//! to scientific notation outside a plain range; the readings, the fields,
//! the exact values and the differences are its uses; [`round_step`] picks
//! the 1, 2, 5 × 10^k spacing of axis marks and time labels. No GUI here: `ui`,
//! `figures`, `sweep` and `scene` all call it.

/// Significant digits of a reading (the status line, the what-if table).
pub const READING_DIGITS: usize = 4;

/// The shortest text that reads back to `value` exactly (what a file holds,
/// what a field being edited shows, the tooltip of a rounded number), in
/// scientific notation below 1e-3 and from 1e6 on.
pub fn format_exact(value: f64) -> String {
    let magnitude = value.abs();
    if value == 0.0 {
        "0".to_owned()
    } else if !value.is_finite() || !(1e-3..1e6).contains(&magnitude) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

/// Characters a number in the panel shows at most, where three significant
/// digits fit in them (`20.148`, `1.2e-4`): the field's width never depends
/// on a value's digits.
pub const SHOWN_CHARS: usize = 6;

/// `value` to `digits` significant digits (at least 1): trailing zeros
/// dropped, never `-0`, scientific below 1e-3 and from 1e6 on, `—` when it is
/// not finite.
pub fn format_significant(value: f64, digits: usize) -> String {
    format_in(value, digits, 1e-3..1e6)
}

/// An axis's tick (figures): up to six significant digits, plain from 1e-3
/// to 1e4 ("35", "0.25", "1e4", "5e-4").
pub fn format_tick(value: f64) -> String {
    format_in(value, 6, 1e-3..1e4)
}

/// The colour bar's label of the decade 10^`exponent`: plain from 0.1 to 100,
/// else `1e-3`, `1e4`.
pub fn format_decade(exponent: i32) -> String {
    format_in(10f64.powi(exponent), 1, 0.1..1e3)
}

/// `value` to `digits` significant digits, plain where its magnitude is in
/// `plain`, scientific outside (`1.5e-4`, mantissa without trailing zeros);
/// `—` when it is not finite.
pub fn format_in(value: f64, digits: usize, plain: std::ops::Range<f64>) -> String {
    let digits = digits.max(1);
    if !value.is_finite() {
        return "—".to_owned();
    }
    let magnitude = value.abs();
    // What the digits round it to: a value that rounds to 0 is 0.
    let text = if magnitude == 0.0 {
        return "0".to_owned();
    } else if !plain.contains(&magnitude) {
        let text = format!("{value:.*e}", digits - 1);
        match text.split_once('e') {
            Some((mantissa, exponent)) => format!("{}e{exponent}", trim_zeros(mantissa)),
            None => text,
        }
    } else {
        let decimals = (digits as i32 - 1 - magnitude.log10().floor() as i32).max(0) as usize;
        trim_zeros(&format!("{value:.decimals$}")).to_owned()
    };
    if text
        .trim_start_matches('-')
        .trim_start_matches(['0', '.'])
        .is_empty()
    {
        "0".to_owned()
    } else {
        text
    }
}

/// "2.500" → "2.5", "3.000" → "3"; text without a point is kept.
fn trim_zeros(text: &str) -> &str {
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        text
    }
}

/// The value as a number field shows it: as many significant digits (6 down to
/// 3) as fit in [`SHOWN_CHARS`]; the exact value is in the field's tooltip and
/// in the text a click opens for editing.
pub fn format_number(value: f64) -> String {
    (3..=6)
        .rev()
        .map(|digits| format_significant(value, digits))
        .find(|text| text.chars().count() <= SHOWN_CHARS)
        .unwrap_or_else(|| format_significant(value, 3))
}

/// A reading with its unit: "0.0553 s", "0.218" ([`READING_DIGITS`]).
pub fn format_quantity(value: f64, unit: &str) -> String {
    let number = format_significant(value, READING_DIGITS);
    if unit.is_empty() || number == "—" {
        number
    } else {
        format!("{number} {unit}")
    }
}

/// A reading of `value`, which stays below `limit` (max |v| below v_max), with
/// its unit: [`READING_DIGITS`] digits, and more where those would round it
/// onto its limit ("2.9999" for 2.99988 below 3, never "3", which would read
/// as the limit reached).
pub fn format_quantity_below(value: f64, limit: f64, unit: &str) -> String {
    if value.abs().partial_cmp(&limit.abs()) != Some(std::cmp::Ordering::Less) {
        return format_quantity(value, unit);
    }
    let limit_text = format_significant(limit, READING_DIGITS);
    let number = (READING_DIGITS..=17)
        .map(|digits| format_significant(value, digits))
        .find(|text| {
            parse_number(text).is_some_and(|shown| shown.abs() < limit.abs()) && *text != limit_text
        })
        .unwrap_or_else(|| format_exact(value));
    if unit.is_empty() {
        number
    } else {
        format!("{number} {unit}")
    }
}

/// A difference B − A: "+0.012", "-1.5", or "0" when it rounds to nothing at
/// [`READING_DIGITS`] relative to `scale` (the larger of B and A): never
/// `-0.000` or `+0.000`.
pub fn format_difference(difference: f64, scale: f64) -> String {
    if !difference.is_finite() {
        return "—".to_owned();
    }
    let resolution = scale.abs() * 10f64.powi(-(READING_DIGITS as i32));
    if difference == 0.0 || difference.abs() < 0.5 * resolution {
        return "0".to_owned();
    }
    let text = format_significant(difference.abs(), READING_DIGITS);
    if difference > 0.0 {
        format!("+{text}")
    } else {
        format!("-{text}")
    }
}

/// The next round step at or above `step`: 1, 2 or 5 × 10^k (the spacing of
/// axis marks and time labels).
pub fn round_step(step: f64) -> f64 {
    let power = 10f64.powf(step.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|factor| factor * power)
        .find(|round| *round >= step * (1.0 - 1e-12))
        .unwrap_or(10.0 * power)
}

/// The step a dragged coordinate is rounded to at `world_per_pixel`: the
/// power of ten at or below one pixel (0.01 when a pixel is 0.06 units, 0.001
/// zoomed in ten times), so a drag never shows more digits than it can place.
pub fn view_resolution(world_per_pixel: f64) -> f64 {
    if world_per_pixel.is_finite() && world_per_pixel > 0.0 {
        10f64.powf(world_per_pixel.log10().floor())
    } else {
        1e-3
    }
}

/// `value` rounded to a multiple of `step` (a power of ten), as the shortest
/// decimal of that many places: `20.147895…` at 0.01 is `20.15`, not
/// `20.150000000000002`.
pub fn round_to(value: f64, step: f64) -> f64 {
    if !(value.is_finite() && step.is_finite() && step > 0.0) {
        return value;
    }
    let places = -step.log10().round();
    if places > 0.0 {
        // `+ 0.0` turns a rounded -0 into 0.
        format!("{value:.*}", places.min(15.0) as usize)
            .parse::<f64>()
            .map_or(value, |rounded| rounded + 0.0)
    } else {
        (value / step).round() * step + 0.0
    }
}

/// Reads a typed number: `0.6`, `1e-6`, ` 3 `, `1_000`; `None` if it is not one.
pub fn parse_number(text: &str) -> Option<f64> {
    let cleaned: String = text.trim().chars().filter(|c| *c != '_').collect();
    cleaned.parse::<f64>().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_decades_and_readings_share_one_routine() {
        assert_eq!(format_tick(35.0), "35");
        assert_eq!(format_tick(0.25), "0.25");
        assert_eq!(format_tick(1e4), "1e4");
        assert_eq!(format_tick(5e-4), "5e-4");
        assert_eq!(format_tick(-0.0), "0");
        assert_eq!(format_tick(1000.0), "1000");
        assert_eq!(format_tick(0.001), "0.001");
        assert_eq!(format_tick(1e-5), "1e-5");
        assert_eq!(format_tick(1e5), "1e5");
        assert_eq!(format_tick(2.5e6), "2.5e6");
        assert_eq!(format_decade(-1), "0.1");
        assert_eq!(format_decade(0), "1");
        assert_eq!(format_decade(2), "100");
        assert_eq!(format_decade(3), "1e3");
        assert_eq!(format_decade(-4), "1e-4");
        assert_eq!(format_significant(0.0171234, 4), "0.01712");
        assert_eq!(format_significant(1.2346e-4, 4), "1.235e-4");
    }

    #[test]
    fn a_field_shows_at_most_six_characters_and_its_edit_the_exact_value() {
        assert_eq!(format_number(20.14789581298828), "20.148");
        assert_eq!(format_number(49.91901397705078), "49.919");
        assert_eq!(format_number(0.1 + 0.2), "0.3");
        assert_eq!(format_number(2.819077862357725), "2.8191");
        assert_eq!(format_number(-0.000123456), "-1.23e-4");
        assert_eq!(format_number(123_456.789), "123457");
        for value in [20.14789581298828, 0.1 + 0.2, 7.0 / 3.0, -1e-9, 6e23] {
            assert!(
                format_number(value).chars().count() <= SHOWN_CHARS,
                "{value}"
            );
            assert_eq!(parse_number(&format_exact(value)), Some(value), "{value}");
        }
    }

    #[test]
    fn readings_have_significant_digits_units_and_no_negative_zero() {
        assert_eq!(format_quantity(0.05531390427382134, "s"), "0.05531 s");
        assert_eq!(format_quantity(44.4417, "s"), "44.44 s");
        assert_eq!(format_quantity(f64::NAN, "s"), "—");
        assert_eq!(format_significant(-0.00004, 1), "-4e-5");
        assert_eq!(format_significant(-1e-20, 3), "-1e-20");
        assert_eq!(format_difference(-1e-9, 44.0), "0");
        assert_eq!(format_difference(0.0, 0.0), "0");
        assert_eq!(format_difference(0.012, 0.25), "+0.012");
        assert_eq!(format_difference(-1.5, 100.0), "-1.5");
    }

    #[test]
    fn a_reading_next_to_its_limit_is_never_rounded_onto_it() {
        assert_eq!(format_quantity_below(2.99988, 3.0, ""), "2.9999");
        assert_eq!(format_quantity_below(2.999_995, 3.0, ""), "2.999995");
        assert_eq!(format_quantity_below(2.5, 3.0, ""), "2.5");
        assert_eq!(
            format_quantity_below(21.4284, 21.428571428571427, ""),
            "21.428"
        );
        assert_eq!(format_quantity_below(1.0, 3.0, "m/s"), "1 m/s");
        // At the limit (a stopped run's last state) it reads as the limit.
        assert_eq!(format_quantity_below(3.0, 3.0, ""), "3");
    }

    #[test]
    fn numbers_show_enough_digits_to_tell_the_value() {
        assert_eq!(format_number(0.6), "0.6");
        assert_eq!(format_number(0.0001), "1e-4");
        assert_eq!(format_number(1e-6), "1e-6");
        assert_eq!(format_number(0.000_001_5), "1.5e-6");
        assert_eq!(format_number(3.0), "3");
        assert_eq!(format_number(0.14), "0.14");
        assert_eq!(format_number(1e9), "1e9");
        assert_eq!(format_number(0.0), "0");
        assert_eq!(format_number(-2.5), "-2.5");
        for value in [0.6, 1e-6, 0.1 + 0.2, 123_456.789, 7.0 / 3.0] {
            assert_eq!(parse_number(&format_exact(value)), Some(value), "{value}");
        }
    }

    #[test]
    fn typed_text_is_read_leniently_and_letters_are_not_numbers() {
        assert_eq!(parse_number(" 1e9 "), Some(1e9));
        assert_eq!(parse_number("1_000"), Some(1000.0));
        assert_eq!(parse_number("abc"), None);
        assert_eq!(parse_number(""), None);
    }
}
