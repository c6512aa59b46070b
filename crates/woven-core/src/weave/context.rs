//! The per-hit context of the geometry stage (stack only): cell sizes, UV axes, radii and each
//! family's cell coordinates as linear functions of the depth along the ray (docs/model.md §3, §7.1).

use super::hit::{MeshPoint, YarnFamily};
use super::params::WeaveParams;
use super::pattern::WeavePattern;
use super::profile::{self, ProfileValue};
use crate::math;
use glam::{Vec2, Vec3};

/// Per-hit, per-family context (stack only): the family's along/lateral cell coordinates as
/// linear functions of the depth `d` along the ray, its scales and its mirrored amplitude.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Fam {
    pub family: YarnFamily,
    /// Cell coordinate along the yarn at `d = 0` and its rate per unit depth.
    pub along0: f64,
    pub g_along: f64,
    /// Lateral cell coordinate at `d = 0` and its rate.
    pub lat0: f64,
    pub g_lat: f64,
    /// World size of one cell along the yarn.
    pub delta_along: f64,
    /// `1 / delta_along` (a multiply instead of a division per yarn-top evaluation).
    pub inv_delta: f64,
    /// `s = (lat − band − ½) · lat_k`.
    pub lat_k: f64,
    /// Radius (world).
    pub r: f64,
    /// Amplitude `A` (world, physical sign).
    pub amp: f64,
    /// Side sign σ (+1 front, −1 back): mirrored height = σ · physical height.
    pub side: f64,
}

/// One family evaluated at a point: mirrored-height quantities for selection and solving.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FamPoint {
    pub band: i64,
    pub along: f64,
    pub s: f64,
    /// Physical centreline height and physical world slope along the yarn.
    pub h: f64,
    pub slope: f64,
    /// The centreline value `Y`, `Y'` they were computed from.
    pub pv: ProfileValue,
}

/// The direction-free part of a per-hit context (see [`WeaveGeometry::context_base`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct CtxBase {
    /// Tangent-plane projections of `dP/dU`, `dP/dV` and their determinant.
    pub pu: Vec2,
    pub pv: Vec2,
    pub det: f32,
    /// Cell sizes `Δ_U`, `Δ_V` (world).
    pub du_cell: f64,
    pub dv_cell: f64,
    /// `1 / Δ_U`, `1 / Δ_V`.
    pub inv_du: f64,
    pub inv_dv: f64,
    /// Tangent-plane UV axes (unit, local frame, z = 0).
    pub e_u: Vec3,
    pub e_v: Vec3,
    /// Radii (world) and amplitude `A`.
    pub r_w: f64,
    pub r_f: f64,
    pub amp: f64,
    /// Lateral scales `s = (lat − band − ½) · k`.
    pub k_w: f64,
    pub k_f: f64,
    /// Physical mesh height `H0` above the mid-plane (world).
    pub h0: f64,
    /// Cells per unit U and V (`nU · W`, `nV · H`).
    pub cells_u: f64,
    pub cells_v: f64,
    /// The grazing guard of the parameters.
    pub grazing_min: f32,
    /// Half the wrap periods of the cell coordinates `(cu, cv)` ([`WRAP_REPEATS`] pattern
    /// repeats per period).
    pub half_period: (f64, f64),
}

/// Pattern repeats per wrap period of the cell coordinates (`2^24`): a UV whose cell coordinate
/// lies beyond half a period from zero is wrapped into `[−period/2, period/2)` ([`wrap_cells`]),
/// so yarn indices stay below `2^39` in magnitude ([`MAX_SIDE`](super::pattern::MAX_SIDE)
/// `= 2^15`) and no index arithmetic can overflow, while every UV an `f32` can still resolve
/// into yarns (`|u · tiles_u| < 2^23`) keeps its global yarn ids unchanged.
pub(crate) const WRAP_REPEATS: f64 = 16_777_216.0;

/// `c` wrapped into `[−half, half)` (the wrap period is `2 half`): `c` itself when it already
/// lies inside (bit for bit), otherwise its exact `f64` remainder ([`wrap_far`]). `c` finite.
#[inline(always)]
pub(crate) fn wrap_cells(c: f64, half: f64) -> f64 {
    if c.abs() < half { c } else { wrap_far(c, half) }
}

/// The far case of [`wrap_cells`]: IEEE `fmod` is exact, and so are the half-period
/// corrections (Sterbenz's lemma), for `half` a power-of-two multiple of an integer.
#[cold]
#[inline(never)]
fn wrap_far(c: f64, half: f64) -> f64 {
    let period = 2.0 * half;
    let r = math::f64::fmod(c, period);
    if r >= half {
        r - period
    } else if r < -half {
        r + period
    } else {
        r
    }
}

