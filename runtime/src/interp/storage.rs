//! The robot's storage (rule D-stack): where each var, local and stack element lives in the
//! interpreter's one run of values, and reading, writing, pushing and popping there.
//!
//! Owns the slot arithmetic over `Shape` (vars, locals by behavior, the argument runs) and
//! the stack layout (a length slot, then `N` element slots). Values are stored as given:
//! their representation was decided by lowering, except for op results and popped
//! elements, which [`Interp::write_converted`] converts by the IR's conversion table.

use super::Interp;
use mindart_lang::check::StackMethod;
use mindart_lang::ir::{eval, Place, Value};
use mindart_lang::types::Type;

pub(super) fn zero_image(ty: &Type, out: &mut Vec<Value>) {
    match ty {
        Type::Stack(_, n) => {
            out.push(Value::Int(0));
            out.resize(out.len() + *n as usize, Value::Unit);
        }
        t => out.push(Value::zero(t)),
    }
}

fn stack_shape(ty: &Type) -> (u32, Value) {
    match ty {
        Type::Stack(elem, n) => (*n, Value::zero(elem)),
        _ => (0, Value::Unit),
    }
}

impl<'m> Interp<'m> {
    /// The argument run starting at `base`: the scratch run or a behavior's latched run, each
    /// the platform's largest arity long.
    pub(super) fn room_at(&self, base: usize) -> usize {
        self.vals
            .len()
            .saturating_sub(self.shape.scratch_off)
            .min(self.vals.len().saturating_sub(base))
    }

    pub(super) fn slot(&self, place: Place, bi: usize) -> (bool, usize) {
        match place {
            Place::Var(v) => {
                let slot = self.shape.var_slot.get(v).copied();
                (true, slot.map_or(usize::MAX, |s| s as usize))
            }
            Place::Local(l) => {
                let Some(r) = self.shape.beh.get(bi) else {
                    return (false, usize::MAX);
                };
                let off = self
                    .shape
                    .local_offs
                    .get((r.offs_base as usize).saturating_add(l))
                    .copied();
                (
                    false,
                    off.map_or(usize::MAX, |o| r.local_base as usize + o as usize),
                )
            }
        }
    }

    pub(super) fn place_type(&self, place: Place, bi: usize) -> Option<&'m Type> {
        match place {
            Place::Var(v) => self.m.vars.get(v).map(|v| &v.ty),
            Place::Local(l) => self.behavior(bi).locals.get(l).map(|l| &l.ty),
        }
    }

    pub(super) fn read_slot(&self, var: bool, s: usize) -> Value {
        let sh = &*self.shape;
        let store = if var {
            &self.vals[sh.vars_off..sh.locals_off]
        } else {
            &self.vals[sh.locals_off..sh.locals_end]
        };
        store.get(s).copied().unwrap_or(Value::Unit)
    }

    pub(super) fn write_slot(&mut self, var: bool, s: usize, v: Value) {
        let sh = &*self.shape;
        let store = if var {
            &mut self.vals[sh.vars_off..sh.locals_off]
        } else {
            &mut self.vals[sh.locals_off..sh.locals_end]
        };
        if let Some(x) = store.get_mut(s) {
            *x = v;
        }
    }

    /// Stores `v` in `place`. The value already has the place's representation: lowering
    /// converted it (D-11), or [`Interp::write_converted`] did.
    pub(super) fn write_place(&mut self, place: Place, bi: usize, v: Value) {
        let (var, s) = self.slot(place, bi);
        self.write_slot(var, s, v);
    }

    /// Stores a value of static type `from` that comes from outside an expression (an op's
    /// result, a popped element) in `place`, converted to the place's declared type by the
    /// table lowering uses for expressions (`ir::eval::conversions`).
    pub(super) fn write_converted(&mut self, place: Place, bi: usize, v: Value, from: &Type) {
        let mut v = v;
        if let Some(to) = self.place_type(place, bi) {
            for &c in eval::conversions(from, to) {
                v = eval::convert(c, v);
            }
        }
        self.write_place(place, bi, v);
    }

    pub(super) fn push(&mut self, place: Place, bi: usize, v: Value) {
        let (cap, _) = self
            .place_type(place, bi)
            .map_or((0, Value::Unit), stack_shape);
        // Lowering converted the value to the element type (as the firmware's typed array).
        let (var, s) = self.slot(place, bi);
        let len = self.read_slot(var, s).as_i32().max(0) as u32;
        if len < cap {
            self.write_slot(var, s + 1 + len as usize, v);
            self.write_slot(var, s, Value::Int(len as i32 + 1));
        }
    }

    pub(super) fn pop(&mut self, place: Place, bi: usize) -> Value {
        let (_, zero) = self
            .place_type(place, bi)
            .map_or((0, Value::Unit), stack_shape);
        let (var, s) = self.slot(place, bi);
        let len = self.read_slot(var, s).as_i32();
        if len <= 0 {
            return zero;
        }
        self.write_slot(var, s, Value::Int(len - 1));
        self.read_slot(var, s + len as usize)
    }

    pub(super) fn stack_method(&self, m: StackMethod, place: Place, bi: usize) -> Value {
        let (cap, zero) = self
            .place_type(place, bi)
            .map_or((0, Value::Unit), stack_shape);
        let (var, s) = self.slot(place, bi);
        let len = self.read_slot(var, s).as_i32().max(0);
        match m {
            StackMethod::Empty => Value::Bool(len == 0),
            StackMethod::Full => Value::Bool(len as u32 >= cap),
            StackMethod::Len => Value::Int(len),
            StackMethod::Top if len > 0 => self.read_slot(var, s + len as usize),
            _ => zero,
        }
    }
}
