//! The swept tubes of the reference ([`TubeSet`]): construction from a pattern and
//! [`TubeParams`], exact distance and inside tests, and ray intersection by sphere tracing.

use super::centreline::{Along, Bits, Piece};
use super::dvec::DVec3;
use crate::math::f64::{floor, sqrt};
use crate::weave::arc_length::ArcTable;
use crate::weave::hit::YarnFamily;
use crate::weave::params::WeaveParams;
use crate::weave::pattern::WeavePattern;
use glam::{Vec2, Vec3};

/// Sphere tracing stops when the distance to the tubes is below this fraction of the smaller
/// yarn spacing (the stated tolerance of the reference; a Newton refinement follows).
pub const HIT_TOLERANCE: f64 = 1e-4;

/// Upper bound on sphere-tracing steps per ray; a ray that has not converged by then (it would
/// have to run alongside a tube within a few tolerances for thousands of steps) is a miss.
pub const MAX_TRACE_STEPS: usize = 20_000;

/// Parameters of the tube reference, all lengths in world units.
///
/// UVs: one pattern tile spans `1 / tiles_u` UV units along U and `1 / tiles_v` along V, as in
/// the mapping, so the world size of one UV unit is `Δ_U · W · tiles_u` (and `Δ_V · H · tiles_v`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TubeParams {
    /// Cell size along U, `Δ_U` (distance between neighbouring weft axes), `> 0`.
    pub spacing_u: f32,
    /// Cell size along V, `Δ_V` (distance between neighbouring warp axes), `> 0`.
    pub spacing_v: f32,
    /// Warp radius `R_w`, `0 < R_w ≤ Δ_V / 2`.
    pub radius_warp: f32,
    /// Weft radius `R_f`, `0 < R_f ≤ Δ_U / 2`.
    pub radius_weft: f32,
    /// Pattern tiles per UV unit along U (`nU`), `> 0`.
    pub tiles_u: f32,
    /// Pattern tiles per UV unit along V (`nV`), `> 0`.
    pub tiles_v: f32,
}

impl TubeParams {
    /// Unit cells (`Δ_U = Δ_V = 1`), one tile per UV unit and both radii `radius` (a fraction
    /// of the spacing: `0.5` = touching yarns), the set-up of docs/model.md A.1.
    pub fn unit_cells(radius: f32) -> TubeParams {
        TubeParams {
            spacing_u: 1.0,
            spacing_v: 1.0,
            radius_warp: radius,
            radius_weft: radius,
            tiles_u: 1.0,
            tiles_v: 1.0,
        }
    }

    /// The tubes matching a woven material's geometry on a flat, axis-aligned UV layout whose
    /// one UV unit spans `size_u` × `size_v` world units (`|dP/dU|`, `|dP/dV|`): spacings
    /// `Δ_U = size_u / (nU·W)`, `Δ_V = size_v / (nV·H)`, radii `radius_warp·Δ_V`,
    /// `radius_weft·Δ_U` (docs/model.md §3.1, §3.3). The mesh of that material lies at
    /// `z = params.h0 · (A + max(R_w, R_f))` ([`TubeSet::half_height`]) in tube coordinates.
    pub fn from_weave(params: &WeaveParams, size_u: f32, size_v: f32) -> TubeParams {
        let du = size_u / (params.tiles_u * params.pattern.width() as f32);
        let dv = size_v / (params.tiles_v * params.pattern.height() as f32);
        TubeParams {
            spacing_u: du,
            spacing_v: dv,
            radius_warp: params.radius_warp * dv,
            radius_weft: params.radius_weft * du,
            tiles_u: params.tiles_u,
            tiles_v: params.tiles_v,
        }
    }
}

/// Why a [`TubeSet`] or its triangle mesh could not be built.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum ReferenceError {
    /// A parameter that must be positive and finite is not.
    NotPositive {
        /// Parameter name (a field of [`TubeParams`], or a tessellation argument).
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A radius exceeds half the spacing across its yarn (tubes of one family would overlap;
    /// the reference only looks at the nearest three yarns per family).
    RadiusTooLarge {
        /// Which family.
        family: YarnFamily,
        /// The radius given.
        radius: f32,
        /// Half the spacing across that family's yarns.
        max: f32,
    },
    /// The pattern has no rows or no columns.
    EmptyPattern,
    /// The tessellation would exceed the vertex budget (or `u32` indices).
    TooManyVertices {
        /// Vertices the request needs.
        requested: u64,
        /// The largest count accepted.
        max: u64,
    },
}

impl core::fmt::Display for ReferenceError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ReferenceError::NotPositive { name, value } => {
                write!(
                    f,
                    "tube reference: `{name}` must be positive and finite, got {value}"
                )
            }
            ReferenceError::RadiusTooLarge {
                family,
                radius,
                max,
            } => write!(
                f,
                "tube reference: {family:?} radius {radius} exceeds half the yarn spacing ({max})"
            ),
            ReferenceError::EmptyPattern => write!(f, "tube reference: the pattern is empty"),
            ReferenceError::TooManyVertices { requested, max } => write!(
                f,
                "tube tessellation: {requested} vertices requested, at most {max} allowed"
            ),
        }
    }
}

