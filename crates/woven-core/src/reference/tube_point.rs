//! A point on a tube in its yarn's own coordinates ([`TubePoint`]): the angle around the
//! centreline and the arc length along it, the two numbers that index the ply and fibre
//! textures (docs/model.md §4.4), recomputed exactly from the point and the centreline.
//!
//! **How a tube hit gets `ψ` and `l`.** Not from per-vertex attributes interpolated over the
//! triangles, but from the hit point itself: the closest point of the yarn's centreline
//! (`Along::closest`, the f64 safeguarded-Newton search of the tube distance, agreeing with a
//! brute force to ~1e-6 spacing and converging to ~1e-13) gives the centreline parameter `ξ`;
//! the direction from that centreline point to the hit gives the lateral phase `s = N·L` and
//! the half (front: `N·N_ref ≥ 0`), hence `ψ` by the surface model's own convention
//! ([`YarnAxes::cross_section`]); `l` is the arc length from the surface model's origin,
//! `ArcTable::length` (within 1e-9 cells of the exact integral, `weave/tests/centreline.rs`) at
//! `ξ/Δ`. So `ψ` and `l` are exact for the point the ray met; what is not exact is the point
//! itself — a tessellated tube's wall lies inside the true tube by at most the ring's sagitta
//! `R (1 − cos(π/n))` (1.9 % of `R` at 16 vertices per ring), which moves `ψ` by nothing (the
//! projection is radial) and `l` by nothing along a straight piece. Interpolated attributes
//! would instead carry a chord error in `ψ` (up to `π/n`, wrapping at the ring's seam) and
//! need the arc length stored per vertex.
//!
//! **The same coordinates as the surface model.** Yarn ids are the global indices of the tubes
//! (warp `floor(y/Δ_V)`, weft `floor(x/Δ_U)`), which are the surface model's bands when the
//! tube origin is the UV origin; `ξ/Δ` is the surface model's cell coordinate along the yarn;
//! the yarn axes come from [`YarnAxes::new`] with the centreline slope, as in the mapping. A
//! [`TubePoint`] therefore turns into the same `YarnHit` fields the surface model's mapping
//! fills at the same `(family, id, s, l)`, and the fibre lookup is the surface model's
//! (`reference/tests/tube_point.rs` checks both, bit for bit).

use super::tubes::TubeSet;
use crate::math::f64::{floor, sqrt};
use crate::weave::hit::{YarnAxes, YarnFamily, YarnHit};
use crate::weave::pattern::reduce;
use glam::{Vec2, Vec3};

/// A point on (or near) a tube in its yarn's coordinates; from [`TubeSet::tube_point`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct TubePoint {
    /// Warp or weft.
    pub family: YarnFamily,
    /// Global yarn index (warp: `floor(y / Δ_V)`, weft: `floor(x / Δ_U)`).
    pub yarn_id: i64,
    /// Centreline parameter `ξ` of the closest centreline point (world, along the yarn: `x`
    /// for warps, `y` for wefts).
    pub along: f64,
    /// Lateral phase `s = N·L ∈ [−1, 1]` of the direction `N` from the centreline to the point.
    pub s: f32,
    /// Whether the point lies on the front half (`N·N_ref ≥ 0`, facing `+z`).
    pub front: bool,
    /// Cross-section angle `ψ` (the surface model's convention, `YarnHit::psi`).
    pub psi: f32,
    /// Arc length along the centreline from the surface model's origin (world units).
    pub l: f64,
    /// Centreline slope `dh/dξ` at `ξ`.
    pub slope: f32,
    /// Centreline height `h(ξ)` (world, mid-plane at 0).
    pub centre_height: f32,
    /// Distance of the point from the centreline (world; the radius on a true tube, slightly
    /// less on a tessellated wall).
    pub distance: f32,
    /// The point's UV (its projection on the mesh plane, [`TubeSet::uv_of`]).
    pub uv: Vec2,
    /// The yarn's radius and the other family's.
    radius: f32,
    radius_other: f32,
}

/// How far beyond the radius a point may lie and still get coordinates (relative).
const SLACK: f64 = 1.02;

