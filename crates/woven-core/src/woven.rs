//! [`WovenMaterial`]: the whole model behind one small API (model.md §9; paper §4–§6).
//!
//! Built once from [`WovenParams`] (weave geometry for [`WeaveGeometry`], both families'
//! appearance and fibre detail, toggles); per hit:
//!
//! 1. [`WovenMaterial::resolve`]`(&MeshPoint, wo)` → [`Resolved::Gap`] (the ray continues
//!    unchanged: delta transmission, weight 1) or [`Resolved::Yarn`]`(YarnPoint)` — parallax,
//!    pattern mapping, fibre lookup and double-layer attenuation are done here;
//! 2. [`YarnPoint`] implements [`Bsdf`] (`eval` = f·|cos|, `pdf`, `sample`; plus
//!    [`YarnPoint::eval_pdf`]), with the BYSDF's `wo`-only terms computed once in `resolve`;
//! 3. [`WovenMaterial::shadow`] gives the inter-yarn shadowing factor (0 or 1) for a light
//!    direction (1 when shadowing is off); [`WovenMaterial::shadow_query`] once per vertex and
//!    [`WovenMaterial::shadow_with`] per direction give the same factor with the
//!    light-independent part shared.
//!
//! Directions and `MeshPoint` vectors are in the mesh's local shading frame (`z` = shading
//! normal). Nothing here allocates per call or uses `dyn`.

pub(crate) mod material;
pub(crate) mod params;
pub(crate) mod preset;
#[cfg(test)]
mod tests;
pub(crate) mod tints;
pub(crate) mod yarn_point;
