//! Parallax without a heightfield texture (model.md §7; paper §5.3, §6.2, §7.3.1).
//!
//! The ray enters the mesh at the hit along `−w`; at depth `d` below the mesh (along `n`,
//! mirrored on the back side, §7.5) it has moved sideways by `Δ(d) = −d·(w_t, w_b)/w_n` (the
//! **corrected** sign of model.md §7.1, not Eq. 5's), converted to UV with the inverse
//! tangent-plane Jacobian. Each family is solved on its own yarn-top model ([`YarnTop`]) with the
//! chosen [`ParallaxMode`]; the family hit first along the ray wins (§7.4). Every solve is bounded
//! (at most [`MAX_PIECES`] pieces and a fixed iteration count) and allocates nothing.

use super::hit::{PatternResult, YarnFamily};
use super::mapping::{Ctx, Fam, FamPoint, MeshPoint, WeaveGeometry};
use crate::math;
use glam::{Vec2, Vec3};

/// Which reading of the paper's two-step procedure (model.md §7.3): the second offset starts
/// from `UV0` (A) or from `UV1` (B).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum TwoStepReading {
    /// `UV2 = UV0 + Δ(r2)`.
    A,
    /// `UV2 = UV1 + Δ(r2)`.
    B,
}

/// Parallax solver (model.md §7.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ParallaxMode {
    /// No parallax: both families mapped at the mesh UV.
    Off,
    /// The paper's two steps (§6.2): centreline depth, then the flipped sinusoid.
    PaperTwoStep {
        /// Where the second offset starts.
        reading: TwoStepReading,
    },
    /// `d_{k+1} = r(UV0 + Δ(d_k))`, `n` times from `d_0 = 0`.
    FixedPoint {
        /// Iterations (1..=64).
        n: u32,
    },
    /// First downward crossing of the yarn top along the ray: piecewise bracketing plus Illinois
    /// regula falsi (the default, `iters = 4`, `midpoint = true`; measured in model.md A.3).
    Bracketed {
        /// Illinois steps in the bracket (1..=64).
        iters: u32,
        /// Also test the middle of each piece (catches rays that dip into a rounded top).
        midpoint: bool,
    },
}

impl ParallaxMode {
    /// `Bracketed { iters: 4, midpoint: true }`.
    pub const DEFAULT: ParallaxMode = ParallaxMode::Bracketed {
        iters: 4,
        midpoint: true,
    };
}

impl Default for ParallaxMode {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Yarn-top model: the height of a family's surface above a point (model.md §7.2). With `h`,
/// `h'` the centreline height and world slope, `cos α = 1/sqrt(1 + h'²)`, `ρ = R sqrt(1 − s²)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum YarnTop {
    /// `h(x)` (the paper's §6.2 heightfield).
    Centreline,
    /// `h(x) + ρ cos α` (paper §7.3.1).
    Corrected,
    /// `h(x + ρ sin α) + ρ cos α` — the default (exact on straight pieces, a lower bound
    /// elsewhere).
    #[default]
    Envelope1,
    /// `max_ξ h(ξ) + sqrt(ρ² − (x − ξ)²)` over `|x − ξ| ≤ ρ`: the top of the swept tube. A
    /// bounded 1-D maximisation (33-point grid + 40 golden-section steps); slow, for tests.
    Exact,
}

/// Upper bound on the pieces walked by the bracketed solver per family (a ray within the
/// grazing guard crosses far fewer; the bound only guarantees termination).
pub const MAX_PIECES: usize = 4096;

/// A family's parallax solution along one ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FamilySolution {
    /// Ray depth `d*` below the mesh (mirrored on the back side) at which this family is met.
    pub ray_depth: f64,
    /// Depth of this family's top below the mesh at the corrected UV (`H0' − top`); equals
    /// `ray_depth` at a bracketed root up to the solver residual.
    pub top_depth: f64,
    /// The corrected UV.
    pub uv: Vec2,
}

/// `sqrt(1 − s²)` with `s` clamped to `[−1, 1]`.
#[inline(always)]
fn cap(s: f64) -> f64 {
    let s = s.clamp(-1.0, 1.0);
    math::f64::sqrt((1.0 - s * s).max(0.0))
}

