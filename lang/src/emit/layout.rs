//! Static memory of the emitted firmware: how each MBL type is stored in the program struct
//! and the `#[repr(C)]` layout rules that give the struct's size (`state_bytes`).
//!
//! The struct declarations the emitter writes and the sizes computed here come from the same
//! [`StructDef`]s, so the reported RAM is the size of what is compiled; the emitted crate checks
//! it with `core::mem::size_of`. Must not know the scheduler or the IR's instructions.

use crate::types::Type;

/// Size and alignment of a stored type, in bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    pub size: usize,
    pub align: usize,
}

impl Layout {
    pub const fn new(size: usize, align: usize) -> Layout {
        Layout { size, align }
    }
}

fn round_up(n: usize, align: usize) -> usize {
    if align <= 1 {
        n
    } else {
        n.div_ceil(align) * align
    }
}

/// One field of an emitted `#[repr(C)]` struct.
#[derive(Clone, Debug)]
pub struct Field {
    pub name: String,
    pub rust_ty: String,
    pub layout: Layout,
    /// Doc comment (why the field exists, or the `.mbl` line it comes from).
    pub doc: String,
}

/// An emitted `#[repr(C)]` struct: fields in declaration order, laid out as C would.
#[derive(Clone, Debug, Default)]
pub struct StructDef {
    pub name: String,
    pub fields: Vec<Field>,
}

impl StructDef {
    pub fn new(name: impl Into<String>) -> StructDef {
        StructDef {
            name: name.into(),
            fields: Vec::new(),
        }
    }

    pub fn field(
        &mut self,
        name: impl Into<String>,
        rust_ty: impl Into<String>,
        layout: Layout,
        doc: impl Into<String>,
    ) {
        self.fields.push(Field {
            name: name.into(),
            rust_ty: rust_ty.into(),
            layout,
            doc: doc.into(),
        });
    }

    /// repr(C): each field at the next offset aligned to it, the size rounded up to the
    /// largest alignment; an empty struct has size 0 and alignment 1.
    pub fn layout(&self) -> Layout {
        let mut offset = 0;
        let mut align = 1;
        for f in &self.fields {
            offset = round_up(offset, f.layout.align) + f.layout.size;
            align = align.max(f.layout.align);
        }
        Layout::new(round_up(offset, align), align)
    }
}

pub const BOOL: Layout = Layout::new(1, 1);
pub const U8: Layout = Layout::new(1, 1);
pub const U16: Layout = Layout::new(2, 2);
pub const U32: Layout = Layout::new(4, 4);
pub const F32: Layout = Layout::new(4, 4);

/// An array `[T; n]`.
pub fn array(elem: Layout, n: usize) -> Layout {
    Layout::new(elem.size * n, elem.align)
}

/// Rust type used for a *stored* MBL value (fields of vars, params, locals, sensors).
/// Options are the emitted `#[repr(C)] Opt<T>` (a flag then the value), stacks the emitted
/// `Stack<T, N>` (the items then a `u32` length), so their layout is fixed by repr(C) rules.
pub fn stored(ty: &Type) -> (String, Layout) {
    match ty {
        Type::Bool => ("bool".into(), BOOL),
        Type::Int => ("i32".into(), U32),
        Type::Real | Type::Length | Type::Duration | Type::Angle => ("f32".into(), F32),
        Type::Pos => ("Pos".into(), Layout::new(8, 4)),
        Type::Pose => ("Pose".into(), Layout::new(12, 4)),
        Type::Color => ("u8".into(), U8),
        Type::Option(inner) => {
            let (name, l) = stored(inner);
            let mut s = StructDef::new("Opt");
            s.field("some", "bool", BOOL, "");
            s.field("value", name.clone(), l, "");
            (format!("Opt<{name}>"), s.layout())
        }
        Type::Stack(inner, n) => {
            let (name, l) = stored(inner);
            let mut s = StructDef::new("Stack");
            s.field("items", format!("[{name}; {n}]"), array(l, *n as usize), "");
            s.field("len", "u32", U32, "");
            (format!("Stack<{name}, {n}>"), s.layout())
        }
        Type::NoneLit => ("Opt<bool>".into(), Layout::new(2, 1)),
        Type::Unit | Type::Error => ("()".into(), Layout::new(0, 1)),
    }
}

/// Rust type of an MBL value inside an expression (options are `core::option::Option`).
pub fn value_ty(ty: &Type) -> String {
    match ty {
        Type::Option(inner) => format!("Option<{}>", value_ty(inner)),
        Type::NoneLit => "Option<bool>".into(),
        other => stored(other).0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repr_c_pads_between_fields_and_at_the_end() {
        let mut s = StructDef::new("S");
        s.field("a", "u8", U8, "");
        s.field("b", "u32", U32, "");
        s.field("c", "u8", U8, "");
        assert_eq!(s.layout(), Layout::new(12, 4));
    }

    #[test]
    fn option_and_stack_layouts() {
        assert_eq!(
            stored(&Type::Option(Box::new(Type::Pose))).1,
            Layout::new(16, 4)
        );
        assert_eq!(
            stored(&Type::Option(Box::new(Type::Bool))).1,
            Layout::new(2, 1)
        );
        assert_eq!(
            stored(&Type::Stack(Box::new(Type::Pos), 3)).1,
            Layout::new(28, 4)
        );
        assert_eq!(
            stored(&Type::Stack(Box::new(Type::Bool), 3)).1,
            Layout::new(8, 4)
        );
    }
}
