//! Parameters of the implicit yarn geometry (docs/model.md §2, §7.2, §7.3; paper §4.1, §5.3,
//! §6.2): pattern, tiling, radii, mesh height, the parallax solver ([`ParallaxMode`]) and the
//! yarn-top model ([`YarnTop`]), validated when the geometry is built.

use super::pattern::WeavePattern;
use crate::error::ParamError;

/// Parameters of the implicit yarn geometry (docs/model.md §2).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(default = "WeaveParams::deserialize_default", deny_unknown_fields)
)]
pub struct WeaveParams {
    /// The weave matrix (rows = warps along U, columns = wefts along V, 1 = warp over weft).
    pub pattern: WeavePattern,
    /// Pattern tiles per unit U (`nU`).
    pub tiles_u: f32,
    /// Pattern tiles per unit V (`nV`).
    pub tiles_v: f32,
    /// Warp radius as a fraction of the warp spacing `Δ_V` (0.5 = touching), in `(0, 1]`.
    pub radius_warp: f32,
    /// Weft radius as a fraction of the weft spacing `Δ_U` (0.5 = touching), in `(0, 1]`.
    pub radius_weft: f32,
    /// Mesh height above the yarn mid-plane as a fraction of the layer half-thickness
    /// `A + max(R_w, R_f)`: 0 = mesh on the mid-surface (default), 1 = on the crests (docs/model.md §7.2).
    pub h0: f32,
    /// Parallax solver (docs/model.md §7.3); default `BracketedNewton { iters: 5, midpoint: true }`
    /// ([`ParallaxMode::DEFAULT`]).
    pub parallax: ParallaxMode,
    /// Yarn-top model for interlacing, parallax and shadows (docs/model.md §7.2); default `Envelope1`.
    pub yarn_top: YarnTop,
    /// Grazing guard: the normal component of the view direction is clamped to at least this
    /// (docs/model.md §7.1, default 0.05), in `(0, 1]`.
    pub grazing_min: f32,
    /// Shadow tolerance `ε_sh` as a fraction of `min(R_w, R_f)` (docs/model.md §8), in `[0, 1]`. Default
    /// 0.25: the smallest swept value whose shadowing error against swept tubes beats
    /// always-lit in every case at 30° and 15° light elevation (plain/twill/basket, touching and
    /// thin; `weave/tests/shadow_vs_tubes.rs`, docs/validation.md).
    pub shadow_eps: f32,
}

impl WeaveParams {
    /// The model's defaults (touching yarns, mesh at the mid-surface, default parallax) for a
    /// pattern and tiling.
    pub fn new(pattern: WeavePattern, tiles_u: f32, tiles_v: f32) -> Self {
        WeaveParams {
            pattern,
            tiles_u,
            tiles_v,
            radius_warp: 0.5,
            radius_weft: 0.5,
            h0: 0.0,
            parallax: ParallaxMode::DEFAULT,
            yarn_top: YarnTop::Envelope1,
            grazing_min: 0.05,
            shadow_eps: 0.25,
        }
    }

    /// What a material file leaves out: the defaults of a plain weave at one pattern tile per UV
    /// unit (`WeaveParams::new(WeavePattern::plain(), 1, 1)`).
    #[cfg(feature = "serde")]
    fn deserialize_default() -> Self {
        WeaveParams::new(WeavePattern::plain(), 1.0, 1.0)
    }

    /// Checks every field against its range (docs/model.md §2).
    pub(crate) fn validate(&self) -> Result<(), ParamError> {
        let check = |name: &'static str, v: f32, ok: bool, expected: &'static str| {
            if ok && v.is_finite() {
                Ok(())
            } else {
                Err(ParamError::Weave {
                    field: name,
                    value: v,
                    expected,
                })
            }
        };
        check("tiles_u", self.tiles_u, self.tiles_u > 0.0, "> 0")?;
        check("tiles_v", self.tiles_v, self.tiles_v > 0.0, "> 0")?;
        let r_ok = |r: f32| r > 0.0 && r <= 1.0;
        check(
            "radius_warp",
            self.radius_warp,
            r_ok(self.radius_warp),
            "in (0, 1]",
        )?;
        check(
            "radius_weft",
            self.radius_weft,
            r_ok(self.radius_weft),
            "in (0, 1]",
        )?;
        check("h0", self.h0, self.h0.abs() <= 4.0, "in [-4, 4]")?;
        check(
            "grazing_min",
            self.grazing_min,
            self.grazing_min > 0.0 && self.grazing_min <= 1.0,
            "in (0, 1]",
        )?;
        check(
            "shadow_eps",
            self.shadow_eps,
            self.shadow_eps >= 0.0 && self.shadow_eps <= 1.0,
            "in [0, 1]",
        )?;
        let iters = match self.parallax {
            ParallaxMode::Off | ParallaxMode::PaperTwoStep { .. } => 1,
            ParallaxMode::FixedPoint { n } => n,
            ParallaxMode::Bracketed { iters, .. } | ParallaxMode::BracketedNewton { iters, .. } => {
                iters
            }
        };
        if !(1..=64).contains(&iters) {
            return Err(ParamError::BadIterations { iters });
        }
        Ok(())
    }
}

