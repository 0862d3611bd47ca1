//! Candidate paths: how a chromosome encodes a control polygon ([`encoding`]), how a
//! control polygon is scored ([`evaluate`]), and a chosen path as the robot drives it
//! ([`route`]).

pub mod certify;
pub mod encoding;
pub mod evaluate;
pub mod moves;
pub mod route;

pub use encoding::PathEncoding;
pub use evaluate::{
    EvaluatedPath, Evaluation, PathEvaluator, PathLimits, PathRecord, PathSamples, PieceFigures,
    Scratch, Violations,
};
pub use moves::StagingMove;
pub use route::Route;
