//! A 3×5 bitmap font for the colour bar's numbers (digits, `.`, `-`, `e`).
//! Bit `row * 3 + column` is set where the glyph is lit, row 0 at the top.
// Keep in sync with shaders/shapes.wgsl (KIND_GLYPH).

/// The glyph of `c`, or `None` for characters the font lacks.
pub fn glyph(c: char) -> Option<u32> {
    let rows: [&str; 5] = match c {
        '0' => ["111", "101", "101", "101", "111"],
        '1' => ["010", "110", "010", "010", "111"],
        '2' => ["111", "001", "111", "100", "111"],
        '3' => ["111", "001", "111", "001", "111"],
        '4' => ["101", "101", "111", "001", "001"],
        '5' => ["111", "100", "111", "001", "111"],
        '6' => ["111", "100", "111", "101", "111"],
        '7' => ["111", "001", "001", "001", "001"],
        '8' => ["111", "101", "111", "101", "111"],
        '9' => ["111", "101", "111", "001", "111"],
        '.' => ["000", "000", "000", "000", "010"],
        '-' => ["000", "000", "111", "000", "000"],
        'e' => ["000", "111", "111", "100", "111"],
        ' ' => ["000", "000", "000", "000", "000"],
        _ => return None,
    };
    let mut bits = 0u32;
    for (row, text) in rows.iter().enumerate() {
        for (column, lit) in text.chars().enumerate() {
            if lit == '1' {
                bits |= 1 << (row * 3 + column);
            }
        }
    }
    Some(bits)
}

/// The label of the decade 10^exponent: `0.1`, `1`, `10`, `100`, else `1e-3`, `1e4`.
pub fn decade_label(exponent: i32) -> String {
    match exponent {
        -1 => "0.1".to_owned(),
        0 => "1".to_owned(),
        1 => "10".to_owned(),
        2 => "100".to_owned(),
        _ => format!("1e{exponent}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_label_character_has_a_distinct_glyph() {
        let characters = "0123456789.-e";
        let glyphs: Vec<u32> = characters.chars().map(|c| glyph(c).unwrap()).collect();
        for (i, a) in glyphs.iter().enumerate() {
            assert_ne!(*a, 0);
            for b in &glyphs[..i] {
                assert_ne!(a, b);
            }
        }
        for exponent in -12..12 {
            assert!(decade_label(exponent).chars().all(|c| glyph(c).is_some()));
        }
    }
}
