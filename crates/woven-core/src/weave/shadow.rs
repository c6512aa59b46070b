//! Inter-yarn shadowing: the four-step test of model.md §8 (paper §5.3, §6.3), reusing the
//! parallax machinery.
//!
//! 1. the camera-side [`YarnHit`] (from [`WeaveGeometry::resolve`] with `w = wo`) gives the depth
//!    `r` of the visible yarn point below the mesh;
//! 2. `P_Y = P_mesh − wo·r/wo_n` ([`WeaveGeometry::shadow_origin`]);
//! 3. from `P_Y` towards the light back to the mesh: on a locally flat mesh
//!    `P' = P_Y + wi·r/wi_n` ([`WeaveGeometry::visible`]); on curved meshes the renderer traces
//!    that ray to the fabric mesh itself and calls [`WeaveGeometry::visible_from`];
//! 4. parallax + mapping at `P'` with `w = wi` gives the depth `r'` of the first yarn on the light
//!    path: occluded iff `r' < r − ε_sh`; a gap means lit. Lights behind the cloth (on the other
//!    side from `wo`) are skipped (reported visible): transmission is governed by `τ`.
//!
//! Step 4 is answered as a threshold query without solving for `r'`: each family's bracketed
//! walk ([`super::parallax`]) runs only down to `t = r − ε_sh` and samples the gap function
//! `g` at the piece ends, middles and at `t` itself; `r' < t` iff some sample has `g ≤ 0`
//! (against a dense march of `g`: 99.2–99.8 % agreement, `tests/geometry_shadow.rs`).
//! Conservative bounds skip work without changing an answer: a threshold above every possible
//! yarn top (`t < H0' − (A + R)`, where both walks would be empty) is lit at once, before the
//! per-direction context is built (decided once per point in [`WeaveGeometry::shadow_query`]);
//! a family whose walk stays in one or two bands with the ray above `A + ρ_max` at `t` is not
//! walked; inside the walk a piece where the ray is above `A + ρ_max` is passed before its
//! over/under window is read, and a sample where the ray is above
//! `max(σY)·A + ρ(s)` is known to have `g > 0` and is not evaluated (unit tests in
//! [`super::parallax`] check them against the walk that evaluates every sample: no
//! disagreement). Several
//! lights at one vertex: [`WeaveGeometry::shadow_query`] once, then
//! [`WeaveGeometry::visible_at`] per light (what [`WeaveGeometry::visible`] does for one).

use super::context::{Ctx, CtxBase, Fam};
use super::hit::{MeshPoint, YarnHit};
use super::mapping::WeaveGeometry;
use super::profile;
use super::walk::{Cuts, MAX_PIECES};
use super::window::Window;

use glam::{Vec2, Vec3};

impl WeaveGeometry {
    /// Side sign of `wo` (+1 front, −1 back) at `p`.
    #[inline]
    pub(crate) fn side_of(p: &MeshPoint, w: Vec3) -> f32 {
        if w.dot(p.ng) < 0.0 { -1.0 } else { 1.0 }
    }

    /// Step 2: the offset `P_Y − P_mesh = −wo·(r/wo_n)` in the local frame, `r = hit.depth`
    /// (mirrored on the back side, so the offset always goes into the cloth).
    pub fn shadow_origin(&self, p: &MeshPoint, wo: Vec3, hit: &YarnHit) -> Vec3 {
        let side = Self::side_of(p, wo);
        let wo_n = (side * wo.z).max(self.params.grazing_min);
        -wo * (hit.depth / wo_n)
    }

    /// `ε_sh` in world units for a hit (`shadow_eps · min(R, R_other)`).
    #[inline]
    pub fn shadow_tolerance(&self, hit: &YarnHit) -> f32 {
        self.params.shadow_eps * hit.radius.min(hit.radius_other)
    }

    /// Steps 3–4 on a locally flat mesh: whether the light in direction `wi` (local frame, unit)
    /// reaches the camera-side yarn point `hit` found at `p` along `wo`. O(1), no allocation.
    /// For several lights at one vertex, [`Self::shadow_query`] + [`Self::visible_at`] does the
    /// camera-side and per-mesh-point work once (same results).
    pub fn visible(&self, p: &MeshPoint, wo: Vec3, hit: &YarnHit, wi: Vec3) -> bool {
        match self.shadow_query(p, wo, hit) {
            Some(q) => self.visible_at(&q, wi),
            None => true,
        }
    }