impl WeaveGeometry {
    /// Mirrored yarn top (model.md §7.2) of `fam` at the evaluated point `fp` (`s` clamped).
    pub(crate) fn top(&self, fam: &Fam, fp: &FamPoint) -> f64 {
        let pat = &self.params.pattern;
        let hm = fam.side * fp.h;
        let slope_m = fam.side * fp.slope;
        let rho = fam.r * cap(fp.s);
        match self.params.yarn_top {
            YarnTop::Centreline => hm,
            YarnTop::Corrected => hm + rho / math::f64::sqrt(1.0 + slope_m * slope_m),
            YarnTop::Envelope1 => {
                let q = math::f64::sqrt(1.0 + slope_m * slope_m);
                let (sin_a, cos_a) = (slope_m / q, 1.0 / q);
                let x = fp.along + rho * sin_a / fam.delta_along;
                fam.height_m(pat, fp.band, x) + rho * cos_a
            }
            YarnTop::Exact => {
                if rho <= 0.0 {
                    return hm;
                }
                let f = |xi: f64| {
                    let dx = (xi - fp.along) * fam.delta_along;
                    fam.height_m(pat, fp.band, xi) + math::f64::sqrt((rho * rho - dx * dx).max(0.0))
                };
                let half = rho / fam.delta_along;
                const N: usize = 33;
                let step = 2.0 * half / (N - 1) as f64;
                let (mut best_x, mut best) = (fp.along, f(fp.along));
                for k in 0..N {
                    let xi = fp.along - half + step * k as f64;
                    let v = f(xi);
                    if v > best {
                        best = v;
                        best_x = xi;
                    }
                }
                let (mut a, mut b) = (
                    (best_x - step).max(fp.along - half),
                    (best_x + step).min(fp.along + half),
                );
                let gr = 0.618_033_988_749_894_8;
                let mut c = b - gr * (b - a);
                let mut d = a + gr * (b - a);
                let (mut fc, mut fd) = (f(c), f(d));
                for _ in 0..40 {
                    if fc > fd {
                        b = d;
                        d = c;
                        fd = fc;
                        c = b - gr * (b - a);
                        fc = f(c);
                    } else {
                        a = c;
                        c = d;
                        fc = fd;
                        d = a + gr * (b - a);
                        fd = f(d);
                    }
                }
                best.max(fc).max(fd)
            }
        }
    }

    /// The configured yarn top of `family` at UV `uv` as seen from side `w` (mirrored height,
    /// world units), or `None` where the family is absent (`|s| > 1`). For tests and the
    /// explicit-geometry comparison.
    pub fn yarn_top_at(&self, p: &MeshPoint, w: Vec3, family: YarnFamily, uv: Vec2) -> Option<f64> {
        let ctx = self.context(p, w)?;
        let fam = match family {
            YarnFamily::Warp => ctx.warp,
            YarnFamily::Weft => ctx.weft,
        };
        let cu = uv.x as f64 * self.cells_u;
        let cv = uv.y as f64 * self.cells_v;
        let (along, lat) = match family {
            YarnFamily::Warp => (cu, cv),
            YarnFamily::Weft => (cv, cu),
        };
        let fp = fam.at(&self.params.pattern, along, lat, None);
        (fp.s.abs() <= 1.0).then(|| self.top(&fam, &fp))
    }

    /// `g(d) = (H0' − d) − top(UV(d))` of `family` along the ray of `w` through `p`
    /// (band from the position), `None` where absent; and the mirrored mesh height `H0'`.
    /// For dense-march tests of the solver.
    pub fn ray_gap(
        &self,
        p: &MeshPoint,
        w: Vec3,
        family: YarnFamily,
        d: f64,
    ) -> Option<(f64, i64)> {
        let ctx = self.context(p, w)?;
        let fam = match family {
            YarnFamily::Warp => ctx.warp,
            YarnFamily::Weft => ctx.weft,
        };
        let fp = fam.at_depth(&self.params.pattern, d, None);
        (fp.s.abs() <= 1.0).then(|| (ctx.h0m - d - self.top(&fam, &fp), fp.band))
    }

