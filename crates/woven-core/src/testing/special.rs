//! Special functions of the chi-square test: `ln Γ`, the regularised upper incomplete gamma
//! function and the Šidák-corrected significance level.

/// `ln Γ(x)` for `x > 0` (Lanczos, g = 7, 9 terms; ~1e-15 relative).
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Regularised upper incomplete gamma `Q(a, x) = Γ(a, x)/Γ(a)` (series for `x < a + 1`,
/// Lentz continued fraction otherwise). `1 − Q(k/2, χ²/2)` is the χ² CDF with `k` dof.
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let lg = ln_gamma(a);
    if x < a + 1.0 {
        // P by series.
        let mut sum = 1.0 / a;
        let mut term = sum;
        let mut ap = a;
        for _ in 0..100_000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * 1e-16 {
                break;
            }
        }
        let p = sum * (-x + a * x.ln() - lg).exp();
        (1.0 - p).clamp(0.0, 1.0)
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..100_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-16 {
                break;
            }
        }
        (h * (-x + a * x.ln() - lg).exp()).clamp(0.0, 1.0)
    }
}

/// Šidák-corrected per-test significance for an overall level `alpha` over `tests` tests.
pub fn sidak(alpha: f64, tests: usize) -> f64 {
    1.0 - (1.0 - alpha).powf(1.0 / tests.max(1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_q_matches_closed_forms() {
        // k = 2 dof: Q(1, x) = e^{-x}; k = 4: Q(2, x) = e^{-x}(1 + x).
        for &x in &[0.1f64, 0.7, 1.0, 3.0, 12.0, 40.0] {
            assert!((gamma_q(1.0, x) - (-x).exp()).abs() < 1e-12, "{x}");
            assert!(
                (gamma_q(2.0, x) - (-x).exp() * (1.0 + x)).abs() < 1e-12,
                "{x}"
            );
        }
        // Large dof: the median of χ²_k is ≈ k(1 − 2/(9k))³.
        let k = 5000.0f64;
        let med = k * (1.0 - 2.0 / (9.0 * k)).powi(3);
        assert!((gamma_q(k / 2.0, med / 2.0) - 0.5).abs() < 2e-3);
        assert!((ln_gamma(5.0) - 24.0f64.ln()).abs() < 1e-12);
    }

    #[test]
    fn sidak_is_below_alpha() {
        let a = sidak(0.01, 100);
        assert!(a < 0.01 / 99.0 && a > 0.01 / 101.0, "{a}");
    }
}
