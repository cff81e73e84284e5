//! `mindart-runtime`: runs MBL programs. The interpreter of the IR ([`interp`]), the simulated
//! MinDART world ([`sim`]), team runs and the paper's experiments ([`experiment`]).
//!
//! Reads only `mindart_lang::ir` (and the analysis' plain data for soundness checks); must not
//! know the AST, the checker or the emitter.

pub mod experiment;
pub mod interp;
pub mod observe;
pub mod port;
mod prefetch;
pub mod provenance;
pub mod replay;
pub mod scripted;
pub mod sim;
pub mod summary;
pub mod team;
pub mod trace;
pub mod verify;
