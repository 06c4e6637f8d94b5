//! The colour bar's decade labels.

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
    fn decades_read_as_numbers() {
        assert_eq!(decade_label(-1), "0.1");
        assert_eq!(decade_label(2), "100");
        assert_eq!(decade_label(3), "1e3");
        assert_eq!(decade_label(-4), "1e-4");
    }
}