    /// The depth range `[H0' − (A + R), H0' + (A + R)]` of `family`'s layer along `w`.
    pub fn layer_range(&self, p: &MeshPoint, w: Vec3, family: YarnFamily) -> Option<(f64, f64)> {
        let ctx = self.context(p, w)?;
        let fam = match family {
            YarnFamily::Warp => ctx.warp,
            YarnFamily::Weft => ctx.weft,
        };
        let ext = fam.amp + fam.r;
        Some((ctx.h0m - ext, ctx.h0m + ext))
    }

    /// Solves one family along the ray (model.md §7.3) with the configured mode and yarn top;
    /// `None` when that family is not hit.
    pub fn solve_family(
        &self,
        p: &MeshPoint,
        w: Vec3,
        family: YarnFamily,
    ) -> Option<FamilySolution> {
        let ctx = self.context(p, w)?;
        let fam = match family {
            YarnFamily::Warp => ctx.warp,
            YarnFamily::Weft => ctx.weft,
        };
        let (d_uv, top_depth) = self.solve(&ctx, &fam)?;
        let uv = Vec2::new(
            ((ctx.c0.0 + d_uv * ctx.g.0) / self.cells_u) as f32,
            ((ctx.c0.1 + d_uv * ctx.g.1) / self.cells_v) as f32,
        );
        Some(FamilySolution {
            ray_depth: d_uv,
            top_depth,
            uv,
        })
    }

    /// Parallax + pattern mapping (model.md §7.6): `w` points from the surface towards the ray's
    /// origin (`wo` for camera rays, `wi` for the light ray of the shadow test), local frame.
    /// O(1) per call (bounded iterations), no allocation. Degenerate input gives a gap.
    pub fn resolve(&self, p: &MeshPoint, w: Vec3) -> PatternResult {
        let Some(ctx) = self.context(p, w) else {
            return PatternResult::Gap;
        };
        let a = self.solve(&ctx, &ctx.warp);
        let b = self.solve(&ctx, &ctx.weft);
        self.finish(&ctx, p, a, b)
    }

    /// One family: `(ray depth whose UV is used, depth of the top there)` or `None`.
    pub(crate) fn solve(&self, ctx: &Ctx, fam: &Fam) -> Option<(f64, f64)> {
        let pat = &self.params.pattern;
        // Depth of the (clamped-s) top at ray depth d: defined everywhere in the band.
        let clamped = |d: f64| -> f64 {
            let fp = fam.at_depth(pat, d, None);
            ctx.h0m - self.top(fam, &fp)
        };
        let finish_at =
            |d: f64| -> Option<(f64, f64)> { self.top_depth(ctx, fam, d).map(|t| (d, t)) };
        match self.params.parallax {
            ParallaxMode::Off => finish_at(0.0),
            ParallaxMode::FixedPoint { n } => {
                let mut d = 0.0;
                for _ in 0..n {
                    d = clamped(d);
                }
                finish_at(d)
            }
            ParallaxMode::PaperTwoStep { reading } => {
                let fp0 = fam.at_depth(pat, 0.0, None);
                let r1 = ctx.h0m - self.top(fam, &fp0);
                let fp1 = fam.at_depth(pat, r1, None);
                // Flip only the centreline term: top − 2h (mirrored).
                let flipped = self.top(fam, &fp1) - 2.0 * fam.side * fp1.h;
                let r2 = ctx.h0m - flipped;
                let d = match reading {
                    TwoStepReading::A => r2,
                    TwoStepReading::B => r1 + r2,
                };
                finish_at(d)
            }
            ParallaxMode::Bracketed { iters, midpoint } => {
                self.bracketed(ctx, fam, iters, midpoint)
            }
        }
    }

