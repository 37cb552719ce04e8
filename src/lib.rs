//! zweibein: the curvature of any surface with the discrete-gravity method of Chamseddine,
//! Malaeb and Najem — spin connections from a torsion condition on a quad mesh labelled
//! (n1, n2) from a seed face.
//!
//! The stages follow one line, each a module taking the previous one's output:
//!
//! ```text
//! mesh (read) → topology → gravity::labelling → gravity::zweibein → gravity::torsion
//!             → gravity::{paper, holonomy, reference} (curvature) → validate
//! ```
//!
//! [`pipeline`] composes them with progress and caching. Geometry is f64 throughout;
//! undefined values are NaN on purpose. Nothing here needs the `gui` feature, and nothing
//! here parses a command line: that is the binary's (`src/cli/`).

// `!(x > 0.0)` is how this crate says "not positive, or NaN": NaN must take the
// failure branch, which `x <= 0.0` would not.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Every public item says what it is (clippy runs with -D warnings in CI).
#![warn(missing_docs)]

#[cfg(feature = "gui")]
pub mod app;
mod buckets;
pub mod colour;
pub mod export;
pub mod generate;
pub mod geometry;
pub mod gravity;
pub mod levelplot;
pub mod memory;
pub mod mesh;
pub mod pick;
pub mod pipeline;
pub mod progress;
pub mod reproduce;
pub mod topology;
pub mod validate;
