//! Explicit swept tubes: an independent geometric reference for pattern mapping and parallax
//! (docs/model.md §10.2 "Fig. 4", Appendix A.1; paper §4.1, Fig. 4).
//!
//! The reference geometry is the union of tubes of radius `R_w` (warps) and `R_f` (wefts) swept
//! along the model's own 3-D centrelines, in *cell space scaled to world*, with `z` up along the
//! mesh normal and the yarn mid-plane at `z = 0` (a mesh at height `H0` is the plane `z = H0`):
//!
//! ```text
//! warp i:  (ξ, (i + ½) Δ_V, A · Y_w,i(ξ / Δ_U))        weft j:  ((j + ½) Δ_U, η, A · Y_f,j(η / Δ_V))
//! ```
//!
//! with the C1 cosine rule `Y` of docs/model.md §3.2, the sequences of §3.3 (warp `i` reads row `i`,
//! weft `j` reads column `j` complemented) and `A = (R_w + R_f)/2`. The centrelines are evaluated
//! by this module's own code straight from the pattern bits (not by `weave::profile`; a test
//! checks that the two agree). **Shared centrelines are intended: the tubes validate the surface
//! approximation (pattern mapping, yarn-top models, parallax), not the centreline shape.** Nothing
//! here uses the mapping or the yarn-top models that it is meant to judge.
//!
//! Intersection ([`TubeSet::intersect`]) is sphere tracing of the exact distance to the union:
//! the distance to one centreline is found per cell piece (plateaus in closed form, cosine pieces
//! by sampling plus safeguarded Newton), only over the three nearest warps and wefts (any other
//! yarn is at least one spacing away). Tracing stops when the distance falls below
//! [`HIT_TOLERANCE`] `· min(Δ_U, Δ_V)`; a few Newton steps on the signed distance along the ray
//! then put the hit on the surface (to ~1e-9 spacing for rays not grazing it). A ray that never
//! comes that close is a miss through a gap. No allocation per ray.
//!
//! [`TubeSet::tessellate`] turns the tubes into a triangle mesh (rings of vertices around the
//! centreline, capped ends) for the renderer's explicit-yarn mode and the CLI's OBJ export.
//! [`shading`] is that mode's BSDF: entry and exit vertices on the tubes, the BYSDF lobes at
//! each and Beer–Lambert attenuation inside (docs/model.md §5.11). [`TubeSet::tube_point`] gives
//! a tube point's yarn coordinates (exact angle around the centreline, arc length along it),
//! from which the faithful reference reads the surface model's own ply and fibre detail.

mod centreline;
mod dvec;
pub mod shading;
mod tessellate;
#[cfg(test)]
mod tests;
mod tube_point;
mod tubes;

pub use tessellate::TubeMesh;
pub use tube_point::TubePoint;
pub use tubes::{HIT_TOLERANCE, MAX_TRACE_STEPS, ReferenceError, TubeHit, TubeParams, TubeSet};
