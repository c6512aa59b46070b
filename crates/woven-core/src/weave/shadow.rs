//! Inter-yarn shadowing (docs/model.md §8; paper §5.3, §6.3): the four-step test, reusing the
//! parallax machinery.
//!
//! 1. the camera-side yarn hit (parallax + mapping with `w = wo`) gives the depth `r` of the
//!    visible yarn point below the mesh;
//! 2. `P_Y = P_mesh − wo·r/wo_n` ([`shadow_origin`]);
//! 3. from `P_Y` towards the light back to the mesh: on a locally flat mesh
//!    `P' = P_Y + wi·r/wi_n` ([`ShadowQuery`]); on curved meshes the renderer traces that ray to
//!    the fabric mesh itself ([`ShadowRay`]) and asks [`visible_from`] at the mesh point it met;
//! 4. parallax + mapping at `P'` with `w = wi` gives the depth `r'` of the first yarn on the light
//!    path: occluded iff `r' < r − ε_sh`; a gap means lit. Lights behind the cloth (on the other
//!    side from `wo`) are skipped (reported visible): transmission is governed by `τ`.
//!
//! Step 4 is answered as a threshold query without solving for `r'`: each family's walk
//! (`weave::walk`) runs only down to `t = r − ε_sh` and samples the gap function `g` at the piece
//! ends, middles and at `t` itself; `r' < t` iff some sample has `g ≤ 0` (against a dense march
//! of `g`: 99.2–99.8 % agreement, the shadow tests of `weave::tests`). Conservative bounds skip
//! work without changing an answer: a threshold above every possible yarn top
//! (`t < H0' − (A + R)`, where both walks would be empty) is lit at once, before the
//! per-direction context is built (decided once per point by [`ShadowQuery::new`]); a family
//! whose walk stays in one or two bands with the ray above `A + ρ_max` at `t` is not walked;
//! inside the walk a piece where the ray is above `A + ρ_max` is passed before its over/under
//! window is read, and a sample where the ray is above `max(σY)·A + ρ(s)` is known to have
//! `g > 0` and is not evaluated (unit tests check them against the walk that evaluates every
//! sample: no disagreement). Several lights at one vertex: one [`ShadowQuery`], then
//! [`ShadowQuery::visible`] per light.

use super::context::{Ctx, CtxBase, Fam};
use super::hit::{MeshPoint, YarnHit};
use super::mapping::WeaveGeometry;
use super::parallax::Parallax;
use super::params::WeaveParams;
use super::profile;
use super::walk::{Visit, above_by, point_above, rho_max, walk};
use super::window::Window;
use super::yarn_top::Tops;
use glam::{Vec2, Vec3};

/// The light-independent part of the flat-mesh shadow test at one vertex (docs/model.md §8):
/// steps 1–2 and everything of steps 3–4 that does not depend on the light, built once from the
/// mesh point, `wo` and the camera-side yarn point, then evaluated per light direction. Plain
/// data (`Copy`), no allocation.
#[derive(Clone, Copy, Debug)]
pub struct ShadowQuery {
    base: CtxBase,
    uv: Vec2,
    ng: Vec3,
    /// Side of `wo` (+1 front, −1 back).
    side: f32,
    /// `(P_Y − P_mesh)` in the tangent plane (world units, local frame).
    cam: Vec2,
    /// Depth `r` of the camera-side point below the mesh.
    r: f32,
    /// `r − ε_sh`.
    thr: f32,
    /// The threshold lies above every possible yarn top ([`above_every_top`]): every light
    /// direction is lit, decided once per point.
    all_lit: bool,
}

