//! The domain of `WovenMaterial::resolve` (its docs): every finite UV gives a finite,
//! deterministic result, equal to resolving the UV wrapped into the wrap period where that
//! wrap is exact; never a NaN, never an integer overflow.
//!
//! The random-input test runs `WOVEN_UV_QUERIES` queries (default 10⁶); an ignored one runs
//! 10⁷, which CI runs explicitly in release. CI also runs this file with overflow checks on, in
//! the `robust` profile (`opt-level = 1`, overflow checks, debug assertions) with 10⁶ queries:
//! `WOVEN_UV_QUERIES=1000000 cargo test --profile robust -p woven-core --test huge_uv`.

use woven_core::glam::{Vec2, Vec3};
use woven_core::prelude::*;
use woven_core::testing::Pcg32;
use woven_core::{Face, ParallaxMode, YarnTop};

/// Materials covering every parallax solver, the yarn-top models, tints and fibre detail, on
/// patterns of several widths (2, 4, 5, 6) and power-of-two and other tile counts.
fn materials() -> Vec<(&'static str, WovenMaterial)> {
    let mut out = Vec::new();
    let mut add = |name: &'static str, p: WovenParams| {
        out.push((name, WovenMaterial::new(p).expect("valid parameters")));
    };
    add(
        "plain 16",
        WovenParams::new(WeavePattern::plain(), 16.0, 16.0),
    );
    add(
        "cotton plain 3",
        WovenParams::preset(Preset::CottonPlain, 3.0, 5.0),
    );
    add(
        "denim 32",
        WovenParams::preset(Preset::DenimTwill, 32.0, 32.0),
    );
    add("satin 7", WovenParams::preset(Preset::SilkSatin, 7.0, 7.0));
    let mut p = WovenParams::new(WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(), 8.0, 8.0);
    p.weave.parallax = ParallaxMode::Bracketed {
        iters: 4,
        midpoint: true,
    };
    p.weave.yarn_top = YarnTop::Exact;
    p.warp_tints = vec![Vec3::new(0.9, 0.2, 0.2), Vec3::new(0.2, 0.9, 0.2)];
    add("twill bracketed exact tints", p);
    let mut p = WovenParams::new(WeavePattern::basket(3).unwrap(), 4.0, 2.0);
    p.weave.parallax = ParallaxMode::FixedPoint { n: 3 };
    p.weave.yarn_top = YarnTop::Centreline;
    add("basket fixed point", p);
    let mut p = WovenParams::new(WeavePattern::plain(), 1024.0, 1024.0);
    p.weave.parallax = ParallaxMode::Off;
    add("plain 1024 no parallax", p);
    out
}

/// A finite `f32` with a uniformly random bit pattern (every exponent equally likely), or,
/// one time in four, a log-uniform magnitude in `[1e-3, 1e12)`.
fn random_finite(rng: &mut Pcg32) -> f32 {
    if rng.below(4) == 0 {
        let m = 10f32.powf(rng.range(-3.0, 12.0));
        return if rng.below(2) == 0 { m } else { -m };
    }
    loop {
        let x = f32::from_bits(rng.next_u32());
        if x.is_finite() {
            return x;
        }
    }
}

/// Everything `resolve` returns at `p` seen from `wo`, checked finite and in range, with a few
/// `eval`/`pdf`/`sample`/`shadow` queries; `None` for a gap. The numbers are returned (as
/// bits) for the comparisons of wrapped copies.
fn query(m: &WovenMaterial, p: &MeshPoint, wo: Vec3, wis: &[Vec3]) -> Option<Vec<u32>> {
    query_with(m, p, wo, wis, true)
}

