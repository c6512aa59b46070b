//! Arc length along a yarn centreline (docs/model.md §3.6; paper §4.1): every transition piece has the
//! same length `L_T`, so `l = n_tile·L_tile + T(m)·L_T + (m − T(m))·Δ + ℓ(τ)` with the O(1)
//! transition counts of [`WeavePattern`]; the partial length `ℓ_T(τ)` of a transition piece by
//! 8-point Gauss–Legendre quadrature or a per-material Hermite table ([`ArcTable`]).

use super::hit::YarnFamily;
use super::pattern::{WeavePattern, reduce};
use super::profile::{floor_i64, over_run, sin_cos_half_range};
use crate::math;

/// 8-point Gauss–Legendre nodes on `[−1, 1]` (positive half; symmetric).
const GL8_X: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
/// 8-point Gauss–Legendre weights matching [`GL8_X`].
const GL8_W: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// `∫_0^θ sqrt(1 + κ² sin² φ) dφ` by 8-point Gauss–Legendre (`θ ≤ π/2` for full accuracy).
#[inline]
fn elliptic_e_gl8(theta: f64, kappa2: f64) -> f64 {
    let half = 0.5 * theta;
    let mut acc = 0.0;
    for i in 0..4 {
        for sgn in [-1.0, 1.0] {
            let phi = half * (1.0 + sgn * GL8_X[i]);
            // φ ∈ [0, π/2]: the polynomial sine is accurate there.
            let s = sin_cos_half_range(phi).0;
            acc += GL8_W[i] * math::f64::sqrt(1.0 + kappa2 * s * s);
        }
    }
    acc * half
}

/// Arc-length data of one family at one hit (docs/model.md §3.6), in **cell units** (multiply by the
/// cell size `Δ` along the yarn for world units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ArcLength {
    /// `κ = Aπ/Δ` (amplitude over cell size along the yarn, times π).
    pub kappa: f64,
    /// Half a transition piece, `(1/π)·∫_0^{π/2} sqrt(1 + κ² sin² φ) dφ`.
    half_transition: f64,
}

/// `sin²` of the 8 Gauss–Legendre nodes mapped to `[0, π/2]` (constant: the complete integral
/// needs no trigonometry per call). Checked against `sin` in the tests below.
const GL8_SIN2_HALF_PI: [f64; 8] = {
    // sin²(π/4 (1 ± x)) = (1 − cos(π/2 (1 ± x)))/2 = (1 ± sin(π x / 2))/2.
    const S: [f64; 4] = [
        0.284_167_923_901_928_74, // sin(π/2 · 0.1834346424956498)
        0.734_889_938_755_432_3,  // sin(π/2 · 0.5255324099163290)
        0.949_425_384_298_818_8,  // sin(π/2 · 0.7966664774136267)
        0.998_055_213_850_506_8,  // sin(π/2 · 0.9602898564975363)
    ];
    [
        (1.0 - S[0]) * 0.5,
        (1.0 + S[0]) * 0.5,
        (1.0 - S[1]) * 0.5,
        (1.0 + S[1]) * 0.5,
        (1.0 - S[2]) * 0.5,
        (1.0 + S[2]) * 0.5,
        (1.0 - S[3]) * 0.5,
        (1.0 + S[3]) * 0.5,
    ]
};

impl ArcLength {
    /// Arc-length data for amplitude/cell ratio `a_over_delta = A/Δ` (`κ = π A/Δ`).
    #[inline]
    pub(crate) fn new(a_over_delta: f64) -> Self {
        let kappa = core::f64::consts::PI * a_over_delta;
        let k2 = kappa * kappa;
        let mut acc = 0.0;
        for i in 0..4 {
            acc += GL8_W[i]
                * (math::f64::sqrt(1.0 + k2 * GL8_SIN2_HALF_PI[2 * i])
                    + math::f64::sqrt(1.0 + k2 * GL8_SIN2_HALF_PI[2 * i + 1]));
        }
        // ∫_0^{π/2} = (π/4) Σ w f; times 1/π.
        let half = 0.25 * acc;
        ArcLength {
            kappa,
            half_transition: half,
        }
    }