    /// Steps 1–2 of the shadow test (model.md §8) for the camera-side yarn point `hit` found at
    /// `p` along `wo`, plus everything of steps 3–4 that does not depend on the light: the
    /// offset `P_Y − P_mesh`, the tangent-plane Jacobian, cell sizes and radii at `p`, the
    /// threshold depth `r − ε_sh`. Evaluate any number of light directions with
    /// [`Self::visible_at`] (or [`Self::visible_all`]). `None` for degenerate input (then every
    /// light is lit, as in [`Self::visible`]).
    pub fn shadow_query(&self, p: &MeshPoint, wo: Vec3, hit: &YarnHit) -> Option<ShadowQuery> {
        if !(p.uv.is_finite() && wo.is_finite()) {
            return None;
        }
        let base = self.context_base(p)?;
        let side = Self::side_of(p, wo);
        let wo_n = (side * wo.z).max(self.params.grazing_min);
        let r = hit.depth;
        let thr = hit.depth - self.shadow_tolerance(hit);
        Some(ShadowQuery {
            all_lit: self.above_every_top(&base, side, thr),
            base,
            uv: p.uv,
            ng: p.ng,
            side,
            cam: Vec2::new(-wo.x * r / wo_n, -wo.y * r / wo_n),
            r,
            thr,
        })
    }

    /// Steps 3–4 for one light direction `wi` (local frame, unit) with a prepared
    /// [`ShadowQuery`]: exactly [`Self::visible`] for the query's point, view and hit.
    pub fn visible_at(&self, q: &ShadowQuery, wi: Vec3) -> bool {
        let side = q.side;
        if q.all_lit || side * wi.dot(q.ng) <= 0.0 || !wi.is_finite() {
            return true;
        }
        let g = self.params.grazing_min;
        let wi_n = (side * wi.z).max(g);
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
        let ctx = self.context_dir(&q.base, uv, wi, side);
        !self.first_yarn_above_ctx(&ctx, q.thr)
    }

    /// Whether depth `thr` lies above the top of every possible yarn (model.md §7.2: a yarn top
    /// is at most `A + R` above the mid-plane), i.e. above the start `H0' − (A + R)(1 + 10⁻⁵)`
    /// of both families' walks: then no yarn can occlude, whatever the light direction, and the
    /// threshold query would walk no piece (the same answer without building the per-direction
    /// context). The walk's own start, to the bit. It does not depend on the light, so
    /// [`Self::shadow_query`] decides it once per point.
    #[inline(always)]
    pub(crate) fn above_every_top(&self, base: &CtxBase, side: f32, thr: f32) -> bool {
        let h0m = side as f64 * base.h0;
        let t = thr as f64;
        let start = |r: f64| h0m - (base.amp + r) * (1.0 + 1e-5);
        start(base.r_w) > t && start(base.r_f) > t
    }

    /// [`Self::visible_at`] for every direction of `wi`, results into `lit` (pairs up to the
    /// shorter of the two slices).
    pub fn visible_all(&self, q: &ShadowQuery, wi: &[Vec3], lit: &mut [bool]) {
        for (w, l) in wi.iter().zip(lit.iter_mut()) {
            *l = self.visible_at(q, *w);
        }
    }

    /// Step 4 at a second mesh point `p2` supplied by the renderer (where the ray from
    /// `P_Y` towards the light meets the fabric mesh; `wi` in `p2`'s local frame): lit unless the
    /// first yarn on the light path lies above the camera-side point by more than `ε_sh`.
    pub fn visible_from(&self, p2: &MeshPoint, wi: Vec3, hit: &YarnHit) -> bool {
        !self.first_yarn_above(p2, wi, hit.depth - self.shadow_tolerance(hit))
    }
}

/// The light-independent part of the shadow test at one vertex (model.md §8): built by
/// [`WeaveGeometry::shadow_query`] from the mesh point, `wo` and the camera-side hit, then
/// evaluated per light direction by [`WeaveGeometry::visible_at`]. Plain data (`Copy`), no
/// allocation.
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
    /// The threshold lies above every possible yarn top (`WeaveGeometry::above_every_top`):
    /// every light direction is lit, decided once per point.
    all_lit: bool,
}

