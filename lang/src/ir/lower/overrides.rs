//! `--set name=value` overrides (codes E0601-E0603): each value a literal constant of the
//! param's type, parsed by the expression parser, spanned in a synthetic `<command line>`
//! file; an unknown name gets the checker's did-you-mean (`check::suggest`).

use super::*;
use crate::diag::Code;

impl Cx<'_> {
    pub(super) fn apply_overrides(
        &mut self,
        sources: &mut SourceMap,
        overrides: &[String],
    ) -> Result<(), Vec<Diagnostic>> {
        let text = overrides.join(" ");
        let file = sources.add("<command line>", text.clone());
        let mut errs = Vec::new();
        let mut at = 0usize;
        for o in overrides {
            let whole = Span::new(file, at, at + o.len());
            let start = at;
            at += o.len() + 1;
            let Some((name, value)) = o.split_once('=') else {
                errs.push(
                    Diagnostic::error(
                        Code::E0603,
                        format!("`--set {o}` is not `name=value`"),
                        whole,
                        "expected `name=value`",
                    )
                    .with_help("write e.g. `--set localize_time=18s`"),
                );
                continue;
            };
            let name_t = name.trim();
            let nstart = start + (name.len() - name.trim_start().len());
            let name_span = Span::new(file, nstart, nstart + name_t.len());
            let vstart = start + name.len() + 1;
            let value_span = Span::new(file, vstart, vstart + value.len());
            let pid = self.params.iter().position(|p| p.name == name_t);
            if pid.is_none() && name_t != timing::TICK_PARAM {
                let mut d = Diagnostic::error(
                    Code::E0601,
                    format!("`--set`: no param named `{name_t}`"),
                    name_span,
                    "unknown param",
                );
                if let Some(s) = crate::check::suggest::closest(
                    name_t,
                    self.params.iter().map(|p| p.name.as_str()),
                ) {
                    d = d.with_help(format!("did you mean `{s}`?"));
                } else {
                    let all: Vec<&str> = self.params.iter().map(|p| p.name.as_str()).collect();
                    d = d.with_help(format!("the params are: {}", all.join(", ")));
                }
                errs.push(d);
                continue;
            }
            // `tick` is reserved (rule H-time): a duration even when no param declares it.
            let ty = pid.map_or(Type::Duration, |p| self.params[p].ty.clone());
            let padded = format!("{}{value}", " ".repeat(vstart));
            let mut next_id = 0u32;
            let parsed = crate::syntax::parser::parse_expr(&padded, file, &mut next_id)
                .map_err(|ds| {
                    ds.first()
                        .map_or_else(|| "it does not parse".to_string(), |d| d.message.clone())
                })
                .and_then(|e| literal(&e));
            match parsed {
                Err(why) => errs.push(
                    Diagnostic::error(
                        Code::E0603,
                        format!("`--set {name_t}`: the value is not a literal constant ({why})"),
                        value_span,
                        format!("expected {} {ty} literal", article(&ty)),
                    )
                    .with_help(format!("write a literal, e.g. `{name_t}={}`", example(&ty))),
                ),
                Ok((v, found)) => match (fit(v, &found, &ty), pid) {
                    (Some(v), Some(pid)) => self.params[pid].value = v,
                    (Some(v), None) => self.tick_set = Some(v),
                    (None, _) => {
                        let mut d = Diagnostic::error(
                            Code::E0602,
                            format!("`--set {name_t}`: expected {ty}, found {found}"),
                            value_span,
                            format!("this is {} {found}", article(&found)),
                        );
                        if let Some(pid) = pid {
                            d = d.with_label(
                                self.params[pid].span,
                                format!("`{name_t}` is declared {ty} here"),
                            );
                        }
                        errs.push(d.with_help(format!("write e.g. `{name_t}={}`", example(&ty))));
                    }
                },
            }
        }
        if errs.is_empty() {
            Ok(())
        } else {
            Err(errs)
        }
    }
}

pub(super) fn article(t: &Type) -> &'static str {
    let s = t.to_string();
    if s.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

pub(super) fn example(t: &Type) -> &'static str {
    match t {
        Type::Bool => "true",
        Type::Int => "3",
        Type::Real => "0.5",
        Type::Length => "1.5m",
        Type::Duration => "18s",
        Type::Angle => "90deg",
        Type::Pos => "(1m, 2m)",
        Type::Pose => "(1m, 2m, 90deg)",
        Type::Color => "#red",
        _ => "none",
    }
}

/// A literal from the command line (parsed by `syntax::parser::parse_expr`): its value in SI
/// units and its type. Anything but a literal (a name, an operator other than a leading `-`, a
/// call) is refused.
pub(super) fn literal(e: &ast::Expr) -> Result<(Value, Type), String> {
    use ast::ExprKind as K;
    Ok(match &e.kind {
        K::Int(i) => match i32::try_from(*i) {
            Ok(i) => (Value::Int(i), Type::Int),
            Err(_) => return Err(format!("{i} does not fit an int")),
        },
        K::Real(x) => (Value::Num(*x as f32), Type::Real),
        K::Quantity { value, unit } => {
            let ty = crate::types::unit_type(*unit);
            (Value::Num((*value * unit.to_si()) as f32), ty)
        }
        K::Bool(b) => (Value::Bool(*b), Type::Bool),
        K::None => (Value::None, Type::NoneLit),
        K::Color(c) => match crate::types::color_index(c) {
            Some(i) => (Value::Color(i), Type::Color),
            None => return Err(format!("`#{c}` is not a color")),
        },
        K::Paren(x) => literal(x)?,
        K::Unary {
            op: ast::UnOp::Neg,
            operand,
        } => match literal(operand)? {
            (Value::Int(i), t) => (Value::Int(i.wrapping_neg()), t),
            (Value::Num(x), t) => (Value::Num(-x), t),
            _ => return Err("only a number can be negated".into()),
        },
        K::Tuple(es) => {
            let parts: Vec<(Value, Type)> = es.iter().map(literal).collect::<Result<_, _>>()?;
            let len = |i: usize| parts.get(i).is_some_and(|(_, t)| *t == Type::Length);
            match parts.len() {
                2 if len(0) && len(1) => (
                    Value::Pos(parts[0].0.as_f32(), parts[1].0.as_f32()),
                    Type::Pos,
                ),
                3 if len(0) && len(1) && parts[2].1 == Type::Angle => (
                    Value::Pose(
                        parts[0].0.as_f32(),
                        parts[1].0.as_f32(),
                        parts[2].0.as_f32(),
                    ),
                    Type::Pose,
                ),
                _ => {
                    return Err(
                        "a position is `(x, y)` or `(x, y, theta)` with lengths and an angle"
                            .into(),
                    )
                }
            }
        }
        _ => return Err("it is an expression, not a literal".into()),
    })
}

/// The literal as a value of the param's type, if it fits (an int fits a real).
pub(super) fn fit(v: Value, found: &Type, want: &Type) -> Option<Value> {
    match (found, want) {
        (a, b) if a == b => Some(v),
        (Type::Int, Type::Real) => Some(Value::Num(v.as_f32())),
        (Type::NoneLit, Type::Option(_)) => Some(Value::None),
        (f, Type::Option(inner)) => fit(v, f, inner),
        _ => None,
    }
}
