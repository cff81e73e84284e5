//! The scenario's unit parser: a quantity written as a string with an explicit unit (`"0.7m"`,
//! `"5s"`, `"90deg"`, `"0.25m/s"`, `"120deg/s"`) to an `f64` in SI base units (m, s, rad, m/s,
//! rad/s). Knows dimensions and unit names; must not know scenario keys or the world.

use std::fmt;

/// The physical dimension a scenario key expects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dim {
    Length,
    Duration,
    Angle,
    Speed,
    AngularSpeed,
}

impl Dim {
    /// The units accepted for this dimension, with their factor to SI.
    fn units(self) -> &'static [(&'static str, f64)] {
        match self {
            Dim::Length => &[("m", 1.0), ("cm", 0.01), ("mm", 0.001), ("km", 1000.0)],
            Dim::Duration => &[("s", 1.0), ("ms", 0.001), ("min", 60.0), ("h", 3600.0)],
            Dim::Angle => &[("deg", std::f64::consts::PI / 180.0), ("rad", 1.0)],
            Dim::Speed => &[("m/s", 1.0), ("cm/s", 0.01), ("mm/s", 0.001)],
            Dim::AngularSpeed => &[("deg/s", std::f64::consts::PI / 180.0), ("rad/s", 1.0)],
        }
    }

    /// What to suggest in a hint: the usual units of this dimension.
    pub fn hint(self) -> String {
        let names: Vec<&str> = self.units().iter().map(|(u, _)| *u).collect();
        format!("use {}", names.join(", "))
    }

    pub fn name(self) -> &'static str {
        match self {
            Dim::Length => "length",
            Dim::Duration => "duration",
            Dim::Angle => "angle",
            Dim::Speed => "speed",
            Dim::AngularSpeed => "angular speed",
        }
    }

    /// An example value, for hints.
    pub fn example(self) -> &'static str {
        match self {
            Dim::Length => "\"0.7m\"",
            Dim::Duration => "\"5s\"",
            Dim::Angle => "\"90deg\"",
            Dim::Speed => "\"0.25m/s\"",
            Dim::AngularSpeed => "\"90deg/s\"",
        }
    }
}

/// Why a quantity string did not parse.
#[derive(Clone, Debug, PartialEq)]
pub enum UnitError {
    /// No number at the start.
    NoNumber,
    /// A number without a unit.
    MissingUnit,
    /// A unit this dimension does not have (it may be another dimension's).
    UnknownUnit(String),
    /// Not finite (`inf`, `nan`) or too large.
    NotFinite,
}

impl fmt::Display for UnitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UnitError::NoNumber => f.write_str("expected a number followed by a unit"),
            UnitError::MissingUnit => f.write_str("missing unit"),
            UnitError::UnknownUnit(u) => write!(f, "unknown unit \"{u}\""),
            UnitError::NotFinite => f.write_str("the number is not finite"),
        }
    }
}

/// Parse `text` as a quantity of dimension `dim`, in SI base units. Whitespace between the
/// number and the unit is allowed (`"0.7 m"`).
pub fn parse_quantity(text: &str, dim: Dim) -> Result<f64, UnitError> {
    let t = text.trim();
    let end = t
        .char_indices()
        .find(|&(i, c)| {
            !(c.is_ascii_digit()
                || c == '.'
                || c == '_'
                || ((c == '-' || c == '+') && (i == 0 || t[..i].ends_with(['e', 'E'])))
                || ((c == 'e' || c == 'E')
                    && i > 0
                    && t[i + 1..]
                        .starts_with(|d: char| d.is_ascii_digit() || d == '-' || d == '+')))
        })
        .map_or(t.len(), |(i, _)| i);
    let number = &t[..end];
    let unit = t[end..].trim();
    let value: f64 = number
        .replace('_', "")
        .parse()
        .map_err(|_| UnitError::NoNumber)?;
    if !value.is_finite() {
        return Err(UnitError::NotFinite);
    }
    if unit.is_empty() {
        return Err(UnitError::MissingUnit);
    }
    let factor = dim
        .units()
        .iter()
        .find(|(u, _)| *u == unit)
        .map(|(_, f)| *f)
        .ok_or_else(|| UnitError::UnknownUnit(unit.to_string()))?;
    let si = value * factor;
    if si.is_finite() {
        Ok(si)
    } else {
        Err(UnitError::NotFinite)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_each_dimension_to_si() {
        assert_eq!(parse_quantity("0.7m", Dim::Length), Ok(0.7));
        assert_eq!(parse_quantity("70cm", Dim::Length), Ok(0.7000000000000001));
        assert_eq!(parse_quantity("400ms", Dim::Duration), Ok(0.4));
        assert_eq!(parse_quantity("2 min", Dim::Duration), Ok(120.0));
        // The duration units of MBL (S-4), so a scenario says `"1h"` as a program does.
        assert_eq!(parse_quantity("1.5h", Dim::Duration), Ok(5400.0));
        let r = parse_quantity("90deg", Dim::Angle).unwrap_or(0.0);
        assert!((r - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!(parse_quantity("0.25m/s", Dim::Speed), Ok(0.25));
        assert_eq!(parse_quantity("-1.5e1m", Dim::Length), Ok(-15.0));
    }

    #[test]
    fn rejects_bad_quantities() {
        assert_eq!(parse_quantity("m", Dim::Length), Err(UnitError::NoNumber));
        assert_eq!(
            parse_quantity("3", Dim::Length),
            Err(UnitError::MissingUnit)
        );
        assert_eq!(
            parse_quantity("3kph", Dim::Speed),
            Err(UnitError::UnknownUnit("kph".into()))
        );
        // A unit of another dimension is not accepted.
        assert_eq!(
            parse_quantity("3s", Dim::Length),
            Err(UnitError::UnknownUnit("s".into()))
        );
        assert_eq!(
            parse_quantity("1e999m", Dim::Length),
            Err(UnitError::NotFinite)
        );
    }
}
