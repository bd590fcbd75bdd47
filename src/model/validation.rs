//! A rejected input names its field (the FMU variable name), its value and what was expected.
//! The checks every part of the configuration shares live here.

use std::fmt;

#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    pub field: String,
    pub value: String,
    pub expected: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid {} = {}: expected {}", self.field, self.value, self.expected)
    }
}

impl std::error::Error for ConfigError {}

pub fn reject(field: &str, value: impl fmt::Display, expected: &str) -> ConfigError {
    ConfigError {
        field: field.into(),
        value: value.to_string(),
        expected: expected.into(),
    }
}

/// A number as a reader wants it in a message: plain in the usual range, in exponent form
/// beyond it (1e308 is not printed as 309 digits).
pub fn number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

pub fn positive(field: &str, x: f64) -> Result<(), ConfigError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(reject(field, number(x), "a finite number > 0"))
    }
}

pub fn non_negative(field: &str, x: f64) -> Result<(), ConfigError> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(reject(field, number(x), "a finite number >= 0"))
    }
}

/// Within the range variables.json declares for the Real parameter `field` (its min/max, e.g. a
/// stiffness's physical lower bound, and for a damping that may be 0 its smallest positive
/// value); "at least min" when the maximum is the largest double.
pub fn in_range(field: &str, x: f64) -> Result<(), ConfigError> {
    let (min, max, _) = super::limits::range(field).unwrap_or_else(|| panic!("{field} is a Real parameter"));
    let smallest = super::limits::smallest_positive(field);
    let above_smallest = smallest.is_none_or(|s| x == 0.0 || x >= s);
    if x.is_finite() && (min..=max).contains(&x) && above_smallest {
        return Ok(());
    }
    let expected = if let Some(s) = smallest {
        format!("0 or a finite number within [{}, {}]", number(s), number(max))
    } else if max == f64::MAX {
        format!("a finite number of at least {}", number(min))
    } else {
        format!("a finite number within [{}, {}]", number(min), number(max))
    };
    Err(reject(field, number(x), &expected))
}

pub fn finite(field: &str, x: f64) -> Result<(), ConfigError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(reject(field, number(x), "a finite number"))
    }
}

/// Finite and |x| <= limit (in `unit`): the symmetric ranges of the inputs, the dip's depth and
/// the joint's angle.
pub fn within(field: &str, x: f64, limit: f64, unit: &str) -> Result<(), ConfigError> {
    if x.is_finite() && x.abs() <= limit {
        Ok(())
    } else {
        Err(reject(
            field,
            number(x),
            &format!("a finite number within +-{} {unit}", number(limit)),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_and_tiny_numbers_are_printed_in_exponent_form() {
        assert_eq!(number(1e308), "1e308");
        assert_eq!(number(2.5e-7), "2.5e-7");
        assert_eq!(number(30.0), "30");
        assert_eq!(number(f64::NAN), "NaN");
    }

    #[test]
    fn within_accepts_the_closed_symmetric_range_and_nothing_else() {
        for x in [0.0, -0.0, 2.5, -2.5, 1.0] {
            assert_eq!(within("x", x, 2.5, "m"), Ok(()), "{x}");
        }
        let beyond = 2.5_f64.next_up();
        for x in [beyond, -beyond, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let e = within("x", x, 2.5, "m").unwrap_err();
            assert_eq!(
                (e.field.as_str(), e.expected.as_str()),
                ("x", "a finite number within +-2.5 m"),
                "{x}"
            );
        }
    }
}
