//! Yarn centrelines and their arc length (model.md §3.2, §3.6; paper §4.1, Eq. 1).
//!
//! A yarn's over/under sequence `c_k` (`true`: this yarn on top at crossing `k`) is read straight
//! from the pattern bits: warp `i` reads row `i`, weft `j` the complement of column `j`
//! ([`WeavePattern::warp_over`], [`WeavePattern::weft_over`]). With `q_k = 2c_k − 1` and cell
//! centres at `x_k = k + ½` (x in cell units along the yarn):
//!
//! ```text
//! k = floor(x − ½),  τ = x − ½ − k,
//! Y(x)  = ½(q_k + q_{k+1}) + ½(q_k − q_{k+1}) cos(πτ)
//! Y'(x) = −½(q_k − q_{k+1}) π sin(πτ)
//! ```
//!
//! C1 with `Y' = 0` at every centre; floats of any length and the tile wrap-around need no special
//! case. The arc length uses the fact that every transition piece has the same length `L_T`:
//! `l = n_tile·L_tile + T(m)·L_T + (m − T(m))·Δ + ℓ(τ)` with the O(1) transition counts of
//! [`WeavePattern`]. No per-row or per-column float tables.

use super::hit::YarnFamily;
use super::pattern::{WeavePattern, reduce};
use crate::math;

/// Centreline value and slope (both in units of the amplitude `A`, slope per cell).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfileValue {
    /// `Y(x) ∈ [−1, 1]`.
    pub y: f64,
    /// `dY/dx` (per cell unit).
    pub dy: f64,
}

/// Over/under at crossing `k` of yarn `yarn` of `family` (indices reduced modulo the tile).
#[inline(always)]
pub fn over(pattern: &WeavePattern, family: YarnFamily, yarn: i64, k: i64) -> bool {
    match family {
        YarnFamily::Warp => pattern.warp_over(yarn, k),
        YarnFamily::Weft => pattern.weft_over(yarn, k),
    }
}

/// Over/under at the `N` consecutive crossings `k0, k0 + 1, …` of yarn `yarn` of `family`
/// (each as [`over`]).
#[inline(always)]
pub fn over_run<const N: usize>(
    pattern: &WeavePattern,
    family: YarnFamily,
    yarn: i64,
    k0: i64,
) -> [bool; N] {
    match family {
        YarnFamily::Warp => pattern.warp_over_run(yarn, k0),
        YarnFamily::Weft => pattern.weft_over_run(yarn, k0),
    }
}

/// `floor(x)` as an integer without a libm call (the baseline x86-64 target has no rounding
/// instruction, so `f64::floor` is a software routine). Exact for `|x| < 2^63`; saturates
/// beyond (callers reject non-finite input earlier).
#[inline(always)]
pub fn floor_i64(x: f64) -> i64 {
    let i = x as i64;
    i - ((i as f64) > x) as i64
}

/// `floor(x)` as a float without a libm call: round-to-nearest by adding and subtracting
/// `1.5·2^52`, then step down if that rounded up (exact for `|x| < 2^51`; larger or non-finite
/// values take `math::f64::floor`).
#[inline(always)]
pub fn floor_f64(x: f64) -> f64 {
    const M: f64 = 6_755_399_441_055_744.0;
    if x.abs() < 2.0e15 {
        let r = (x + M) - M;
        if r > x { r - 1.0 } else { r }
    } else {
        math::f64::floor(x)
    }
}

