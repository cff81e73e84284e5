//! A generator of well-typed MBL programs for property tests (this crate's and the runtime's
//! soundness tests). Hidden from the docs: a test helper, not an API.