    /// The bracketed first-crossing solver (model.md §7.3 steps 1–4).
    fn bracketed(&self, ctx: &Ctx, fam: &Fam, iters: u32, midpoint: bool) -> Option<(f64, f64)> {
        let pat = &self.params.pattern;
        // The whole layer, widened a little so that a crest exactly at `A + R` starts the
        // bracket with `g > 0`.
        let ext = (fam.amp + fam.r) * (1.0 + 1e-5);
        let d0 = ctx.h0m - ext;
        let d1 = ctx.h0m + ext;
        let eps = 1e-9 * (d1 - d0);
        // Lateral cut offsets within a band: border 0, axis ½, edges ½ ± hw (if inside).
        let hw = if fam.lat_k.abs() > 0.0 {
            1.0 / fam.lat_k.abs()
        } else {
            f64::INFINITY
        };
        let lat_offsets = [0.0, 0.5, 0.5 - hw, 0.5 + hw];
        let n_lat = if hw < 0.5 { 4 } else { 2 };
        let gfun = |d: f64, band: i64| -> f64 {
            let fp = fam.at_depth(pat, d, Some(band));
            ctx.h0m - d - self.top(fam, &fp)
        };
        let mut a = d0;
        for _ in 0..MAX_PIECES {
            if a >= d1 - eps {
                break;
            }
            let along = fam.along0 + a * fam.g_along;
            let lat = fam.lat0 + a * fam.g_lat;
            let na = next_cut(along, fam.g_along, &[0.5]);
            let nl = next_cut(lat, fam.g_lat, &lat_offsets[..n_lat]);
            let b = (a + na.min(nl).max(eps)).min(d1);
            let m = 0.5 * (a + b);
            // Presence and band depend on the lateral coordinate only (no profile needed).
            let lat_m = fam.lat0 + m * fam.g_lat;
            let band_f = math::f64::floor(lat_m);
            if ((lat_m - band_f - 0.5) * fam.lat_k).abs() <= 1.0 {
                let band = band_f as i64;
                let ga = gfun(a, band);
                if ga > 0.0 {
                    let mut bracket = None;
                    if midpoint {
                        let gm = gfun(m, band);
                        if gm <= 0.0 {
                            bracket = Some((a, ga, m, gm));
                        } else {
                            let gb = gfun(b, band);
                            if gb <= 0.0 {
                                bracket = Some((m, gm, b, gb));
                            }
                        }
                    } else {
                        let gb = gfun(b, band);
                        if gb <= 0.0 {
                            bracket = Some((a, ga, b, gb));
                        }
                    }
                    if let Some((mut xa, mut fa, mut xb, mut fb)) = bracket {
                        let mut last = 0i32;
                        for _ in 0..iters {
                            let c = false_position(xa, fa, xb, fb);
                            let fc = gfun(c, band);
                            if fc > 0.0 {
                                xa = c;
                                fa = fc;
                                if last == 1 {
                                    fb *= 0.5;
                                }
                                last = 1;
                            } else {
                                xb = c;
                                fb = fc;
                                if last == -1 {
                                    fa *= 0.5;
                                }
                                last = -1;
                            }
                        }
                        let d = false_position(xa, fa, xb, fb);
                        let fp = fam.at_depth(pat, d, Some(band));
                        return Some((d, ctx.h0m - self.top(fam, &fp)));
                    }
                }
            }
            a = b;
        }
        None
    }
}

/// False-position estimate for `fa > 0 ≥ fb`.
#[inline(always)]
fn false_position(a: f64, fa: f64, b: f64, fb: f64) -> f64 {
    let den = fa - fb;
    if den > 0.0 {
        (a * fb - b * fa) / (fb - fa)
    } else {
        b
    }
}

/// Ray-depth increment until coordinate `x` (moving at rate `g` per unit depth) next crosses a
/// value whose fractional part is one of `offsets`; `+∞` if it does not move.
#[inline]
fn next_cut(x: f64, g: f64, offsets: &[f64]) -> f64 {
    if g == 0.0 || !g.is_finite() {
        return f64::INFINITY;
    }
    let base = math::f64::floor(x);
    let mut best = f64::INFINITY;
    let tiny = 1e-12 * (1.0 + x.abs());
    for k in [-1.0, 0.0, 1.0, 2.0] {
        for &o in offsets {
            let v = base + k + o;
            let dv = v - x;
            if (g > 0.0 && dv > tiny) || (g < 0.0 && dv < -tiny) {
                let t = dv / g;
                if t < best {
                    best = t;
                }
            }
        }
    }
    best
}