/// Where a renderer traces the shadow test's light ray on a curved mesh (docs/model.md §8 steps
/// 2–3; paper §6.3): from the yarn point `P_Y` below (or above) the mesh hit to the fabric mesh
/// itself. At the mesh point the ray meets, the test's step 4 is
/// `WovenMaterial::shadow_from`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowRay {
    /// The ray's origin relative to the mesh hit, `P_Y − P_mesh`, in the hit's local shading
    /// frame.
    pub offset: Vec3,
    /// Whether the ray runs towards the light (`+wi`): `P_Y` lies below the mesh, so the ray
    /// crosses it on the way to the light. Otherwise `P_Y` lies above the mesh and the ray runs
    /// against the light (`−wi`), towards the mesh behind it.
    pub towards_light: bool,
    /// How far to trace (world units): a ray that meets no fabric mesh within this distance
    /// has left the cloth's layer (a fold, an edge), where the flat test stands in.
    pub reach: f32,
}

/// Side sign of `w` (+1 front, −1 back) at `p`.
#[inline]
fn side_of(p: &MeshPoint, w: Vec3) -> f32 {
    if w.dot(p.ng) < 0.0 { -1.0 } else { 1.0 }
}

/// `ε_sh` in world units for a hit (`shadow_eps · min(R, R_other)`).
#[inline]
pub(crate) fn shadow_tolerance(prm: &WeaveParams, hit: &YarnHit) -> f32 {
    prm.shadow_eps * hit.radius.min(hit.radius_other)
}

/// Step 2: the offset `P_Y − P_mesh = −wo·(r/wo_n)` in the local frame, `r = hit.depth`
/// (mirrored on the back side, so the offset always goes into the cloth).
pub(crate) fn shadow_origin(g: &WeaveGeometry, p: &MeshPoint, wo: Vec3, hit: &YarnHit) -> Vec3 {
    let side = side_of(p, wo);
    let wo_n = (side * wo.z).max(g.params.grazing_min);
    -wo * (hit.depth / wo_n)
}

/// The curved-mesh shadow ray for the light direction `wi` at the yarn point `hit` found at `p`
/// along `wo` (local frame, unit), or `None` when the light is behind the cloth (lit without
/// tracing).
pub(crate) fn shadow_ray(
    g: &WeaveGeometry,
    p: &MeshPoint,
    wo: Vec3,
    hit: &YarnHit,
    wi: Vec3,
) -> Option<ShadowRay> {
    if wi.dot(p.ng) * wo.dot(p.ng) <= 0.0 {
        return None;
    }
    Some(ShadowRay {
        offset: shadow_origin(g, p, wo, hit),
        towards_light: hit.depth >= 0.0,
        reach: 4.0 * (hit.depth.abs() + hit.radius + hit.radius_other) / wi.z.abs().max(0.05),
    })
}

/// Steps 3–4 on a locally flat mesh: whether the light in direction `wi` (local frame, unit)
/// reaches the camera-side yarn point `hit` found at `p` along `wo`. O(1), no allocation; for
/// several lights at one vertex, one [`ShadowQuery`] does the camera-side and per-mesh-point
/// work once (same results).
pub(crate) fn visible(g: &WeaveGeometry, p: &MeshPoint, wo: Vec3, hit: &YarnHit, wi: Vec3) -> bool {
    match ShadowQuery::new(g, p, wo, hit) {
        Some(q) => q.visible(g, wi),
        None => true,
    }
}

/// Step 4 at a second mesh point `p2` supplied by the renderer (where the ray from `P_Y`
/// towards the light meets the fabric mesh; `wi` in `p2`'s local frame): lit unless the first
/// yarn on the light path lies above the camera-side point by more than `ε_sh`.
pub(crate) fn visible_from(g: &WeaveGeometry, p2: &MeshPoint, wi: Vec3, hit: &YarnHit) -> bool {
    let thr = hit.depth - shadow_tolerance(&g.params, hit);
    match g.context(p2, wi) {
        Some(ctx) => !first_yarn_above(&g.parallax(), &ctx, thr),
        None => true,
    }
}

