//! Ply and fibre detail through two 1D cross-section textures (paper §4.2).

pub mod detail;
pub(crate) mod hash;
pub mod texture;
pub mod xsection;