/// A solver's centreline value `Y`, `Y'` at its solution, with the yarn (band) it belongs to.
pub(crate) type ProfileHint = Option<(i64, ProfileValue)>;

/// Per-hit context.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ctx {
    pub warp: Fam,
    pub weft: Fam,
    /// Mirrored mesh height `H0' = σ H0`.
    pub h0m: f64,
    /// Tangent-plane UV axes (unit, local frame, z = 0).
    pub e_u: Vec3,
    pub e_v: Vec3,
    /// Clamped normal component of `w`.
    #[allow(dead_code)]
    pub w_n: f32,
    /// Side sign.
    pub side: f32,
    /// `(cu, cv)` at `d = 0`, wrapped into the wrap period ([`wrap_cells`]).
    pub c0: (f64, f64),
    /// `d(cu, cv)/d(depth)`.
    pub g: (f64, f64),
}

impl Fam {
    /// The family's data at depth `d` along the ray, lateral band fixed to `band` (or taken from
    /// the position when `None`).
    #[inline]
    pub(crate) fn at_depth(&self, pattern: &WeavePattern, d: f64, band: Option<i64>) -> FamPoint {
        let along = self.along0 + d * self.g_along;
        let lat = self.lat0 + d * self.g_lat;
        self.at(pattern, along, lat, band)
    }

    /// The family's data at cell coordinates (`along`, `lat`).
    #[inline]
    pub(crate) fn at(
        &self,
        pattern: &WeavePattern,
        along: f64,
        lat: f64,
        band: Option<i64>,
    ) -> FamPoint {
        let band = band.unwrap_or_else(|| profile::floor_i64(lat));
        let pv = profile::centreline(pattern, self.family, band, along);
        self.with_profile(band, along, lat, pv)
    }

    /// [`Self::at`] with the centreline value `pv` at `along` of yarn `band` already known.
    #[inline(always)]
    pub(crate) fn with_profile(
        &self,
        band: i64,
        along: f64,
        lat: f64,
        pv: ProfileValue,
    ) -> FamPoint {
        let s = (lat - band as f64 - 0.5) * self.lat_k;
        FamPoint {
            band,
            along,
            s,
            h: self.amp * pv.y,
            slope: self.amp * pv.dy * self.inv_delta,
            pv,
        }
    }

    /// Band (global yarn index) and lateral phase `s` at lateral coordinate `lat` (no profile).
    #[inline(always)]
    pub(crate) fn band_s(&self, lat: f64) -> (i64, f64) {
        let band = profile::floor_i64(lat);
        (band, (lat - band as f64 - 0.5) * self.lat_k)
    }

    /// Mirrored centreline height at `along` of yarn `band` (used by `Envelope1`/`Exact`).
    #[inline]
    pub(crate) fn height_m(&self, pattern: &WeavePattern, band: i64, along: f64) -> f64 {
        self.side * self.amp * profile::centreline_y(pattern, self.family, band, along)
    }
}

/// `sqrt(1 − s²)` with `s` clamped to `[−1, 1]`.
#[inline(always)]
pub(crate) fn cap(s: f64) -> f64 {
    let s = s.clamp(-1.0, 1.0);
    math::f64::sqrt((1.0 - s * s).max(0.0))
}