/// Whether depth `thr` lies above the top of every possible yarn (docs/model.md §7.2: a yarn
/// top is at most `A + R` above the mid-plane), i.e. above the start `H0' − (A + R)(1 + 10⁻⁵)`
/// of both families' walks: then no yarn can occlude, whatever the light direction, and the
/// threshold query would walk no piece (the same answer without building the per-direction
/// context). The walk's own start, to the bit.
#[inline(always)]
fn above_every_top(base: &CtxBase, side: f32, thr: f32) -> bool {
    let h0m = side as f64 * base.h0;
    let t = thr as f64;
    let start = |r: f64| h0m - (base.amp + r) * (1.0 + 1e-5);
    start(base.r_w) > t && start(base.r_f) > t
}

impl ShadowQuery {
    /// Steps 1–2 for the camera-side yarn point `hit` found at `p` along `wo`, plus the
    /// light-independent part of steps 3–4: the offset `P_Y − P_mesh`, the tangent-plane
    /// Jacobian, cell sizes and radii at `p`, the threshold depth `r − ε_sh`. `None` for
    /// degenerate input (then every light is lit).
    pub(crate) fn new(g: &WeaveGeometry, p: &MeshPoint, wo: Vec3, hit: &YarnHit) -> Option<Self> {
        if !(p.uv.is_finite() && wo.is_finite()) {
            return None;
        }
        let base = g.context_base(p)?;
        let side = side_of(p, wo);
        let wo_n = (side * wo.z).max(g.params.grazing_min);
        let r = hit.depth;
        let thr = hit.depth - shadow_tolerance(&g.params, hit);
        Some(ShadowQuery {
            all_lit: above_every_top(&base, side, thr),
            uv: base.wrapped_uv(p.uv),
            base,
            ng: p.ng,
            side,
            cam: Vec2::new(-wo.x * r / wo_n, -wo.y * r / wo_n),
            r,
            thr,
        })
    }

    /// Steps 3–4 for one light direction `wi` (local frame, unit) on the geometry `g` the query
    /// was built with.
    pub(crate) fn visible(&self, g: &WeaveGeometry, wi: Vec3) -> bool {
        let q = self;
        let side = q.side;
        if q.all_lit || side * wi.dot(q.ng) <= 0.0 || !wi.is_finite() {
            return true;
        }
        let gm = g.params.grazing_min;
        let wi_n = (side * wi.z).max(gm);
        let r = q.r;
        // Lateral world offset from the mesh hit to P' on the mesh plane.
        let dx = q.cam.x + wi.x * r / wi_n;
        let dy = q.cam.y + wi.y * r / wi_n;
        let (pu, pv, det) = (q.base.pu, q.base.pv, q.base.det);
        let du = (dx * pv.y - dy * pv.x) / det;
        let dv = (pu.x * dy - pu.y * dx) / det;
        let uv = q.uv + Vec2::new(du, dv);
        if !uv.is_finite() {
            return true;
        }
        let ctx = Ctx::with_base(&q.base, uv, wi, side);
        !first_yarn_above(&g.parallax(), &ctx, q.thr)
    }

    /// The depth `r − ε_sh` above which a yarn on the light path occludes.
    pub fn threshold(&self) -> f32 {
        self.thr
    }
}

/// Whether the first yarn along the ray lies above depth `thr` (its top depth `< thr`): the
/// shadow test's second lookup (docs/model.md §8 step 4; paper §6.3) as a threshold query.
/// Bracketed modes: each family is walked only down to `t = thr`; a bracket `[xa, xb]` of the
/// first crossing decides without refining — `xb < t`: the crossing is above `t`; `xa ≥ t`:
/// below; `xa < t ≤ xb`: one evaluation of `g(t)` (`g(xa) > 0`, so `g(t) ≤ 0` iff the ray is
/// already inside the yarn top at `t`, i.e. it crossed above `t`). That is the exact answer for
/// the model's first crossing, where refining and comparing the root was within the solver
/// residual of it. Other modes compare the solved depth ([`Parallax::first_depth`]).
pub(crate) fn first_yarn_above(parallax: &Parallax, ctx: &Ctx, thr: f32) -> bool {
    let Some((_, midpoint, _)) = parallax.mode.bracketed() else {
        return parallax.first_depth(ctx).is_some_and(|d| d < thr);
    };
    let t = thr as f64;
    let tops = &parallax.tops;
    crossed_above::<true>(tops, ctx, &ctx.warp, midpoint, t)
        || crossed_above::<true>(tops, ctx, &ctx.weft, midpoint, t)
}