impl core::error::Error for ReferenceError {}

/// A ray's first hit on the tubes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TubeHit {
    /// Ray parameter of the hit (in units of the direction passed in).
    pub t: f32,
    /// The hit point (world, mid-plane at `z = 0`).
    pub point: Vec3,
    /// Outward unit normal of the tube: from the closest centreline point to the hit.
    pub normal: Vec3,
    /// Unit tangent of the centreline at its closest point (along `+x` for warps, `+y` for
    /// wefts).
    pub tangent: Vec3,
    /// Warp or weft.
    pub family: YarnFamily,
    /// Global yarn index (warp: `floor(y / Δ_V)`, weft: `floor(x / Δ_U)`), not reduced modulo
    /// the tile.
    pub yarn_id: i64,
    /// The hit projected on the mesh plane, in the mapping's UV units.
    pub uv: Vec2,
}

/// Result of one signed-distance query (crate-internal; f64 throughout).
#[derive(Clone, Copy, Debug)]
struct Nearest {
    /// Signed distance to the union of tubes, capped at one spacing.
    value: f64,
    /// The yarn that realises it (absent when the cap was returned).
    yarn: Option<(YarnFamily, i64, f64, Piece)>,
}

/// The union of swept tubes for one pattern (the reference geometry of the `reference` module).
#[derive(Clone, Debug)]
pub struct TubeSet {
    pub(crate) bits: Bits,
    pub(crate) params: TubeParams,
    /// Warp centrelines run along x with spacing `Δ_U`.
    pub(crate) warp: Along,
    /// Weft centrelines run along y with spacing `Δ_V`.
    pub(crate) weft: Along,
    pub(crate) du: f64,
    pub(crate) dv: f64,
    pub(crate) rw: f64,
    pub(crate) rf: f64,
    /// Distance cap of the signed distance (`min(Δ_U, Δ_V)`): every yarn outside the three
    /// nearest per family is at least this far away.
    pub(crate) cap: f64,
    /// Distance at which tracing stops.
    pub(crate) eps: f64,
    /// Half-height of the slab holding every tube: `A + max(R_w, R_f)`.
    pub(crate) half_height: f64,
    /// The pattern and the arc-length tables of the warp and the weft (`A/Δ_U`, `A/Δ_V`):
    /// only for the arc length of a [`super::TubePoint`], which must share the surface
    /// model's origin and quadrature (the geometry above reads `bits` alone).
    pub(crate) pattern: WeavePattern,
    pub(crate) arc: [ArcTable; 2],
}

fn positive(name: &'static str, v: f32) -> Result<f64, ReferenceError> {
    if v.is_finite() && v > 0.0 {
        Ok(v as f64)
    } else {
        Err(ReferenceError::NotPositive {
            name,
            value: v as f64,
        })
    }
}

impl TubeSet {
    /// Tubes for `pattern` (rows = warps along U, columns = wefts along V, 1 = warp over weft).
    pub fn new(pattern: &WeavePattern, params: TubeParams) -> Result<TubeSet, ReferenceError> {
        let (height, width) = (pattern.height(), pattern.width());
        if height == 0 || width == 0 {
            return Err(ReferenceError::EmptyPattern);
        }
        let du = positive("spacing_u", params.spacing_u)?;
        let dv = positive("spacing_v", params.spacing_v)?;
        let rw = positive("radius_warp", params.radius_warp)?;
        let rf = positive("radius_weft", params.radius_weft)?;
        positive("tiles_u", params.tiles_u)?;
        positive("tiles_v", params.tiles_v)?;
        // A tiny slack so that R = Δ/2 given in f32 is accepted.
        if rw > 0.5 * dv * (1.0 + 1e-6) {
            return Err(ReferenceError::RadiusTooLarge {
                family: YarnFamily::Warp,
                radius: params.radius_warp,
                max: 0.5 * params.spacing_v,
            });
        }
        if rf > 0.5 * du * (1.0 + 1e-6) {
            return Err(ReferenceError::RadiusTooLarge {
                family: YarnFamily::Weft,
                radius: params.radius_weft,
                max: 0.5 * params.spacing_u,
            });
        }
        let amplitude = 0.5 * (rw + rf);
        let cap = du.min(dv);
        Ok(TubeSet {
            bits: Bits::from_fn(height, width, |r, c| pattern.get(r as i64, c as i64)),
            params,
            warp: Along {
                spacing: du,
                amplitude,
            },
            weft: Along {
                spacing: dv,
                amplitude,
            },
            du,
            dv,
            rw,
            rf,
            cap,
            eps: HIT_TOLERANCE * cap,
            half_height: amplitude + rw.max(rf),
            pattern: pattern.clone(),
            arc: [ArcTable::new(amplitude / du), ArcTable::new(amplitude / dv)],
        })
    }