/// Which reading of the paper's two-step procedure (docs/model.md §7.3): the second offset starts
/// from `UV0` (A) or from `UV1` (B).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum TwoStepReading {
    /// `UV2 = UV0 + Δ(r2)`.
    A,
    /// `UV2 = UV1 + Δ(r2)`.
    B,
}

/// Parallax solver (docs/model.md §7.3): [`Off`](Self::Off), the paper's
/// [`PaperTwoStep`](Self::PaperTwoStep), [`FixedPoint`](Self::FixedPoint), the bracketed
/// first-crossing search with Illinois refinement [`Bracketed`](Self::Bracketed) and the same
/// search with safeguarded Newton refinement [`BracketedNewton`](Self::BracketedNewton) (the
/// default, [`Self::DEFAULT`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum ParallaxMode {
    /// No parallax: both families mapped at the mesh UV.
    Off,
    /// The paper's two steps (paper §6.2): centreline depth, then the flipped sinusoid.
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
    /// regula falsi (docs/model.md §7.3, measured in docs/model.md A.3 with `iters = 4`,
    /// `midpoint = true`).
    Bracketed {
        /// Illinois steps in the bracket (1..=64).
        iters: u32,
        /// Also test the middle of each piece (catches rays that dip into a rounded top).
        midpoint: bool,
    },
    /// The same first-crossing bracket as [`ParallaxMode::Bracketed`] (docs/model.md §7.3 steps
    /// 1–3), refined by a safeguarded Newton iteration on the gap function `g` instead of
    /// Illinois steps (docs/model.md §7.3 step 4′; the default, `iters = 5`, `midpoint = true`): one
    /// false-position start in the bracket, then Newton steps with the analytic slope of the
    /// Envelope1 top (profile `Y'`, `Y''` and the lateral `dρ/dd`). The bracket is kept up to
    /// date with every evaluation; a Newton step that would leave it, or that follows a step
    /// which failed to halve `|g|` (a yarn edge's square-root slope, a kink of the shifted
    /// profile), is replaced by an Illinois false-position step. It stops as soon as a Newton
    /// step moves the solution by at most 1e-3 cells (along, across and in depth)
    /// and takes that step without evaluating the top again (its linear model gives the
    /// top's depth, `= d*`, and the centreline there by its Taylor polynomial). Envelope1
    /// only: on the other yarn tops this mode refines exactly as `Bracketed` with `iters`
    /// Illinois steps.
    BracketedNewton {
        /// Upper bound on the yarn-top evaluations in the bracket (1..=64); a ray that has not
        /// converged by then gets one more evaluation at its last estimate (as `Bracketed`).
        iters: u32,
        /// As in [`ParallaxMode::Bracketed`].
        midpoint: bool,
    },
}

impl ParallaxMode {
    /// `BracketedNewton { iters: 5, midpoint: true }`: the walk of `Bracketed { 4, midpoint }`
    /// with the safeguarded Newton refinement (docs/model.md §7.3 step 4′); the same Fig. 4
    /// accuracy within sampling noise, at least its agreement with a dense march, and fewer
    /// yarn-top evaluations per solve.
    pub const DEFAULT: ParallaxMode = ParallaxMode::BracketedNewton {
        iters: 5,
        midpoint: true,
    };
}

impl ParallaxMode {
    /// `(iters, midpoint, newton)` of the two bracketed modes, `None` for the others.
    #[inline(always)]
    pub(crate) fn bracketed(self) -> Option<(u32, bool, bool)> {
        match self {
            ParallaxMode::Bracketed { iters, midpoint } => Some((iters, midpoint, false)),
            ParallaxMode::BracketedNewton { iters, midpoint } => Some((iters, midpoint, true)),
            _ => None,
        }
    }
}

impl Default for ParallaxMode {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Yarn-top model: the height of a family's surface above a point (docs/model.md §7.2). With `h`,
/// `h'` the centreline height and world slope, `cos α = 1/sqrt(1 + h'²)`, `ρ = R sqrt(1 − s²)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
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
