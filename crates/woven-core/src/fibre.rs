//! Ply and fibre detail through two 1D cross-section textures (paper §4.2).

pub(crate) mod detail;
pub(crate) mod hash;
#[cfg(test)]
mod tests;
pub(crate) mod texture;
pub(crate) mod xsection;