    /// The parameters this set was built with.
    pub fn params(&self) -> &TubeParams {
        &self.params
    }

    /// Pattern size `(rows H, columns W)` = (warps, wefts) per tile.
    pub fn pattern_size(&self) -> (usize, usize) {
        (self.bits.height(), self.bits.width())
    }

    /// Centreline amplitude `A = (R_w + R_f)/2` (world, docs/model.md §3.3).
    pub fn amplitude(&self) -> f32 {
        self.warp.amplitude as f32
    }

    /// Half-height `A + max(R_w, R_f)` of the slab `|z| ≤ A + R` that holds every tube.
    pub fn half_height(&self) -> f32 {
        self.half_height as f32
    }

    /// Height `h` and slope `dh/dξ` (world units) of the centreline of yarn `(family, id)` at
    /// `along` (world `x` for warps, `y` for wefts): docs/model.md §3.2–3.3, this module's own
    /// evaluation.
    pub fn centreline(&self, family: YarnFamily, id: i64, along: f64) -> (f64, f64) {
        let al = self.along(family);
        let (h, h1, _) = al.piece_at(&self.bits, family, id, along).eval(along);
        (h, h1)
    }

    /// The mapping's UV of a world point (its projection on the mesh plane).
    pub fn uv_of(&self, p: Vec3) -> Vec2 {
        let (h, w) = (self.bits.height() as f64, self.bits.width() as f64);
        Vec2::new(
            (p.x as f64 / (self.du * w * self.params.tiles_u as f64)) as f32,
            (p.y as f64 / (self.dv * h * self.params.tiles_v as f64)) as f32,
        )
    }

    /// Radius of the tubes of `family`.
    pub fn radius(&self, family: YarnFamily) -> f32 {
        match family {
            YarnFamily::Warp => self.params.radius_warp,
            YarnFamily::Weft => self.params.radius_weft,
        }
    }

    #[inline]
    fn along(&self, family: YarnFamily) -> &Along {
        match family {
            YarnFamily::Warp => &self.warp,
            YarnFamily::Weft => &self.weft,
        }
    }

    /// Signed distance from `p` to the union of tubes (negative inside), exact up to the
    /// closest-point search, capped at `min(Δ_U, Δ_V)` far from every tube.
    pub fn signed_distance(&self, p: Vec3) -> f32 {
        self.nearest(DVec3::from_vec3(p)).value as f32
    }

    /// Whether `p` lies inside (or on) a tube.
    pub fn inside(&self, p: Vec3) -> bool {
        self.nearest(DVec3::from_vec3(p)).value <= 0.0
    }

    /// The nearest tube to `p` among the three nearest warps and wefts.
    fn nearest(&self, p: DVec3) -> Nearest {
        let mut best = self.cap;
        let mut yarn = None;
        // Warps: lateral coordinate y, along x; wefts: lateral x, along y.
        for (family, lat, along, spacing, radius) in [
            (YarnFamily::Warp, p.y, p.x, self.dv, self.rw),
            (YarnFamily::Weft, p.x, p.y, self.du, self.rf),
        ] {
            let k0 = floor(lat / spacing) as i64;
            for k in k0 - 1..=k0 + 1 {
                let dl = lat - (k as f64 + 0.5) * spacing;
                if let Some((d, xi, piece)) =
                    self.yarn_distance(family, k, dl, along, p.z, radius, best)
                {
                    best = d;
                    yarn = Some((family, k, xi, piece));
                }
            }
        }
        Nearest { value: best, yarn }
    }

