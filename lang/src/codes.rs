//! The registry of diagnostic codes: every code a stage may report, the stage that reports
//! it, and its `explain` page. A diagnostic names its code with [`Code`]
//! ([`Diagnostic::error`](crate::diag::Diagnostic) takes nothing else).
//! `lang/tests/explain_pages.rs` runs every page's examples at the code's
//! stage and checks that `lang/src` uses exactly the codes listed here.
//!
//! Codes are part of the contract: E01xx syntax, E02xx names, types, units and
//! well-formedness, E03xx hazards, W04xx lints (W040x from the checker, W041x from the
//! analysis), E06xx command-line `--set` overrides.

/// The stage of the pipeline that reports a code; an example of the code fails there, and no
/// earlier stage reports it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stage {
    /// The lexer and parser ([`crate::syntax`]).
    Syntax,
    /// Names, types, units and well-formedness ([`crate::check`]).
    Check,
    /// Lowering with `--set` overrides ([`crate::ir::lower`]).
    Overrides,
    /// Hazard analysis and lints on the lowered module ([`crate::analysis`]).
    Analysis,
}

macro_rules! codes {
    ($($(#[doc = $doc:literal])* $code:ident => $stage:ident,)*) => {
        /// A diagnostic code. The doc line of each is its explain page's title.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum Code {
            $($(#[doc = $doc])* $code,)*
        }

        impl Code {
            /// Every code, in order.
            pub const ALL: &'static [Code] = &[$(Code::$code,)*];

            /// The code as written in diagnostics and explain pages: `"E0101"`.
            pub const fn as_str(self) -> &'static str {
                match self {
                    $(Code::$code => stringify!($code),)*
                }
            }

            /// The stage that reports it.
            pub const fn stage(self) -> Stage {
                match self {
                    $(Code::$code => Stage::$stage,)*
                }
            }
        }
    };
}

codes! {
    /// syntax error (unexpected token)
    E0101 => Syntax,
    /// unclosed bracket
    E0102 => Syntax,
    /// unknown unit suffix
    E0103 => Syntax,
    /// reserved word used as a name
    E0104 => Syntax,
    /// unterminated string literal
    E0105 => Syntax,
    /// stray character
    E0106 => Syntax,
    /// number literal out of range
    E0107 => Syntax,
    /// unexpected closing bracket
    E0108 => Syntax,
    /// behavior clause given twice
    E0109 => Syntax,
    /// nested too deeply
    E0110 => Syntax,
    /// unterminated block comment
    E0111 => Syntax,
    /// cannot find an imported file
    E0201 => Check,
    /// import cycle
    E0202 => Check,
    /// a name is declared twice
    E0203 => Check,
    /// cannot find a name
    E0204 => Check,
    /// unknown type
    E0205 => Check,
    /// mismatched types
    E0206 => Check,
    /// mismatched units
    E0207 => Check,
    /// a name of the wrong kind
    E0208 => Check,
    /// wrong number of arguments
    E0209 => Check,
    /// a timed or side-effecting call inside an expression
    E0210 => Check,
    /// not a constant expression
    E0211 => Check,
    /// invalid type
    E0212 => Check,
    /// cannot assign
    E0213 => Check,
    /// unknown field or method
    E0214 => Check,
    /// a stack is not a value
    E0215 => Check,
    /// no initial state
    E0216 => Check,
    /// more than one initial state
    E0217 => Check,
    /// two behaviors of a state have the same priority
    E0218 => Check,
    /// `goto` to an unknown state
    E0219 => Check,
    /// a `loop` with no yield point
    E0220 => Check,
    /// a behavior has no trigger
    E0221 => Check,
    /// `preserves` names a device without state
    E0222 => Check,
    /// `for` needs an actuator command
    E0223 => Check,
    /// more than one program
    E0224 => Check,
    /// nothing to check
    E0225 => Check,
    /// duration or count out of range
    E0226 => Check,
    /// unbounded priority inversion
    E0301 => Analysis,
    /// blocking exceeds deadline
    E0302 => Analysis,
    /// re-entrancy hazard
    E0303 => Analysis,
    /// deadlock
    E0304 => Analysis,
    /// device race
    E0305 => Analysis,
    /// re-entrant lock
    E0306 => Analysis,
    /// unknown param in `--set`
    E0601 => Overrides,
    /// `--set` value of the wrong type
    E0602 => Overrides,
    /// `--set` is not `name=value` with a literal
    E0603 => Overrides,
    /// unreachable state
    W0401 => Check,
    /// `goto` inside a `lock`
    W0402 => Check,
    /// a statement with no effect
    W0403 => Check,
    /// behavior can never win
    W0410 => Analysis,
    /// unused sensor
    W0411 => Analysis,
    /// unused param
    W0412 => Analysis,
    /// var never read
    W0413 => Analysis,
    /// unused device
    W0414 => Analysis,
    /// lock-order cycle that no schedule can close
    W0415 => Analysis,
}

impl Code {
    /// The code written `s` (case-insensitive), if it is one.
    pub fn parse(s: &str) -> Option<Code> {
        let s = s.trim();
        Code::ALL
            .iter()
            .copied()
            .find(|c| c.as_str().eq_ignore_ascii_case(s))
    }

    /// A warning code (W...), not an error.
    pub fn is_warning(self) -> bool {
        self.as_str().starts_with('W')
    }

    /// Its `mindartc explain` page (`lang/explain/CODE.md`).
    pub fn explain_page(self) -> Option<&'static str> {
        crate::explain::page(self.as_str())
    }
}

impl From<Code> for &'static str {
    fn from(c: Code) -> &'static str {
        c.as_str()
    }
}

impl std::fmt::Display for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl PartialEq<Code> for &str {
    fn eq(&self, other: &Code) -> bool {
        *self == other.as_str()
    }
}