/// [`query`]; without `full`, only one sample and no shadow test (the cheap per-query checks of
/// the ten-million-query run).
fn query_with(
    m: &WovenMaterial,
    p: &MeshPoint,
    wo: Vec3,
    wis: &[Vec3],
    full: bool,
) -> Option<Vec<u32>> {
    let y = match m.resolve(p, wo) {
        Resolved::Gap => {
            // A gap for `wo` is no yarn along it: the shadow-ray query agrees.
            assert!(!m.occludes(p, wo), "gap but occluded at {p:?}, {wo:?}");
            return None;
        }
        Resolved::Yarn(y) => y,
    };
    let mut bits = vec![y.yarn_id() as u32, (y.yarn_id() >> 32) as u32];
    let s = y.s();
    assert!((-1.0..=1.0).contains(&s), "s = {s} at {p:?}");
    for v in [y.attenuation(), y.body_attenuation(), y.ao()] {
        assert!((0.0..=1.0).contains(&v), "attenuation/ao {v} at {p:?}");
        bits.push(v.to_bits());
    }
    bits.push(s.to_bits());
    let f = y.frame();
    for v in [f.t, f.b, f.n, y.normal()] {
        assert!(
            v.is_finite() && (v.length() - 1.0).abs() < 1e-3,
            "{v:?} at {p:?}"
        );
        bits.extend(v.to_array().map(f32::to_bits));
    }
    assert!(y.uv().is_finite() && y.uv_offset().is_finite(), "{p:?}");
    for &wi in wis {
        let (e, pdf) = y.eval_pdf(wo, wi);
        assert!(
            e.is_finite() && e.min_element() >= 0.0 && pdf.is_finite() && pdf >= 0.0,
            "eval {e:?} pdf {pdf} at {p:?}, wo {wo:?}, wi {wi:?}"
        );
        let sh = if full { m.shadow(&y, p, wo, wi) } else { 1.0 };
        assert!(sh == 0.0 || sh == 1.0, "shadow {sh}");
        bits.extend(e.to_array().map(f32::to_bits));
        bits.push(pdf.to_bits());
        bits.push(sh.to_bits());
    }
    let us = [
        (0.5, Vec2::new(0.3, 0.7)),
        (0.0, Vec2::ZERO),
        (1.0, Vec2::ONE),
    ];
    for &(uc, u) in &us[..if full { 3 } else { 1 }] {
        if let Some(smp) = y.sample(wo, uc, u) {
            assert!(
                smp.weight.is_finite()
                    && smp.weight.min_element() >= 0.0
                    && smp.pdf > 0.0
                    && smp.pdf.is_finite()
                    && (smp.wi.length() - 1.0).abs() < 1e-4,
                "{smp:?} at {p:?}"
            );
            bits.extend(smp.wi.to_array().map(f32::to_bits));
        }
    }
    Some(bits)
}

fn directions(rng: &mut Pcg32) -> (Vec3, [Vec3; 2]) {
    let wo = rng.sphere();
    (wo, [rng.sphere(), rng.sphere()])
}

/// The extreme UVs: ±f32::MAX, the smallest normal and subnormal numbers, signed zeros and
/// magnitudes around where the wrap starts, in every combination of the two coordinates.
#[test]
fn extreme_uvs_resolve_to_finite_values() {
    let xs = [
        f32::MAX,
        -f32::MAX,
        f32::MIN_POSITIVE,
        -f32::MIN_POSITIVE,
        f32::from_bits(1),
        -f32::from_bits(1),
        f32::from_bits(0x007f_ffff),
        0.0,
        -0.0,
        1e15,
        -1e15,
        4.0e6,
        -4.0e6,
        8_388_607.5,
        3.3e38,
    ];
    let mut rng = Pcg32::new(18, 1);
    let mut yarns = 0;
    for (name, m) in &materials() {
        for &u in &xs {
            for &v in &xs {
                for size in [1.0, 0.01, 300.0] {
                    let p = MeshPoint::flat(Vec2::new(u, v), size, size);
                    for _ in 0..4 {
                        let (wo, wis) = directions(&mut rng);
                        let a = query(m, &p, wo, &wis);
                        // Deterministic: the same query gives the same bits.
                        assert_eq!(a, query(m, &p, wo, &wis), "{name} at {p:?}");
                        yarns += a.is_some() as usize;
                    }
                }
            }
        }
    }
    // Far UVs resolve to yarns as near ones do (not to gaps by way of an error value).
    assert!(yarns > 3000, "{yarns} yarn points");
}

