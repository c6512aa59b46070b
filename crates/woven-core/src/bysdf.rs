//! The four-lobe BYSDF of a yarn point (paper §5.1, Eq. 2, §6.1; docs/model.md §5).
//!
//! Directions follow [`crate::frame`] / [`crate::bsdf`]: unit vectors pointing away from the
//! surface, `wo` towards the camera, `wi` towards the light, `eval = f · |cos θ_i|`.
//!
//! * The lobes ([`lobe`]) live in the **fibre frame** (x across the fibre, y along it, z the fibre
//!   normal, docs/model.md §4.4); [`YarnBsdf`] takes directions in the **mesh's local shading frame**
//!   and holds the fibre frame expressed there, plus the geometric normal `n_g`.
//! * Which lobes apply where (docs/model.md §5.7, refined here \[PROP\]): the **body** pair is split by
//!   the geometric normal `n_g` — `(wo·n_g)(wi·n_g) > 0` → `f_x^B`, else `f_y^B` — and both are
//!   functions of `|cos|` against the fibre normal over the whole geometric hemisphere, sampled
//!   cosine-weighted about the fibre normal and point-mirrored (`wi → −wi`) onto the wanted side
//!   of `n_g`. Since `∫_{w·g>0} h(|w·n|) dω = ∫_{w·n>0} h(w·n) dω` for any unit `g`, `n`, a
//!   tilted fibre normal loses no body energy (a rule that also required the fibre-frame
//!   hemisphere test to pass would lose 1 − (1 + cos tilt)/2 of each body lobe and all of a
//!   point whose fibre normal faces away from the viewer: white albedo 0.36 on a flat plain
//!   weave seen at 53°, `woven/tests/white_furnace.rs`). The **specular** pair follows its microfacet geometry
//!   in the fibre frame: `f_x^S` for `wi` above the fibre plane, `f_y^S` below it. Every lobe is
//!   two-sided: the frame is oriented so that `wo` is above the fibre plane.
//! * Forward lobes carry the double-layer attenuations `τ_S`, `τ_B` (paper §5.2, Eq. 4; computed
//!   by [`crate::weave::layer`]); body lobes carry the AO factor `S = S_p S_f` (docs/model.md §4.4).
//! * Combination ([`CombineMode`], docs/model.md §5.8): `Normalized` (default) is energy-safe for every
//!   parameter in range. The spec's argument (`F + (1 − F)² ≤ 1` per microfacet) only holds when
//!   `f_x^S` and `f_y^S` share a roughness; here `f_y^S` is scaled by the reciprocal factor
//!   `c(wo, wi) = min(1, q(wo), q(wi))`, `q(w) = (1 − k̂_x Ê_x(w)) / (k̂_y Ê_y(w))`, where `Ê_x`,
//!   `Ê_y` are upper bounds of the two lobes' colourless directional albedos read from small
//!   tables built with the material ([`EnergyTable`]) and `k̂` the largest colour channel. Then
//!   `∫ f_x^S + c f_y^S ≤ k̂_x Ê_x(wo) + q(wo) k̂_y Ê_y(wo) ≤ 1`, the body pair is ≤ 1 on its own,
//!   and `β`, `m_r` only mix: the total albedo is ≤ 1 (the furnace tests check it).
//! * Specular compensation (`Normalized` only) \[PROP\]: single-scattering GGX loses energy
//!   (`f_y^S` at the code's `α_y = 0.9` returns 0.33 of 1 at the white-furnace test's points: its
//!   VNDF reflections that leave below the microsurface). A fifth, body-like lobe on the far
//!   side of `n_g`, `β τ_S k_Sy g(wo) g(wi) / π` with `g(w) = (1 − ê_p(|w_z|)) / sqrt(1 − ê_avg)`,
//!   returns it: `ê_p ≥ Ê_x + Ê_y` (an upper bound of the white pair's albedo, piecewise
//!   linear in `cos θ`, [`EnergyTable::compensation`]) and `ê_avg = ∫ ê_p 2μ dμ` exactly, so its
//!   albedo is `k_Sy τ_S (1 − ê_p(wo)) ≤ 1 − E_pair(wo)` and the specular share stays ≤ 1.
//!   Reciprocal. White yarn: pair 0.95, total 0.976 at those points (`woven/tests/white_furnace.rs`).
//! * Sampling (paper §6.1, docs/model.md §5.9): one lobe chosen with probabilities that depend on `wo`
//!   only (from `β`, `m_r`, the colours, `F(wo_z)`, `τ`, `S`, the compensation's albedo), GGX
//!   visible normals for the specular lobes, cosine for the body lobes and the compensation;
//!   `pdf` is the mixture `Σ p_k pdf_k`, and `eval`, `pdf`, `sample` share the same `p_k`.
//! * Cost: everything that depends on `wo` only (frame orientation, `wo` in the fibre frame,
//!   weights, `p_k` with `F(wo_z)`, `q(wo)`, `g(wo)`, and `G1(wo)` of both GGX lobes) is a
//!   [`ViewTerms`], built once per path vertex ([`YarnBsdf::view_terms`]); the `*_with`
//!   methods then do only the `wi`-dependent work, `eval_pdf_with` shares the half vector and
//!   `D(h)` between value and density, and a lobe of zero weight is skipped.

pub(crate) mod energy;
pub(crate) mod family;
pub(crate) mod fresnel;
pub(crate) mod ggx;
pub(crate) mod lobe;
pub(crate) mod multiple_scattering;
pub(crate) mod params;
#[cfg(test)]
mod tests;
pub(crate) mod yarn;
