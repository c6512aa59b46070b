//! What goes into the pattern mapping for one hit ([`MeshPoint`]) and what comes out: a yarn point
//! or a gap.
//!
//! All vectors are in the **local shading frame of the mesh hit** (`x = t`, `y = b`, `z = n`,
//! see [`crate::frame`]); all lengths are world units.

use crate::math;
use glam::{Vec2, Vec3};

/// Which family of yarns a point belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum YarnFamily {
    /// Warp yarns: pattern row `i`, running along U.
    Warp,
    /// Weft yarns: pattern column `j`, running along V.
    Weft,
}

/// A point on an implicit yarn (docs/model.md §3.8).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct YarnHit {
    /// Warp or weft.
    pub family: YarnFamily,
    /// Global yarn index (warp: `floor(cv)`, weft: `floor(cu)`), not reduced modulo the tile.
    pub yarn_id: i64,
    /// Cell in the pattern tile: `(row i, column j)`.
    pub cell: (u32, u32),
    /// The (parallax-corrected) UV at which this yarn was mapped.
    pub uv: Vec2,
    /// Lateral phase in `[-1, 1]`, 0 on the yarn axis (paper §4.1).
    pub s: f32,
    /// Cross-section angle `ψ` (docs/model.md §3.5): `asin(s)` on the front, `π − asin(s)` on the back.
    pub psi: f32,
    /// Arc length along the curved yarn centreline (world units, `f64`, docs/model.md §3.6).
    pub l: f64,
    /// Height of the centreline above the yarn mid-plane (world units, along `n`).
    pub centre_height: f32,
    /// Depth of the hit below the mesh along `n` (`H0 − top`; negative above the mesh), used by
    /// the shadow test. On the back side (`w · n_g < 0`) heights are mirrored (docs/model.md §7.5), so
    /// this is the depth measured from the mesh into the cloth, away from the viewer.
    pub depth: f32,
    /// Yarn tangent `T` (local frame).
    pub tangent: Vec3,
    /// Reference normal `N_ref` (mesh normal with its `T` component removed).
    pub ref_normal: Vec3,
    /// Lateral axis `L = N_ref × T`.
    pub lateral: Vec3,
    /// Cylinder normal `N = s L ± sqrt(1 − s²) N_ref`.
    pub normal: Vec3,
    /// Radius of this yarn (world units).
    pub radius: f32,
    /// Whether the other family is present at this UV (for the double layer, docs/model.md §6).
    pub other_present: bool,
    /// The other family's lateral phase at this UV (meaningful when `other_present`).
    pub s_other: f32,
    /// The other family's radius (world units).
    pub radius_other: f32,
}

/// The frame of a yarn at one point of its centreline and the cylinder normal at one angle
/// around it, in the local frame of a mesh whose normal is `z` (docs/model.md §3.5): one
/// construction shared by the pattern mapping and the explicit tubes' fibre detail, so that
/// the same `(direction along, slope, s, side)` gives the same bits in both.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct YarnAxes {
    /// Yarn tangent `T = normalize(e + slope·z)`.
    pub tangent: Vec3,
    /// Reference normal `N_ref` (`z` with its `T` component removed).
    pub ref_normal: Vec3,
    /// Lateral axis `L = N_ref × T`.
    pub lateral: Vec3,
}

impl YarnAxes {
    /// The axes of a yarn running along the unit horizontal direction `e_along` with world
    /// slope `slope` (`dh/dξ`).
    #[inline(always)]
    pub(crate) fn new(e_along: Vec3, slope: f32) -> YarnAxes {
        let n = Vec3::Z;
        let tangent = (e_along + n * slope).normalize();
        let ref_normal = (n - tangent * n.dot(tangent)).normalize();
        let lateral = ref_normal.cross(tangent);
        YarnAxes {
            tangent,
            ref_normal,
            lateral,
        }
    }

    /// Cross-section angle `ψ` and cylinder normal `N` at lateral phase `s ∈ [−1, 1]`: on the
    /// front (`front`, the half facing `+N_ref`) `ψ = asin(s)`, `N = s L + sqrt(1 − s²) N_ref`;
    /// on the back `ψ = π − asin(s)`, `N = s L − sqrt(1 − s²) N_ref`.
    #[inline(always)]
    pub(crate) fn cross_section(&self, s: f32, front: bool) -> (f32, Vec3) {
        let c = math::safe_sqrt(1.0 - s * s);
        if front {
            (math::asin(s), self.lateral * s + self.ref_normal * c)
        } else {
            (
                math::PI - math::asin(s),
                self.lateral * s - self.ref_normal * c,
            )
        }
    }
}

/// The outcome of mapping a point: a yarn, or a gap through which the ray continues unchanged.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum PatternResult {
    /// The point lies on a yarn.
    Yarn(YarnHit),
    /// No yarn covers the point: delta transmission, weight 1.
    Gap,
}

/// The mesh hit handed to the pattern mapping. All vectors are in the local shading frame
/// (`z` = shading normal); `dpdu`/`dpdv` may be interpolated per-vertex derivatives, need not be
/// unit, orthogonal or tangent (their tangent-plane projections are used).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshPoint {
    /// Texture coordinates of the hit.
    pub uv: Vec2,
    /// `dP/dU` (world length per unit U), local frame.
    pub dpdu: Vec3,
    /// `dP/dV`, local frame.
    pub dpdv: Vec3,
    /// Geometric normal, local frame (decides front/back side, docs/model.md §7.5).
    pub ng: Vec3,
}

impl MeshPoint {
    /// A hit on a flat, axis-aligned UV layout: `dP/dU = size_u·x`, `dP/dV = size_v·y`,
    /// `n_g = z`.
    pub fn flat(uv: Vec2, size_u: f32, size_v: f32) -> Self {
        MeshPoint {
            uv,
            dpdu: Vec3::X * size_u,
            dpdv: Vec3::Y * size_v,
            ng: Vec3::Z,
        }
    }
}