impl ShadowQuery {
    /// The depth `r − ε_sh` above which a yarn on the light path occludes.
    pub fn threshold(&self) -> f32 {
        self.thr
    }
}

impl WeaveGeometry {
    /// Whether the first yarn along the ray lies above depth `thr` (its top depth `< thr`):
    /// the shadow test's second lookup (model.md §8 step 4) as a threshold query.
    pub(crate) fn first_yarn_above(&self, p: &MeshPoint, w: Vec3, thr: f32) -> bool {
        match self.context(p, w) {
            Some(ctx) => self.first_yarn_above_ctx(&ctx, thr),
            None => false,
        }
    }

    /// [`Self::first_yarn_above`] on a prepared context. Bracketed: each family is walked only
    /// down to `t = thr`; a bracket `[xa, xb]` of the first crossing decides without refining —
    /// `xb < t`: the crossing is above `t`; `xa ≥ t`: below; `xa < t ≤ xb`: one evaluation of
    /// `g(t)` (`g(xa) > 0`, so `g(t) ≤ 0` iff the ray is already inside the yarn top at `t`,
    /// i.e. it crossed above `t`). That is the exact answer for the model's first crossing, where
    /// refining and comparing the root was within the solver residual of it. Other modes compare
    /// [`Self::first_depth`].
    pub(crate) fn first_yarn_above_ctx(&self, ctx: &Ctx, thr: f32) -> bool {
        let Some((_, midpoint, _)) = self.params.parallax.bracketed() else {
            return self.first_depth_ctx(ctx).is_some_and(|d| d < thr);
        };
        let t = thr as f64;
        self.crossed_above(ctx, &ctx.warp, midpoint, t)
            || self.crossed_above(ctx, &ctx.weft, midpoint, t)
    }

    /// The shadow test's walk (model.md §8 step 4): whether `g ≤ 0` at one of the samples of
    /// [`Self::find_bracket`] above depth `t`, where the piece containing `t` is sampled at its
    /// start, its middle if that lies above `t`, and at `t` itself (instead of its middle and
    /// end, which may lie below `t`). Every crossing the bracket search would report above `t`
    /// is found, plus rays already inside a yarn at `t` whose crossing fell between samples.
    pub(crate) fn crossed_above(&self, ctx: &Ctx, fam: &Fam, midpoint: bool, t: f64) -> bool {
        self.crossed_above_with::<true>(ctx, fam, midpoint, t)
    }

    /// [`Self::crossed_above`]; `BOUND = false`: without the point bound (every sample
    /// evaluated, for the tests).
    #[inline(always)]
    pub(crate) fn crossed_above_with<const BOUND: bool>(
        &self,
        ctx: &Ctx,
        fam: &Fam,
        midpoint: bool,
        t: f64,
    ) -> bool {
        let hw = if fam.lat_k.abs() > 0.0 {
            1.0 / fam.lat_k.abs()
        } else {
            f64::INFINITY
        };
        if hw < 0.5 {
            self.crossed_in::<3, BOUND>(ctx, fam, midpoint, t, [0.5 - hw, 0.5, 0.5 + hw])
        } else {
            self.crossed_in::<2, BOUND>(ctx, fam, midpoint, t, [0.0, 0.5])
        }
    }