/// `(sin x, cos x)` for `|x| ≤ π/2`: `x + x³ P(x²)` and `1 + x² Q(x²)` with `P`, `Q` the
/// degree-6 and degree-7 Chebyshev fits (on `x² ∈ [0, π²/4]`) of `(sin x − x)/x³` and
/// `(cos x − 1)/x²`, computed for this crate with 50-digit arithmetic. Evaluated in `f64`
/// the error is at most 9e-16 (sine) and 3e-16 (cosine) on the interval, i.e. f64 rounding
/// level (the tests compare with `sin`/`cos` on a dense grid), with 7 + 8 instead of the 9 + 10
/// Horner steps that Taylor polynomials need for that accuracy. Plain arithmetic, no argument
/// reduction, no libm call.
#[inline(always)]
pub(crate) fn sin_cos_half_range(x: f64) -> (f64, f64) {
    const S: [f64; 7] = [
        -0.166_666_666_666_666_5,
        0.008_333_333_333_325_933,
        -0.000_198_412_698_364_690_24,
        2.755_731_805_568_578_3e-6,
        -2.505_197_292_154_555e-8,
        1.605_097_224_413_563_6e-10,
        -7.408_054_889_542_61e-13,
    ];
    const C: [f64; 8] = [
        -0.5,
        0.041_666_666_666_666_34,
        -0.001_388_888_888_886_070_9,
        2.480_158_729_244_621_3e-5,
        -2.755_731_776_732_053e-7,
        2.087_663_086_742_299_4e-9,
        -1.146_468_988_572_002_9e-11,
        4.627_675_985_018_171_6e-14,
    ];
    let z = x * x;
    let mut s = S[6];
    for k in (0..6).rev() {
        s = S[k] + z * s;
    }
    let mut c = C[7];
    for k in (0..7).rev() {
        c = C[k] + z * c;
    }
    (x + x * z * s, 1.0 + z * c)
}

/// `sin x` for `|x| ≤ π/2` ([`sin_cos_half_range`]'s sine alone).
#[inline(always)]
fn sin_profile(x: f64) -> f64 {
    sin_cos_half_range(x).0
}

/// `cos x` for `|x| ≤ π/2` ([`sin_cos_half_range`]'s cosine alone).
#[inline(always)]
fn cos_profile(x: f64) -> f64 {
    sin_cos_half_range(x).1
}

/// `cos πτ` for `τ ∈ [0, 1]` (`= −sin x`, `x = π(τ − ½) ∈ [−π/2, π/2]`).
#[inline(always)]
fn cos_pi(tau: f64) -> f64 {
    -sin_profile(core::f64::consts::PI * (tau - 0.5))
}

/// `sin πτ` for `τ ∈ [0, 1]` (`= cos x`).
#[inline(always)]
fn sin_pi(tau: f64) -> f64 {
    cos_profile(core::f64::consts::PI * (tau - 0.5))
}

/// The C1 cosine rule for a piece: neighbours `q0 = q_k`, `q1 = q_{k+1}` (±1), phase `τ ∈ [0,1)`.
/// A piece between equal neighbours (a float) is constant: no trigonometry.
#[inline(always)]
pub fn piece(q0: f64, q1: f64, tau: f64) -> ProfileValue {
    if q0 == q1 {
        return ProfileValue { y: q0, dy: 0.0 };
    }
    ProfileValue {
        y: 0.5 * (q0 + q1) + 0.5 * (q0 - q1) * cos_pi(tau),
        dy: -0.5 * (q0 - q1) * core::f64::consts::PI * sin_pi(tau),
    }
}

/// `Y` alone of [`piece`] (same value, no slope: one polynomial instead of two).
#[inline(always)]
pub fn piece_y(q0: f64, q1: f64, tau: f64) -> f64 {
    if q0 == q1 {
        return q0;
    }
    // q1 = −q0: Y = q0 cos πτ.
    q0 * cos_pi(tau)
}

/// Only `Y(x)` of [`centreline`] (no slope): the Envelope1 top's second evaluation.
#[inline]
pub fn centreline_y(pattern: &WeavePattern, family: YarnFamily, yarn: i64, x: f64) -> f64 {
    let xk = x - 0.5;
    let k = floor_i64(xk);
    let tau = xk - k as f64;
    let q = |b: bool| if b { 1.0 } else { -1.0 };
    let [b0, b1] = over_run(pattern, family, yarn, k);
    piece_y(q(b0), q(b1), tau)
}