/// Random finite UVs, directions and UV derivatives (every finite `f32` bit pattern for the
/// UV): `WOVEN_UV_QUERIES` queries (default 10⁶).
#[test]
fn random_finite_uvs_resolve_to_finite_values() {
    let n: usize = std::env::var("WOVEN_UV_QUERIES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    random_queries(n, 1818);
}

/// The same with 10⁷ queries (other seeds): run explicitly by CI
/// (`cargo test --release -p woven-core --test huge_uv -- --ignored`; about 15 s of two cores).
#[test]
#[ignore]
fn ten_million_random_finite_uvs_resolve_to_finite_values() {
    random_queries(10_000_000, 1819);
}

fn random_queries(n: usize, seed: u64) {
    let mats = materials();
    // The exact yarn top costs about ten times the others: one query in 64 uses it.
    let (exact, cheap): (Vec<_>, Vec<_>) = mats.iter().partition(|(n, _)| n.contains("exact"));
    let threads = 2;
    std::thread::scope(|scope| {
        for t in 0..threads {
            let (exact, cheap) = (&exact, &cheap);
            scope.spawn(move || {
                let mut rng = Pcg32::new(seed, t as u64);
                for i in (t..n).step_by(threads) {
                    let (_, m) = if i % 64 == 1 {
                        exact[0]
                    } else {
                        cheap[i % cheap.len()]
                    };
                    let uv = Vec2::new(random_finite(&mut rng), random_finite(&mut rng));
                    let mut p = MeshPoint::flat(uv, 1.0, 1.0);
                    if i % 8 == 0 {
                        // A sheared, scaled layout with a tilted geometric normal.
                        p.dpdu = Vec3::new(rng.range(0.1, 3.0), rng.range(-1.0, 1.0), 0.2);
                        p.dpdv = Vec3::new(rng.range(-1.0, 1.0), rng.range(0.1, 3.0), -0.1);
                        p.ng = Vec3::new(0.1, -0.2, 1.0).normalize();
                    }
                    let wo = rng.sphere();
                    let wi = rng.sphere();
                    let _ = query_with(m, &p, wo, &[wi], i % 16 == 0);
                }
            });
        }
    });
}

/// A UV and its copy shifted by whole wrap periods (`2^24 / tiles` UV units) resolve to the same
/// yarn point, bit for bit, where the shift is exact in `f32` and the cell coordinates are exact
/// in `f64` (power-of-two tile counts): the domain is the wrap period, and resolving wraps it.
#[test]
fn a_uv_and_its_wrapped_copy_resolve_alike() {
    let mut rng = Pcg32::new(7, 3);
    let mut compared = 0;
    for (tiles, pattern) in [
        (16.0f32, WeavePattern::plain()),
        (64.0, WeavePattern::twill(3, 1, 1, Face::Warp).unwrap()),
        (4.0, WeavePattern::satin(5, 2, Face::Weft).unwrap()),
    ] {
        let m = WovenMaterial::new(WovenParams::new(pattern, tiles, tiles)).unwrap();
        let period = 16_777_216.0 / tiles as f64;
        for _ in 0..3000 {
            let k = [1.0, -1.0, 2.0, -3.0, 1000.0, -7e6][rng.below(6)];
            let big = k * period;
            // The spacing of f32 values near `big`: the near UV must be a multiple of it.
            let ulp = 2f64.powi((big.abs() * 2.0).log2().floor() as i32 - 23);
            let near = |r: &mut Pcg32| ((r.f64() - 0.5) * 0.9 * period / ulp).round() * ulp;
            let (nu, nv) = (near(&mut rng), near(&mut rng));
            let (fu, fv) = ((nu + big) as f32, (nv - big) as f32);
            if fu as f64 - big != nu || fv as f64 + big != nv {
                continue; // the shifted copy is not exact in f32
            }
            let a = MeshPoint::flat(Vec2::new(nu as f32, nv as f32), 1.0, 1.0);
            let b = MeshPoint::flat(Vec2::new(fu, fv), 1.0, 1.0);
            let (wo, wis) = directions(&mut rng);
            assert_eq!(
                query(&m, &a, wo, &wis),
                query(&m, &b, wo, &wis),
                "{a:?} vs {b:?}, wo {wo:?}"
            );
            compared += 1;
        }
    }
    assert!(compared > 5000, "{compared} pairs compared");
}
