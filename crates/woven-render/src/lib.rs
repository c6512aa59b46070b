//! # woven-render
//!
//! A physically based unidirectional path tracer on an `obvhs` BVH, with the woven fabric
//! material of `woven-core`. Works on data in memory; file formats live in `woven-cli`.

#![deny(missing_docs)]