    /// Signed distance to one tube if it is below `best`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn yarn_distance(
        &self,
        family: YarnFamily,
        id: i64,
        lateral: f64,
        along: f64,
        z: f64,
        radius: f64,
        best: f64,
    ) -> Option<(f64, f64, Piece)> {
        let limit = best + radius;
        if limit <= 0.0 || lateral.abs() >= limit {
            return None;
        }
        let w = sqrt(limit * limit - lateral * lateral);
        let al = self.along(family);
        if z.abs() - al.amplitude >= w {
            return None;
        }
        let (d2, xi, piece) = al.closest(&self.bits, family, id, along, z, w)?;
        let d = sqrt(lateral * lateral + d2) - radius;
        (d < best).then_some((d, xi, piece))
    }

    /// First hit of the ray `origin + t·dir`, `0 ≤ t ≤ tmax`, on the tubes (see the
    /// `reference` module docs); `None` when the ray passes through the gaps.
    pub fn intersect(&self, origin: Vec3, dir: Vec3, tmax: f32) -> Option<TubeHit> {
        self.intersect_range(origin, dir, 0.0, tmax)
    }

    /// First crossing of the tube surface for `tmin ≤ t ≤ tmax`. A ray starting inside a tube
    /// finds where it leaves (the normal still points out of the tube).
    pub fn intersect_range(
        &self,
        origin: Vec3,
        dir: Vec3,
        tmin: f32,
        tmax: f32,
    ) -> Option<TubeHit> {
        let len = DVec3::from_vec3(dir).length();
        if !len.is_finite() || len <= 0.0 || !origin.is_finite() {
            return None;
        }
        let o = DVec3::from_vec3(origin);
        let d = DVec3::from_vec3(dir) * (1.0 / len);
        // Ray parameters in units of the unit direction.
        let (mut t0, mut t1) = (tmin as f64 * len, tmax as f64 * len);
        if t0.is_nan() || t1.is_nan() || t0 > t1 {
            return None;
        }
        // Clip to the slab |z| ≤ half_height (+ tolerance).
        let zmax = self.half_height + 2.0 * self.eps;
        if d.z.abs() < 1e-300 {
            if o.z.abs() > zmax {
                return None;
            }
        } else {
            let ta = (zmax - o.z) / d.z;
            let tb = (-zmax - o.z) / d.z;
            t0 = t0.max(ta.min(tb));
            t1 = t1.min(ta.max(tb));
            if t0 > t1 {
                return None;
            }
        }
        let mut t = t0;
        let start = self.nearest(o + d * t);
        let side = if start.value < 0.0 { -1.0 } else { 1.0 };
        let mut cur = start;
        for _ in 0..MAX_TRACE_STEPS {
            let g = side * cur.value;
            if g < self.eps {
                return self.refine(o, d, t, cur, len, t1);
            }
            t += g;
            if t > t1 {
                return None;
            }
            cur = self.nearest(o + d * t);
        }
        None
    }

    /// Newton steps on the signed distance along the ray, then the hit record.
    fn refine(
        &self,
        o: DVec3,
        d: DVec3,
        mut t: f64,
        mut cur: Nearest,
        len: f64,
        t1: f64,
    ) -> Option<TubeHit> {
        let t_in = t;
        for _ in 0..4 {
            let Some(yarn) = cur.yarn else { break };
            let p = o + d * t;
            let (_, n, _) = self.frame_at(p, yarn);
            let slope = n.dot(d);
            if slope.abs() < 1e-3 || cur.value.abs() < 1e-12 * self.cap {
                break;
            }
            let step = -cur.value / slope;
            // Never move further than the tolerance allows (grazing rays stay put).
            if step.abs() > 50.0 * self.eps {
                break;
            }
            let tn = t + step;
            let next = self.nearest(o + d * tn);
            if next.yarn.is_none() {
                break;
            }
            t = tn;
            cur = next;
        }
        if t > t1 + self.eps {
            t = t_in;
            cur = self.nearest(o + d * t);
        }
        let yarn = cur.yarn?;
        let p = o + d * t;
        let (_, n, tangent) = self.frame_at(p, yarn);
        let point = p.as_vec3();
        Some(TubeHit {
            t: (t / len) as f32,
            point,
            normal: n.as_vec3(),
            tangent: tangent.as_vec3(),
            family: yarn.0,
            yarn_id: yarn.1,
            uv: self.uv_of(point),
        })
    }

    /// Closest centreline point, outward normal and tangent for `p` and its nearest yarn.
    fn frame_at(&self, p: DVec3, yarn: (YarnFamily, i64, f64, Piece)) -> (DVec3, DVec3, DVec3) {
        let (family, id, xi, piece) = yarn;
        let (h, h1, _) = piece.eval(xi);
        let (c, t) = match family {
            YarnFamily::Warp => (
                DVec3::new(xi, (id as f64 + 0.5) * self.dv, h),
                DVec3::new(1.0, 0.0, h1),
            ),
            YarnFamily::Weft => (
                DVec3::new((id as f64 + 0.5) * self.du, xi, h),
                DVec3::new(0.0, 1.0, h1),
            ),
        };
        let t = t.normalize();
        let r = p - c;
        let len = r.length();
        let n = if len > 1e-300 {
            r * (1.0 / len)
        } else {
            // On the axis itself: any direction ⊥ T; take the upward one.
            (DVec3::Z - t * t.z).normalize()
        };
        (c, n, t)
    }
}
