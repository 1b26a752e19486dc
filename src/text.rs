//! Numbers as text, one way for the CLI's tables and the messages of the library and the FMU.

use std::fmt;

/// The shortest text that parses back to `v` exactly: Rust's `{}` and `{:e}` are both the
/// shortest round-trip digits, the first without an exponent (up to 68 characters for
/// 2.48e-32), the second always with one (`1e0`): the shorter of the two. Zero is `0`, of
/// either sign (a `-0` is noise, e.g. a power of an exactly zero rate times a negative factor).
pub fn shortest(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let plain = format!("{v}");
    let sci = format!("{v:e}");
    // On a tie the plain form, which reads more easily (100, not 1e2).
    if sci.len() < plain.len() {
        sci
    } else {
        plain
    }
}

/// `v` rounded to `digits` significant digits (at least 1), written as [`shortest`] writes it.
pub fn significant(v: f64, digits: usize) -> String {
    let rounded: f64 = format!("{v:.*e}", digits.max(1) - 1).parse().unwrap_or(v);
    shortest(rounded)
}

/// A number to 3 significant digits, without an exponent where that reads better (56100, 1e9).
pub struct Sig3(pub f64);

impl fmt::Display for Sig3 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v: f64 = format!("{:.2e}", self.0).parse().unwrap_or(self.0);
        if (1e-3..1e7).contains(&v.abs()) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortest_takes_the_shorter_form_and_the_plain_one_on_a_tie() {
        for (v, want) in [
            (100.0, "100"),
            (0.001, "1e-3"),
            (0.0125, "0.0125"),
            (2.4807438848978993e-32, "2.4807438848978993e-32"),
            (-0.0, "0"),
            (0.0, "0"),
            (-1.5, "-1.5"),
            (1e21, "1e21"),
        ] {
            assert_eq!(shortest(v), want, "{v:e}");
            assert_eq!(shortest(v).parse::<f64>().unwrap(), v);
        }
    }

    #[test]
    fn significant_digits_rounded_then_shortest() {
        assert_eq!(significant(3.0792881000000003e-6, 10), "3.0792881e-6");
        assert_eq!(significant(1.6207548058369075, 7), "1.620755");
        assert_eq!(significant(0.0, 7), "0");
        assert_eq!(significant(123456.0, 2), "1.2e5");
        assert_eq!(significant(0.5, 0), "0.5");
    }

    #[test]
    fn three_significant_digits_with_an_exponent_only_out_of_the_plain_range() {
        for (v, want) in [
            (56_084.3, "56100"),
            (1e9, "1e9"),
            (4.56789, "4.57"),
            (0.0012345, "0.00123"),
            (0.00012345, "1.23e-4"),
            (-2.5e7, "-2.5e7"),
        ] {
            assert_eq!(Sig3(v).to_string(), want, "{v:e}");
        }
    }
}