    /// Length of a whole transition piece `L_T/Δ = (2/π) E(−κ²) ≥ 1` (cell units).
    #[inline]
    pub(crate) fn transition(&self) -> f64 {
        2.0 * self.half_transition
    }

    /// `ℓ_T(τ)/Δ`: length of a transition piece from its start to phase `τ ∈ [0, 1]`.
    #[inline]
    pub(crate) fn transition_partial(&self, tau: f64) -> f64 {
        let k2 = self.kappa * self.kappa;
        let inv_pi = core::f64::consts::FRAC_1_PI;
        if tau <= 0.5 {
            elliptic_e_gl8(core::f64::consts::PI * tau, k2) * inv_pi
        } else {
            // Symmetry about τ = ½ keeps the Gauss–Legendre interval at most π/2.
            self.transition() - elliptic_e_gl8(core::f64::consts::PI * (1.0 - tau), k2) * inv_pi
        }
    }

    /// Arc length (cell units) along yarn `yarn` of `family` from the centre of crossing 0 of
    /// the tile containing global crossing 0 to position `x` (cell units along the yarn),
    /// docs/model.md §3.6. O(1) in the pattern size; continuous and increasing in `x`, also across
    /// tile seams.
    pub(crate) fn length(&self, pat: &WeavePattern, family: YarnFamily, yarn: i64, x: f64) -> f64 {
        self.length_with(pat, family, yarn, x, |tau| self.transition_partial(tau))
    }

    /// [`Self::length`] with the partial transition length `ℓ_T(τ)/Δ` given by `partial`.
    #[inline(always)]
    fn length_with(
        &self,
        pattern: &WeavePattern,
        family: YarnFamily,
        yarn: i64,
        x: f64,
        partial: impl Fn(f64) -> f64,
    ) -> f64 {
        let xk = x - 0.5;
        let k = floor_i64(xk);
        let tau = xk - k as f64;
        let (n, line) = match family {
            YarnFamily::Warp => (pattern.width(), reduce(yarn, pattern.height())),
            YarnFamily::Weft => (pattern.height(), reduce(yarn, pattern.width())),
        };
        let m = reduce(k, n) as i64;
        let n = n as i64;
        let tiles = (k - m) / n; // exact: k − m is a multiple of n
        let count = |mm: usize| -> u32 {
            match family {
                YarnFamily::Warp => pattern.row_transitions_before(line, mm),
                YarnFamily::Weft => pattern.col_transitions_before(line, mm),
            }
        };
        let lt = self.transition();
        let t_before = count(m as usize) as f64;
        let t_tile = match family {
            YarnFamily::Warp => pattern.row_transitions(line),
            YarnFamily::Weft => pattern.col_transitions(line),
        } as f64;
        let tile_len = t_tile * lt + (n as f64 - t_tile);
        let before = t_before * lt + (m as f64 - t_before);
        let [b0, b1] = over_run(pattern, family, yarn, m);
        let is_transition = b0 != b1;
        let part = if is_transition { partial(tau) } else { tau };
        tiles as f64 * tile_len + before + part
    }
}

/// Intervals of [`ArcTable`] on `τ ∈ [0, ½]`.
pub(crate) const ARC_TABLE_N: usize = 128;