impl CtxBase {
    /// The direction-free half of a context: cell sizes, UV axes, radii and lateral scales at
    /// mesh point `p` for the parameters `prm` on `cells_u × cells_v` cells per UV unit; one per
    /// mesh point, shared by every direction evaluated there (the shadow test's light
    /// directions). `None` for degenerate UV axes.
    #[inline(always)]
    pub(crate) fn new(
        prm: &WeaveParams,
        cells_u: f64,
        cells_v: f64,
        p: &MeshPoint,
    ) -> Option<Self> {
        let len_u = p.dpdu.length() as f64;
        let len_v = p.dpdv.length() as f64;
        let du_cell = len_u / cells_u; // Δ_U
        let dv_cell = len_v / cells_v; // Δ_V
        let pu = Vec2::new(p.dpdu.x, p.dpdu.y);
        let pv = Vec2::new(p.dpdv.x, p.dpdv.y);
        let det = pu.perp_dot(pv);
        let cells_ok = du_cell > 0.0 && dv_cell > 0.0 && du_cell.is_finite() && dv_cell.is_finite();
        let axes_ok = det.abs() > 1e-12 * pu.length_squared().max(pv.length_squared());
        if !(cells_ok && axes_ok) {
            return None;
        }
        let e_u = Vec3::new(pu.x, pu.y, 0.0).normalize();
        let e_v = Vec3::new(pv.x, pv.y, 0.0).normalize();
        let r_w = prm.radius_warp as f64 * dv_cell;
        let r_f = prm.radius_weft as f64 * du_cell;
        let amp = 0.5 * (r_w + r_f);
        // L_w = n × e_U, L_f = n × e_V (exact for any slope, §3.4).
        let l_w = Vec3::Z.cross(e_u);
        let l_f = Vec3::Z.cross(e_v);
        let k_w = dv_cell * e_v.dot(l_w) as f64 / r_w;
        let k_f = du_cell * e_u.dot(l_f) as f64 / r_f;
        let h0 = prm.h0 as f64 * (amp + r_w.max(r_f));
        Some(CtxBase {
            pu,
            pv,
            det,
            du_cell,
            dv_cell,
            inv_du: 1.0 / du_cell,
            inv_dv: 1.0 / dv_cell,
            e_u,
            e_v,
            r_w,
            r_f,
            amp,
            k_w,
            k_f,
            h0,
            cells_u,
            cells_v,
            grazing_min: prm.grazing_min,
            half_period: (
                prm.pattern.width() as f64 * (0.5 * WRAP_REPEATS),
                prm.pattern.height() as f64 * (0.5 * WRAP_REPEATS),
            ),
        })
    }
}

impl CtxBase {
    /// `uv` with each coordinate wrapped into the wrap period ([`wrap_cells`]): `uv` itself,
    /// bit for bit, unless a coordinate lies beyond half a period (the shadow test adds its
    /// offsets to this UV, so a far UV is offset at the precision of its wrapped copy).
    #[inline(always)]
    pub(crate) fn wrapped_uv(&self, uv: Vec2) -> Vec2 {
        let (cu, cv) = (uv.x as f64 * self.cells_u, uv.y as f64 * self.cells_v);
        if cu.abs() < self.half_period.0 && cv.abs() < self.half_period.1 {
            return uv;
        }
        Vec2::new(
            (wrap_cells(cu, self.half_period.0) / self.cells_u) as f32,
            (wrap_cells(cv, self.half_period.1) / self.cells_v) as f32,
        )
    }
}

impl Ctx {
    /// The per-direction half: `w` (finite, from the surface towards the ray origin) seen from
    /// side `side` (±1, from `w · n_g`) at UV `uv` (finite), on the mesh point's `b`.
    #[inline(always)]
    pub(crate) fn with_base(b: &CtxBase, uv: Vec2, w: Vec3, side: f32) -> Ctx {
        let w_n = (side * w.z).max(b.grazing_min);
        // World offset per unit depth (docs/model.md §7.1; paper Eq. 5): −(w_t, w_b)/w_n; UV through the inverse Jacobian.
        let off = Vec2::new(-w.x / w_n, -w.y / w_n);
        let (pu, pv) = (b.pu, b.pv);
        let du = (off.x * pv.y - off.y * pv.x) / b.det;
        let dv = (pu.x * off.y - pu.y * off.x) / b.det;
        let g = (du as f64 * b.cells_u, dv as f64 * b.cells_v);
        let c0 = (
            wrap_cells(uv.x as f64 * b.cells_u, b.half_period.0),
            wrap_cells(uv.y as f64 * b.cells_v, b.half_period.1),
        );
        let sd = side as f64;
        let warp = Fam {
            family: YarnFamily::Warp,
            along0: c0.0,
            g_along: g.0,
            lat0: c0.1,
            g_lat: g.1,
            delta_along: b.du_cell,
            inv_delta: b.inv_du,
            lat_k: b.k_w,
            r: b.r_w,
            amp: b.amp,
            side: sd,
        };
        let weft = Fam {
            family: YarnFamily::Weft,
            along0: c0.1,
            g_along: g.1,
            lat0: c0.0,
            g_lat: g.0,
            delta_along: b.dv_cell,
            inv_delta: b.inv_dv,
            lat_k: b.k_f,
            r: b.r_f,
            amp: b.amp,
            side: sd,
        };
        Ctx {
            warp,
            weft,
            h0m: sd * b.h0,
            e_u: b.e_u,
            e_v: b.e_v,
            w_n,
            side,
            c0,
            g,
        }
    }
}