/// The shadow test's walk: whether `g ≤ 0` at one of the samples of the bracket search above
/// depth `t` ([`walk`] clipped at `t`), where the piece containing `t` is sampled at its start,
/// its middle if that lies above `t`, and at `t` itself (instead of its middle and end, which
/// may lie below `t`). Every crossing the bracket search would report above `t` is found, plus
/// rays already inside a yarn at `t` whose crossing fell between samples. Only signs are needed,
/// so with `BOUND` a sample whose sign the point bound ([`point_above`]) proves positive is not
/// evaluated (the same answer: the bound is conservative); `BOUND = false` evaluates every
/// sample (the reference the tests compare with).
#[inline(always)]
pub(crate) fn crossed_above<const BOUND: bool>(
    tops: &Tops,
    ctx: &Ctx,
    fam: &Fam,
    midpoint: bool,
    t: f64,
) -> bool {
    let ext = (fam.amp + fam.r) * (1.0 + 1e-5);
    let d0 = ctx.h0m - ext;
    if d0 > t {
        return false;
    }
    // The whole walk in one band (or two, across one border) and the ray above `A + ρ_max` at
    // `t`: `g > 0` at every sample (the piece bound on `[d0, t]`), so the walk would find
    // nothing. Only with `BOUND` (the reference walk evaluates every sample).
    if BOUND {
        let band0 = profile::floor_i64(fam.lat0 + d0 * fam.g_lat);
        let band_t = profile::floor_i64(fam.lat0 + t * fam.g_lat);
        let rho = if band0 == band_t {
            rho_max(fam, band0, d0, t)
        } else if band_t.wrapping_sub(band0).unsigned_abs() == 1 {
            // One band border on the way: the larger of the two bands' bounds.
            let d_b = (band0.max(band_t) as f64 - fam.lat0) / fam.g_lat;
            rho_max(fam, band0, d0, d_b).max(rho_max(fam, band_t, d_b, t))
        } else {
            fam.r
        };
        if above_by(fam.amp, rho, t, ctx.h0m) {
            return false;
        }
    }
    walk(tops, ctx, fam, t, t, |pc, win| {
        let inside = |d: f64| inside::<BOUND>(tops, ctx, fam, pc.band, win, pc.h_max, d);
        // A piece entered inside the top (a new band) is passed over, as in the bracket search;
        // on the last piece that ends the walk.
        if !pc.a_known && inside(pc.a) {
            return if pc.last {
                Visit::Stop(false)
            } else {
                Visit::Next { carry: false }
            };
        }
        if midpoint && (!pc.last || pc.m < t) && inside(pc.m) {
            return Visit::Stop(true);
        }
        if inside(pc.end) {
            return Visit::Stop(true);
        }
        if pc.last {
            return Visit::Stop(false);
        }
        Visit::Next { carry: true }
    })
    .unwrap_or(false)
}

/// `g ≤ 0` at depth `d` (the ray inside the top of `fam` in `band`), unless the point bound
/// proves `g > 0` (`BOUND`).
#[inline(always)]
fn inside<const BOUND: bool>(
    tops: &Tops,
    ctx: &Ctx,
    fam: &Fam,
    band: i64,
    win: &Window,
    h_max: f64,
    d: f64,
) -> bool {
    !(BOUND && point_above(fam, band, d, ctx.h0m, h_max))
        && ctx.h0m - d - tops.in_window(fam, band, win, d) <= 0.0
}
