//! MBL's types with physical dimensions. Quantities are stored in SI base units at run time
//! (metres, seconds, radians) as `f32`; the dimension lives only in the type.

use crate::syntax::ast::Unit;
use serde::Serialize;
use std::fmt;

#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum Type {
    Bool,
    Int,
    Real,
    Length,
    Duration,
    Angle,
    Pos,
    Pose,
    Color,
    Option(Box<Type>),
    Stack(Box<Type>, u32),
    /// The "no value" of actuator calls and ops without `-> T`.
    Unit,
    /// The type of `none` before it meets an `option<T>`.
    NoneLit,
    /// Produced after an error, compatible with everything so one mistake is reported once.
    Error,
}

impl Type {
    /// Numeric types that `+ - * /` and `< <= > >=` apply to.
    pub fn is_numeric(&self) -> bool {
        matches!(
            self,
            Type::Int | Type::Real | Type::Length | Type::Duration | Type::Angle
        )
    }
    /// Types represented at run time as one `f32`.
    pub fn is_quantity(&self) -> bool {
        matches!(self, Type::Length | Type::Duration | Type::Angle)
    }
    pub fn from_name(name: &str) -> Option<Type> {
        Some(match name {
            "bool" => Type::Bool,
            "int" => Type::Int,
            "real" => Type::Real,
            "length" => Type::Length,
            "duration" => Type::Duration,
            "angle" => Type::Angle,
            "pos" => Type::Pos,
            "pose" => Type::Pose,
            "color" => Type::Color,
            _ => return None,
        })
    }
}

impl fmt::Display for Type {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Type::Bool => f.write_str("bool"),
            Type::Int => f.write_str("int"),
            Type::Real => f.write_str("real"),
            Type::Length => f.write_str("length"),
            Type::Duration => f.write_str("duration"),
            Type::Angle => f.write_str("angle"),
            Type::Pos => f.write_str("pos"),
            Type::Pose => f.write_str("pose"),
            Type::Color => f.write_str("color"),
            Type::Option(t) => write!(f, "option<{t}>"),
            Type::Stack(t, n) => write!(f, "stack<{t}, {n}>"),
            Type::Unit => f.write_str("()"),
            Type::NoneLit => f.write_str("option<_>"),
            Type::Error => f.write_str("{error}"),
        }
    }
}

/// The fixed palette of color literals (`#red` ...). The index is the run-time value.
pub const COLORS: &[&str] = &[
    "red", "green", "blue", "yellow", "orange", "purple", "white",
];

pub fn color_index(name: &str) -> Option<u8> {
    COLORS.iter().position(|c| *c == name).map(|i| i as u8)
}

/// The type of a quantity written with `unit` (S-4, T-3).
pub fn unit_type(unit: Unit) -> Type {
    match unit {
        Unit::M | Unit::Cm | Unit::Mm => Type::Length,
        Unit::S | Unit::Ms | Unit::Min | Unit::H => Type::Duration,
        Unit::Deg | Unit::Rad => Type::Angle,
    }
}

/// A quantity written outside MBL source (a command-line option, a scenario or script value):
/// a number, then, glued or after spaces, one of S-4's unit suffixes (`250ms`, `1.5 h`,
/// `90deg`). Its value in SI units and its type; `None` when it is not one.
pub fn parse_quantity(text: &str) -> Option<(f64, Type)> {
    let (v, u) = Unit::parse_quantity(text)?;
    Some((v * u.to_si(), unit_type(u)))
}