impl TubeSet {
    /// The coordinates of `p` (tube coordinates) on the nearest tube of `family`: the yarn
    /// whose band holds `p`, its closest centreline point. `None` when `p` is farther than
    /// `1.02 R` from that centreline, or not finite.
    pub fn tube_point(&self, family: YarnFamily, p: Vec3) -> Option<TubePoint> {
        if !p.is_finite() {
            return None;
        }
        let (px, py, pz) = (p.x as f64, p.y as f64, p.z as f64);
        let (lat, pa, lat_spacing, radius, radius_other, al) = match family {
            YarnFamily::Warp => (py, px, self.dv, self.rw, self.rf, &self.warp),
            YarnFamily::Weft => (px, py, self.du, self.rf, self.rw, &self.weft),
        };
        let id = floor(lat / lat_spacing) as i64;
        let dl = lat - (id as f64 + 0.5) * lat_spacing;
        // A point of the tube (or of its tessellation, which lies inside it) is within R of
        // the centreline, so its closest centreline point is within `sqrt(R² − dl²)` in the
        // yarn's plane; the slack covers the f32 rounding of a hit point.
        let reach = SLACK * radius;
        if dl.abs() >= reach {
            return None;
        }
        let w = sqrt(reach * reach - dl * dl);
        let (d2, xi, piece) = al.closest_fast(&self.bits, family, id, pa, pz, w)?;
        let (h, h1, _) = piece.eval(xi);
        let dist = sqrt(d2 + dl * dl);
        if dist <= 1e-300 {
            return None;
        }
        // Unit direction from the centreline point, split on the yarn axes: the lateral axis
        // is +y for warps and −x for wefts (`YarnAxes::new` with e = x, y), the in-plane part
        // (ξ − along, z − h) ⊥ the tangent (1, h') faces N_ref ∝ (−h', 1) on the front.
        let (s, up) = match family {
            YarnFamily::Warp => (dl / dist, -h1 * (pa - xi) + (pz - h)),
            YarnFamily::Weft => (-dl / dist, -h1 * (pa - xi) + (pz - h)),
        };
        let s = s.clamp(-1.0, 1.0) as f32;
        let front = up >= 0.0;
        let e_along = match family {
            YarnFamily::Warp => Vec3::X,
            YarnFamily::Weft => Vec3::Y,
        };
        let axes = YarnAxes::new(e_along, h1 as f32);
        let (psi, _) = axes.cross_section(s, front);
        let table = &self.arc[match family {
            YarnFamily::Warp => 0,
            YarnFamily::Weft => 1,
        }];
        let l = table.length(&self.pattern, family, id, xi / al.spacing) * al.spacing;
        Some(TubePoint {
            family,
            yarn_id: id,
            along: xi,
            s,
            front,
            psi,
            l,
            slope: h1 as f32,
            centre_height: h as f32,
            distance: dist as f32,
            uv: self.uv_of(p),
            radius: radius as f32,
            radius_other: radius_other as f32,
        })
    }
}

impl TubePoint {
    /// The yarn hit the fibre lookup reads, filled as the surface model's mapping fills it
    /// (yarn axes and cylinder normal by [`YarnAxes`] from the same slope and `s`). The
    /// fields only the surface model's later stages use are set to what a tube has: `depth`
    /// 0 (the shadow test does not run on tubes), no other family at this point (the
    /// double layer is real geometry here).
    pub(crate) fn yarn_hit(&self, tubes: &TubeSet) -> YarnHit {
        let e_along = match self.family {
            YarnFamily::Warp => Vec3::X,
            YarnFamily::Weft => Vec3::Y,
        };
        let axes = YarnAxes::new(e_along, self.slope);
        let (psi, normal) = axes.cross_section(self.s, self.front);
        let (h, w) = tubes.pattern_size();
        let al = match self.family {
            YarnFamily::Warp => &tubes.warp,
            YarnFamily::Weft => &tubes.weft,
        };
        let k = floor(self.along / al.spacing) as i64;
        let cell = match self.family {
            YarnFamily::Warp => (reduce(self.yarn_id, h) as u32, reduce(k, w) as u32),
            YarnFamily::Weft => (reduce(k, h) as u32, reduce(self.yarn_id, w) as u32),
        };
        YarnHit {
            family: self.family,
            yarn_id: self.yarn_id,
            cell,
            uv: self.uv,
            s: self.s,
            psi,
            l: self.l,
            centre_height: self.centre_height,
            depth: 0.0,
            tangent: axes.tangent,
            ref_normal: axes.ref_normal,
            lateral: axes.lateral,
            normal,
            radius: self.radius,
            other_present: false,
            s_other: 0.0,
            radius_other: self.radius_other,
        }
    }
}