/// [`ArcLength`] for one amplitude/cell ratio with the partial transition length tabulated
/// (docs/model.md §3.6): `ℓ_T(τ)/Δ` at the `ARC_TABLE_N + 1` nodes `τ_i = i/(2N)` of `[0, ½]` (each by
/// [`ArcLength::transition_partial`]) with its exact slope `dℓ_T/dτ = sqrt(1 + κ² sin² πτ)`,
/// read by cubic Hermite interpolation (the other half by the symmetry about `τ = ½`). The
/// interpolation error is at most `h⁴/384 · max|ℓ_T⁽⁴⁾|` with `h = 1/256`: against the
/// Gauss–Legendre evaluation (eight square roots and sines per call) 1e-10 cells at the default
/// `A/Δ = 0.5`, below 1e-9 for `A/Δ ≤ 0.7`, 2.7e-9 at `A/Δ = 1` (`weave/tests/centreline.rs`).
/// Built once per material, no allocation.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ArcTable {
    /// The ratio `A/Δ` it was built for.
    pub a_over_delta: f64,
    /// The arc-length data of that ratio.
    pub arc: ArcLength,
    /// `ℓ_T(τ_i)/Δ`.
    l: [f64; ARC_TABLE_N + 1],
    /// `h · dℓ_T/dτ (τ_i)` (Hermite tangents, already scaled by the node spacing `h`).
    dl: [f64; ARC_TABLE_N + 1],
}

impl ArcTable {
    /// The table for amplitude/cell ratio `a_over_delta = A/Δ`.
    pub(crate) fn new(a_over_delta: f64) -> Self {
        let arc = ArcLength::new(a_over_delta);
        let k2 = arc.kappa * arc.kappa;
        let h = 0.5 / ARC_TABLE_N as f64;
        let mut l = [0.0; ARC_TABLE_N + 1];
        let mut dl = [0.0; ARC_TABLE_N + 1];
        for i in 0..=ARC_TABLE_N {
            let tau = i as f64 * h;
            l[i] = arc.transition_partial(tau);
            let s = sin_cos_half_range(core::f64::consts::PI * tau).0;
            dl[i] = h * math::f64::sqrt(1.0 + k2 * s * s);
        }
        ArcTable {
            a_over_delta,
            arc,
            l,
            dl,
        }
    }

    /// `ℓ_T(τ)/Δ` for `τ ∈ [0, 1]` from the table (within 1e-9 cells of
    /// [`ArcLength::transition_partial`] for `A/Δ ≤ 0.7`, 3e-9 for `A/Δ ≤ 1`).
    #[inline]
    pub(crate) fn transition_partial(&self, tau: f64) -> f64 {
        let (t, mirrored) = if tau <= 0.5 {
            (tau, false)
        } else {
            (1.0 - tau, true)
        };
        let u = (t * (2 * ARC_TABLE_N) as f64).max(0.0);
        let i = (floor_i64(u).max(0) as usize).min(ARC_TABLE_N - 1);
        let x = u - i as f64;
        let x2 = x * x;
        let y = 1.0 - x;
        let y2 = y * y;
        let v = (1.0 + 2.0 * x) * y2 * self.l[i]
            + x * y2 * self.dl[i]
            + x2 * (3.0 - 2.0 * x) * self.l[i + 1]
            - x2 * y * self.dl[i + 1];
        if mirrored {
            self.arc.transition() - v
        } else {
            v
        }
    }

    /// [`ArcLength::length`] with the tabulated partial length (the same tolerance).
    #[inline]
    pub(crate) fn length(&self, pat: &WeavePattern, family: YarnFamily, yarn: i64, x: f64) -> f64 {
        self.arc
            .length_with(pat, family, yarn, x, |tau| self.transition_partial(tau))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_nodes_match_sine() {
        for (i, x) in GL8_X.iter().enumerate() {
            for (k, sgn) in [(2 * i, -1.0), (2 * i + 1, 1.0)] {
                let phi = core::f64::consts::FRAC_PI_4 * (1.0 + sgn * x);
                let s = math::f64::sin(phi);
                assert!((GL8_SIN2_HALF_PI[k] - s * s).abs() < 1e-15);
            }
        }
        for a in [0.0, 0.2, 0.5, 0.9] {
            let arc = ArcLength::new(a);
            let k2 = arc.kappa * arc.kappa;
            let direct = elliptic_e_gl8(core::f64::consts::FRAC_PI_2, k2) / core::f64::consts::PI;
            assert!((arc.transition() - 2.0 * direct).abs() < 1e-14);
        }
    }
}
