//! The woven material: the whole model behind one small API (docs/model.md §9; paper §4–§6).
//!
//! * `params`: `WovenParams`, what a material is built from (the weave geometry, both families'
//!   appearance and fibre detail, the lobe combination, the toggles, per-yarn tints);
//! * `overrides`: the flat, all-optional form a scene file gives parameters in, applied on top
//!   of a starting `WovenParams` with each key's range checked;
//! * `preset`: named starting points and where their numbers come from;
//! * `tints`: the per-yarn tint tables, validated and turned into tinted lobes;
//! * `material`: `WovenMaterial`, built once (textures baked, tables built), per hit
//!   `resolve` (parallax, pattern mapping, fibre lookup, double-layer attenuation) and the
//!   inter-yarn shadowing factor (flat meshes, and curved meshes with a renderer-traced ray);
//! * `yarn_point`: what `resolve` returns, a gap (the ray continues unchanged: delta
//!   transmission, weight 1) or a `YarnPoint`, the BYSDF there with its `wo`-only terms
//!   computed once.
//!
//! Directions and `MeshPoint` vectors are in the mesh's local shading frame (`z` = shading
//! normal). Nothing here allocates per call or uses `dyn`.

pub(crate) mod colour;
pub(crate) mod material;
pub(crate) mod overrides;
pub(crate) mod params;
pub(crate) mod preset;
pub(crate) mod reflectance;
#[cfg(test)]
mod tests;
pub(crate) mod tints;
pub(crate) mod yarn_point;