/// `Y(x)`, `Y'(x)` of a yarn (model.md §3.2); `x` in cell units along the yarn (`cu` for a
/// warp, `cv` for a weft), `yarn` the global yarn index (reduced modulo the tile here).
#[inline]
pub fn centreline(pattern: &WeavePattern, family: YarnFamily, yarn: i64, x: f64) -> ProfileValue {
    let xk = x - 0.5;
    let k = floor_i64(xk);
    let tau = xk - k as f64;
    let q = |b: bool| if b { 1.0 } else { -1.0 };
    let [b0, b1] = over_run(pattern, family, yarn, k);
    piece(q(b0), q(b1), tau)
}

/// [`centreline`] and whether `x` lies on a transition piece (`q_k ≠ q_{k+1}`, where
/// `Y'' = −π² Y`; a float has `Y'' = 0`): the Newton refinement's curvature (model.md §7.3).
#[inline]
pub fn centreline_transition(
    pattern: &WeavePattern,
    family: YarnFamily,
    yarn: i64,
    x: f64,
) -> (ProfileValue, bool) {
    let xk = x - 0.5;
    let k = floor_i64(xk);
    let tau = xk - k as f64;
    let q = |b: bool| if b { 1.0 } else { -1.0 };
    let [b0, b1] = over_run(pattern, family, yarn, k);
    (piece(q(b0), q(b1), tau), b0 != b1)
}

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

/// Arc-length data of one family at one hit (model.md §3.6), in **cell units** (multiply by the
/// cell size `Δ` along the yarn for world units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcLength {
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
    pub fn new(a_over_delta: f64) -> Self {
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
    pub fn transition(&self) -> f64 {
        2.0 * self.half_transition
    }

    /// `ℓ_T(τ)/Δ`: length of a transition piece from its start to phase `τ ∈ [0, 1]`.
    #[inline]
    pub fn transition_partial(&self, tau: f64) -> f64 {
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
    /// model.md §3.6. O(1) in the pattern size; continuous and increasing in `x`, also across
    /// tile seams.
    pub fn length(&self, pattern: &WeavePattern, family: YarnFamily, yarn: i64, x: f64) -> f64 {
        self.length_with(pattern, family, yarn, x, |tau| self.transition_partial(tau))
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
pub const ARC_TABLE_N: usize = 128;

/// [`ArcLength`] for one amplitude/cell ratio with the partial transition length tabulated
/// (model.md §3.6): `ℓ_T(τ)/Δ` at the `ARC_TABLE_N + 1` nodes `τ_i = i/(2N)` of `[0, ½]` (each by
/// [`ArcLength::transition_partial`]) with its exact slope `dℓ_T/dτ = sqrt(1 + κ² sin² πτ)`,
/// read by cubic Hermite interpolation (the other half by the symmetry about `τ = ½`). The
/// interpolation error is at most `h⁴/384 · max|ℓ_T⁽⁴⁾|` with `h = 1/256`: against the
/// Gauss–Legendre evaluation (eight square roots and sines per call) 1e-10 cells at the default
/// `A/Δ = 0.5`, below 1e-9 for `A/Δ ≤ 0.7`, 2.7e-9 at `A/Δ = 1` (`tests/geometry_profile.rs`).
/// Built once per material ([`super::mapping::WeaveGeometry`]), no allocation.
#[derive(Clone, Debug, PartialEq)]
pub struct ArcTable {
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
    pub fn new(a_over_delta: f64) -> Self {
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
    pub fn transition_partial(&self, tau: f64) -> f64 {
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
    pub fn length(&self, pattern: &WeavePattern, family: YarnFamily, yarn: i64, x: f64) -> f64 {
        self.arc
            .length_with(pattern, family, yarn, x, |tau| self.transition_partial(tau))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_range_polynomials_match_sin_and_cos() {
        let n = 100_000;
        let (mut es, mut ec) = (0f64, 0f64);
        for i in 0..=n {
            let x = core::f64::consts::FRAC_PI_2 * (2.0 * i as f64 / n as f64 - 1.0);
            let (s, c) = sin_cos_half_range(x);
            es = es.max((s - math::f64::sin(x)).abs());
            ec = ec.max((c - math::f64::cos(x)).abs());
        }
        assert!(es < 1.2e-15 && ec < 5e-16, "sin {es:e}, cos {ec:e}");
    }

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