    /// The walk of [`Self::crossed_above`] with the lateral cut offsets of the family: the pieces
    /// of [`Self::find_bracket_in`] down to `t`, the piece containing `t` sampled at its start,
    /// its middle if above `t`, and at `t`. Only signs are needed, so a sample whose sign the
    /// point bound [`Self::point_above_h`] proves positive is not evaluated (the same answer as
    /// evaluating it: the bound is conservative, `tests/geometry_shadow.rs`).
    /// `BOUND = false` evaluates every sample (the reference the tests compare with).
    #[inline(always)]
    pub(crate) fn crossed_in<const L: usize, const BOUND: bool>(
        &self,
        ctx: &Ctx,
        fam: &Fam,
        midpoint: bool,
        t: f64,
        lat_offsets: [f64; L],
    ) -> bool {
        let pat = &self.params.pattern;
        let ext = (fam.amp + fam.r) * (1.0 + 1e-5);
        let d0 = ctx.h0m - ext;
        let d1 = ctx.h0m + ext;
        let eps = 1e-9 * (d1 - d0);
        if d0 > t {
            return false;
        }
        // The whole walk in one band (or two, across one border) and the ray above
        // `A + ρ_max` at `t`: `g > 0` at every sample (the piece bound on `[d0, t]`), so the
        // walk would find nothing. Only with `BOUND` (the tests' reference walk evaluates
        // every sample; `bounded_shadow_walk_equals_full_walk` compares the two).
        if BOUND {
            let band0 = profile::floor_i64(fam.lat0 + d0 * fam.g_lat);
            let band_t = profile::floor_i64(fam.lat0 + t * fam.g_lat);
            let rho_max = if band0 == band_t {
                Self::rho_max(fam, band0, d0, t)
            } else if band_t.wrapping_sub(band0).unsigned_abs() == 1 {
                // One band border on the way: the larger of the two bands' bounds.
                let d_b = (band0.max(band_t) as f64 - fam.lat0) / fam.g_lat;
                Self::rho_max(fam, band0, d0, d_b).max(Self::rho_max(fam, band_t, d_b, t))
            } else {
                fam.r
            };
            if Self::above_by(fam.amp, rho_max, t, ctx.h0m) {
                return false;
            }
        }
        let mut along_cuts = Cuts::new(fam.along0, fam.g_along, [0.5], d0);
        let mut lat_cuts = Cuts::new(fam.lat0, fam.g_lat, lat_offsets, d0);
        let mut a = d0;
        // Band of the previous piece when that piece sampled its end `g > 0` (the next piece
        // starts there).
        let mut carry: Option<i64> = None;
        let mut cur: Option<(i64, Window)> = None;
        for _ in 0..MAX_PIECES {
            if a >= d1 - eps || a > t {
                break;
            }
            let b = (along_cuts.next.min(lat_cuts.next).max(a + eps)).min(d1);
            along_cuts.pass(b);
            lat_cuts.pass(b);
            let m = 0.5 * (a + b);
            let lat_m = fam.lat0 + m * fam.g_lat;
            let band = profile::floor_i64(lat_m);
            let present = ((lat_m - band as f64 - 0.5) * fam.lat_k).abs() <= 1.0;
            let a_known = carry == Some(band);
            carry = None;
            if present {
                let last = b >= t;
                let end = if last { t } else { b };
                // The piece bound in two steps: with `A`, before reading the window, then with
                // the window's bound (the same decisions as the window's bound alone).
                let rho_max = Self::rho_max(fam, band, a, end);
                if Self::above_by(fam.amp, rho_max, end, ctx.h0m) {
                    if last {
                        return false;
                    }
                    a = b;
                    continue;
                }
                let along_m = fam.along0 + m * fam.g_along;
                let win = match &cur {
                    Some((cb, w)) if *cb == band => w.moved(pat, fam, band, along_m),
                    _ => Window::new(pat, fam, band, along_m),
                };
                cur = Some((band, win));
                let h_max = self.h_max(fam, &win);
                if Self::above_by(h_max, rho_max, end, ctx.h0m) {
                    if last {
                        return false;
                    }
                    a = b;
                    continue;
                }
                let inside = |d: f64| self.inside::<BOUND>(ctx, fam, band, &win, h_max, d);
                // A piece entered inside the top (a new band) is passed over, as in the bracket
                // search; on the last piece that ends the walk.
                if !a_known && inside(a) {
                    if last {
                        return false;
                    }
                    a = b;
                    continue;
                }
                if midpoint && (!last || m < t) && inside(m) {
                    return true;
                }
                if inside(end) {
                    return true;
                }
                if last {
                    return false;
                }
                carry = Some(band);
            }
            a = b;
        }
        false
    }

    /// `g ≤ 0` at depth `d` (the ray inside the top of `fam` in `band`), unless the point bound
    /// proves `g > 0` (`BOUND`).
    #[inline(always)]
    pub(crate) fn inside<const BOUND: bool>(
        &self,
        ctx: &Ctx,
        fam: &Fam,
        band: i64,
        win: &Window,
        h_max: f64,
        d: f64,
    ) -> bool {
        !(BOUND && Self::point_above_h(fam, band, d, ctx.h0m, h_max))
            && ctx.h0m - d - self.top_in(fam, band, win, d) <= 0.0
    }
}
