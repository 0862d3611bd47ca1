//! Candidate paths: how a chromosome encodes a control polygon ([`encoding`]) and how a
//! control polygon is scored ([`evaluate`]).

pub mod encoding;
pub mod evaluate;

pub use encoding::PathEncoding;
pub use evaluate::{EvaluatedPath, Evaluation, PathEvaluator, PathLimits, PathSamples, Scratch};
