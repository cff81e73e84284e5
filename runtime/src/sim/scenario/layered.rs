//! Reading one key: the user's value if given, else the default's ([`pick!`]), checked as a
//! quantity of a dimension, within a range or a limit.

use super::super::units::Dim;
use super::locate::Src;
use super::raw::{Pair, Q};
use super::ScenarioError;
use toml::Spanned;

/// A key's value with the text it came from and its dotted name.
pub(super) type Got<'s, T> = Result<(&'s T, &'s Src<'s>, &'static str), ScenarioError>;

/// The user's source and the default's, read field by field: the user's value if given.
pub(super) struct Layered<'a> {
    pub(super) user: &'a Src<'a>,
    pub(super) base: &'a Src<'a>,
}

pub(super) fn missing(key: &str) -> ScenarioError {
    ScenarioError {
        file: "default.toml".into(),
        message: "the default scenario has no value for this key".into(),
        line: None,
        column: None,
        key: key.into(),
        hint: Some("this is a bug in the embedded default scenario".into()),
    }
}

macro_rules! pick {
    ($l:expr, $sec:ident . $f:ident) => {{
        let key = concat!(stringify!($sec), ".", stringify!($f));
        match (&$l.user.raw.$sec.$f, &$l.base.raw.$sec.$f) {
            (Some(v), _) => Ok((v, $l.user, key)),
            (None, Some(v)) => Ok((v, $l.base, key)),
            (None, None) => Err($crate::sim::scenario::layered::missing(key)),
        }
    }};
}
pub(super) use pick;

impl Layered<'_> {
    /// A positive quantity no larger than `max` (a resource limit or a physical bound).
    pub(super) fn at_most(
        &self,
        got: Got<Q>,
        dim: Dim,
        max: f64,
        unit: &str,
    ) -> Result<f64, ScenarioError> {
        let (q, src, key) = got?;
        let v = self.quantity_of(Ok((q, src, key)), dim, 0.0, true)?;
        if v > max {
            return Err(src.error(
                q.span(),
                key,
                format!(
                    "\"{}\" is above the limit of {} {unit}",
                    q.get_ref(),
                    (max * 1e6).round() / 1e6
                ),
                Some("docs/spec.md lists the limits of a scenario".into()),
            ));
        }
        Ok(v)
    }

    pub(super) fn quantity_of(
        &self,
        got: Got<Q>,
        dim: Dim,
        min: f64,
        positive: bool,
    ) -> Result<f64, ScenarioError> {
        let (q, src, key) = got?;
        let v = src.quantity(q, key, dim)?;
        if v < min || (positive && v <= 0.0) {
            let what = if positive {
                "positive"
            } else {
                "at least the minimum"
            };
            return Err(src.error(
                q.span(),
                key,
                format!("must be {what}, got \"{}\"", q.get_ref()),
                Some(format!("use a {} like {}", dim.name(), dim.example())),
            ));
        }
        Ok(v)
    }

    pub(super) fn pos(&self, got: Got<Pair>) -> Result<(f64, f64), ScenarioError> {
        let (p, src, key) = got?;
        src.pair(p, key)
    }

    /// A length: positive, or any when `positive` is false.
    pub(super) fn len(&self, got: Got<Q>, positive: bool) -> Result<f64, ScenarioError> {
        self.quantity_of(
            got,
            Dim::Length,
            if positive { 0.0 } else { f64::NEG_INFINITY },
            positive,
        )
    }

    pub(super) fn nonneg_len(&self, got: Got<Q>) -> Result<f64, ScenarioError> {
        self.quantity_of(got, Dim::Length, 0.0, false)
    }

    pub(super) fn ang(&self, got: Got<Q>) -> Result<f64, ScenarioError> {
        self.quantity_of(got, Dim::Angle, f64::NEG_INFINITY, false)
    }

    pub(super) fn pos_ang(&self, got: Got<Q>) -> Result<f64, ScenarioError> {
        self.quantity_of(got, Dim::Angle, 0.0, true)
    }

    /// A count in `[min, max]`.
    pub(super) fn count(
        &self,
        got: Got<Spanned<i64>>,
        min: i64,
        max: i64,
    ) -> Result<usize, ScenarioError> {
        let (v, src, key) = got?;
        let n = *v.get_ref();
        if n < min || n > max {
            return Err(src.error(
                v.span(),
                key,
                format!("must be between {min} and {max}, got {n}"),
                None,
            ));
        }
        Ok(n as usize)
    }
}

/// A time of the run: a duration that is not negative.
pub(super) fn time(src: &Src, q: &Q, key: &str) -> Result<f64, ScenarioError> {
    let v = src.quantity(q, key, Dim::Duration)?;
    if v < 0.0 {
        return Err(src.error(
            q.span(),
            key,
            format!("a time of the run is at least 0, got \"{}\"", q.get_ref()),
            Some("times count from the start of the run, e.g. \"120s\"".into()),
        ));
    }
    Ok(v)
}

pub(super) fn secs_to_ms(s: f64) -> u32 {
    mindart_lang::ir::secs_to_ms(s as f32)
}
