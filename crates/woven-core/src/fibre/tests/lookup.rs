//! The fast fibre lookup (docs/model.md §4.4) against its literal transcription, and the branch-free
//! trigonometry it uses (`crate::math`).
//!
//! Tolerances: the polynomial `sin/cos/atan2` are within 1e-6 rad of `f64` libm; the fast
//! lookup on the `f32` textures agrees with [`FibreDetail::lookup_reference`] (itself `f32`
//! after the phase reduction) to a median ≤ 2e-5 rad and a 99th percentile ≤ 5e-4 rad in the
//! fibre frame over random hits. The tail is the two implementations' own `f32` rounding of the
//! texture coordinates (≈ 1e-7 turns) times the slope of `δ` across a fibre boundary (up to
//! ≈ 2000 rad per turn at 2000 texels); both are below the 16-bit quantisation's own change of
//! the normal (mean ≈ 6e-4 rad). Where such a last-bit difference flips a discrete choice (the
//! nearer texel's circle, or a normal difference > 1e-3 rad) the hit is counted as a flip; flips
//! must stay below 1 %.

use crate::fibre::detail::FibreDetail;
use crate::fibre::detail::FibreParams;
use crate::fibre::detail::TexturePrecision;
use crate::fibre::xsection::AoModel;
use crate::fibre::xsection::Generator;
use crate::math::atan2_turns;
use crate::math::atan2_turns_finite;
use crate::math::rem_turn_f64;
use crate::math::sin_cos_turns;
use crate::math::sin_cos_turns2;
use crate::testing::Pcg32;
use crate::weave::hit::MeshPoint;
use crate::weave::hit::PatternResult;
use crate::weave::hit::YarnFamily;
use crate::weave::hit::YarnHit;
use crate::weave::mapping::WeaveGeometry;
use crate::weave::params::WeaveParams;
use crate::weave::pattern::Face;
use crate::weave::pattern::WeavePattern;
use glam::{Vec2, Vec3};

#[test]
fn polynomial_sin_cos_and_atan2_match_libm() {
    let mut worst = (0.0f64, 0.0f64);
    let mut rng = Pcg32::new(1, 2);
    for k in 0..200_000 {
        // A dense grid over two turns either side of 0, then random values up to 1000 turns.
        let t = if k < 100_000 {
            -2.0 + 4.0 * k as f32 / 100_000.0
        } else {
            rng.range(-1000.0, 1000.0)
        };
        let (s, c) = sin_cos_turns(t);
        let a = std::f64::consts::TAU * t as f64;
        let err = (s as f64 - a.sin()).abs().max((c as f64 - a.cos()).abs());
        if k < 100_000 {
            worst.0 = worst.0.max(err);
        } else {
            worst.1 = worst.1.max(err);
        }
    }
    eprintln!(
        "sin_cos_turns: max abs error {:.2e} (|t| ≤ 2), {:.2e} (|t| ≤ 1000)",
        worst.0, worst.1
    );
    assert!(worst.0 < 5e-7, "{worst:?}");
    // 1000 turns: f32 t itself is only known to 6e-5 turns, the reduction is exact.
    assert!(worst.1 < 5e-7, "{worst:?}");

    let mut worst_a = 0.0f64;
    for k in 0..200_000 {
        let (y, x) = if k < 100_000 {
            let a = std::f32::consts::TAU * k as f32 / 100_000.0;
            let r = rng.range(1e-3, 10.0);
            (r * a.sin(), r * a.cos())
        } else {
            (rng.range(-1.0, 1.0), rng.range(-1.0, 1.0))
        };
        let got = std::f64::consts::TAU * atan2_turns(y, x) as f64;
        let want = (y as f64).atan2(x as f64);
        let mut d = (got - want).abs();
        if d > std::f64::consts::PI {
            d = std::f64::consts::TAU - d; // ±π are the same angle
        }
        worst_a = worst_a.max(d);
    }
    for (y, x) in [
        (0.0, 1.0),
        (1.0, 0.0),
        (0.0, -1.0),
        (-1.0, 0.0),
        (1.0, 1.0),
        (-2.0, -2.0),
    ] {
        let d =
            (std::f64::consts::TAU * atan2_turns(y, x) as f64 - (y as f64).atan2(x as f64)).abs();
        worst_a = worst_a.max(d.min(std::f64::consts::TAU - d));
    }
    eprintln!("atan2_turns: max abs error {worst_a:.2e} rad");
    assert!(worst_a < 1e-6, "{worst_a}");
    assert_eq!(atan2_turns(0.0, 0.0), 0.0);

    // Phase reduction: exact to the last bit of the fractional part, in [−1/2, 1/2].
    for x in [0.0, 0.25, -0.75, 1e6 + 0.125, -3.5e9 - 0.375, 1e15 + 0.5] {
        let r = rem_turn_f64(x);
        assert!((-0.5..=0.5).contains(&r), "{x} → {r}");
        assert!(((x - r) - (x - r).round()).abs() < 1e-9, "{x} → {r}");
    }
    assert_eq!(rem_turn_f64(f64::NAN), 0.0);
    assert!((-0.5..=0.5).contains(&rem_turn_f64(1e300)));
}

/// A random point on a yarn with a random orientation in the mesh frame: tangent anywhere,
/// reference normal perpendicular to it, either side of the cross-section.
fn random_hit(rng: &mut Pcg32, radius: f32) -> YarnHit {
    let t = rng.sphere();
    let nref = (rng.sphere() - t * t.dot(rng.sphere())).normalize();
    let nref = (nref - t * t.dot(nref)).normalize();
    let lat = nref.cross(t);
    let s = rng.range(-0.999, 0.999);
    let front = rng.f32() < 0.8;
    let c = (1.0 - s * s).sqrt();
    YarnHit {
        family: if rng.f32() < 0.5 {
            YarnFamily::Warp
        } else {
            YarnFamily::Weft
        },
        yarn_id: rng.next_u32() as i64 - (1 << 31),
        cell: (0, 0),
        uv: Vec2::ZERO,
        s,
        psi: if front {
            s.asin()
        } else {
            std::f32::consts::PI - s.asin()
        },
        l: rng.f32() as f64 * 2000.0 * radius as f64,
        centre_height: 0.0,
        depth: 0.0,
        tangent: t,
        ref_normal: nref,
        lateral: lat,
        normal: lat * s + nref * if front { c } else { -c },
        radius,
        other_present: false,
        s_other: 0.0,
        radius_other: radius,
    }
}

fn params(k: usize, rng: &mut Pcg32) -> FibreParams {
    let fibres = match k % 3 {
        0 => Generator::Ring {
            count: 10 + rng.next_u32() % 60,
            radius: None,
            jitter: rng.f32(),
            seed: rng.next_u32() as u64,
        },
        1 => Generator::DartThrowing {
            count: 30 + rng.next_u32() % 100,
            packing: rng.range(0.15, 0.4),
            seed: rng.next_u32() as u64,
        },
        _ => Generator::Density {
            count: 20 + rng.next_u32() % 40,
            fibre_radius: 0.08,
            epsilon: 0.5 * rng.f32(),
            beta: 2.0 * rng.f32(),
            seed: rng.next_u32() as u64,
        },
    };
    FibreParams {
        plies: Generator::Ring {
            count: 1 + rng.next_u32() % 5,
            radius: None,
            jitter: 0.0,
            seed: 1,
        },
        fibres,
        ply_twist_r: rng.range(-4.0, 4.0),
        fibre_twist_r: rng.range(-4.0, 4.0),
        resolution: 200 + rng.next_u32() % 1800,
        ao_rays: 16,
        seed: rng.next_u32() as u64,
        ..FibreParams::default()
    }
}

fn angle(a: Vec3, b: Vec3) -> f32 {
    a.cross(b).length().atan2(a.dot(b))
}

#[test]
fn fast_lookup_agrees_with_the_literal_transcription() {
    let mut rng = Pcg32::new(11, 5);
    let (mut all, mut flips, mut worst_ok) = (Vec::new(), 0usize, 0.0f32);
    let (mut worst_orth, mut worst_ao) = (0.0f32, 0.0f32);
    let mut total = 0usize;
    for k in 0..12 {
        let p = params(k, &mut rng);
        let det = FibreDetail::new(&p).unwrap();
        let radius = [0.004f32, 0.05, 1.0][k % 3];
        for _ in 0..4000 {
            let hit = random_hit(&mut rng, radius);
            let fast = det.lookup_f32(&hit);
            let refr = det.lookup_reference(&hit);
            let f = fast.frame;
            // The fast frame is orthonormal and right-handed without renormalisation.
            let orth = [
                (f.n.length() - 1.0).abs(),
                (f.b.length() - 1.0).abs(),
                f.n.dot(f.b).abs(),
                (f.t - f.b.cross(f.n)).length(),
            ]
            .into_iter()
            .fold(0.0f32, f32::max);
            worst_orth = worst_orth.max(orth);
            let a = angle(f.n, refr.frame.n).max(angle(f.b, refr.frame.b));
            total += 1;
            if fast.ply != refr.ply || a > 1e-3 {
                flips += 1;
            } else {
                worst_ok = worst_ok.max(a);
                worst_ao = worst_ao
                    .max((fast.ao_ply - refr.ao_ply).abs())
                    .max((fast.ao_fibre - refr.ao_fibre).abs());
            }
            all.push(a);
        }
    }
    all.sort_by(f32::total_cmp);
    let n = all.len();
    eprintln!(
        "fast vs reference over {total} hits: median {:.2e}, p99 {:.2e}, max outside flips \
         {worst_ok:.2e} rad; {flips} discrete flips; frame orthonormality error {worst_orth:.2e}; \
         AO max difference {worst_ao:.2e}",
        all[n / 2],
        all[n * 99 / 100]
    );
    assert!(all[n / 2] < 2e-5, "median {}", all[n / 2]);
    assert!(all[n * 99 / 100] < 5e-4, "p99 {}", all[n * 99 / 100]);
    assert!(
        (flips as f64) < 0.01 * total as f64,
        "{flips} flips of {total}"
    );
    assert!(worst_ok < 1e-3);
    assert!(worst_orth < 1e-5, "{worst_orth}");
    // AO is linear in the texture coordinate with slopes up to one AO unit per texel: a
    // coordinate difference of 1e-5 turns at 2000 texels moves it by ≤ 0.02.
    assert!(worst_ao < 0.02, "{worst_ao}");
}

#[test]
fn precision_setting_selects_the_textures_lookup_reads() {
    let mut rng = Pcg32::new(2, 9);
    let base = FibreParams::default();
    let q = FibreDetail::new(&base).unwrap();
    let f = FibreDetail::new(&FibreParams {
        precision: TexturePrecision::F32,
        ..base
    })
    .unwrap();
    let coarse = FibreDetail::new(&FibreParams {
        precision: TexturePrecision::Quantised {
            delta_bits: 4,
            ao_bits: 2,
        },
        ..base
    })
    .unwrap();
    let (mut coarse_err, mut fine_err) = (0.0f64, 0.0f64);
    for _ in 0..2000 {
        let hit = random_hit(&mut rng, 0.05);
        assert_eq!(q.lookup(&hit), q.lookup_quantised(&hit));
        assert_eq!(f.lookup(&hit), f.lookup_f32(&hit));
        assert_eq!(f.lookup(&hit), q.lookup_f32(&hit));
        // 4-bit δ: steps of π/7 at the yarn level, so the normal moves by up to π/14.
        let c = coarse.lookup(&hit);
        let r = f.lookup(&hit);
        coarse_err += angle(c.frame.n, r.frame.n) as f64;
        fine_err += angle(q.lookup(&hit).frame.n, r.frame.n) as f64;
    }
    eprintln!(
        "mean normal angle to f32: 16-bit {:.2e}, 4-bit {:.2e} rad",
        fine_err / 2000.0,
        coarse_err / 2000.0
    );
    assert!(coarse_err > 50.0 * fine_err);
    // Storage: the f32 textures are 5× the quantised ones (20 vs 4 bytes a texel).
    assert!(f.storage_bytes() > 4 * q.storage_bytes());
    assert_eq!(coarse.storage_bytes(), q.storage_bytes());
    for bits in [(1u8, 8u8), (17, 8), (16, 0), (16, 9)] {
        let bad = FibreParams {
            precision: TexturePrecision::Quantised {
                delta_bits: bits.0,
                ao_bits: bits.1,
            },
            ..base
        };
        assert!(FibreDetail::new(&bad).is_err(), "{bits:?}");
    }
    // The AO model is part of the parameters too (geometric AO, the default, is tested in
    // fibre_ao.rs): the code's AO bakes differently.
    let g = FibreDetail::new(&FibreParams {
        ao: AoModel::Code,
        ..base
    })
    .unwrap();
    assert_ne!(g.baked.0.ao, q.baked.0.ao);
}

#[test]
fn malformed_bakes_are_rejected_not_panicked_on() {
    use crate::fibre::texture::Texture1D;
    use crate::fibre::texture::TextureF32;
    use crate::fibre::xsection::CrossSection;
    let cs = CrossSection::generate(&Generator::Ring {
        count: 3,
        radius: None,
        jitter: 0.0,
        seed: 0,
    })
    .unwrap();
    let good = cs.bake(64, 8, 1).unwrap();
    assert!(Texture1D::from_baked(&good).is_ok() && TextureF32::from_baked(&good).is_ok());
    let mut bad_index = good.clone();
    bad_index.index[5] = 3; // only circles 0..=2 exist
    let mut short = good.clone();
    short.ao.pop();
    for b in [&bad_index, &short] {
        assert!(Texture1D::from_baked(b).is_err());
        assert!(TextureF32::from_baked(b).is_err());
    }
    // A valid quantised texture reproduces the f32 bake's δ to half a 16-bit step.
    let q = Texture1D::from_baked(&good).unwrap();
    for j in 0..64 {
        let theta = std::f32::consts::TAU * j as f32 / 64.0;
        let d = (q.lookup(theta).delta - good.delta[j]).abs();
        assert!(
            d <= 0.5 * std::f32::consts::PI / 32767.0 + 1e-6,
            "texel {j}: {d}"
        );
    }
}

/// The lane-parallel `sin_cos_turns2` and the comparison-based `atan2_turns_finite` the lookup
/// uses are the scalar functions bit for bit (same IEEE operations in the same order), so the
/// lookup's speed-up from them changes no output.
#[test]
fn paired_sin_cos_and_finite_atan2_are_bit_identical_to_the_scalar_forms() {
    let mut rng = Pcg32::new(21, 4);
    let mut ts: Vec<f32> = (0..20_000).map(|_| rng.range(-1.0, 1.0)).collect();
    ts.extend([
        0.0, -0.0, 0.125, -0.125, 0.25, 0.375, 0.5, -0.5, 1.0, -1.0, 1e-7, -3e-9,
    ]);
    for w in ts.windows(2) {
        let (a, b) = sin_cos_turns2(w[0], w[1]);
        let (x, y) = (sin_cos_turns(w[0]), sin_cos_turns(w[1]));
        let bits = |p: (f32, f32)| (p.0.to_bits(), p.1.to_bits());
        assert_eq!((bits(a), bits(b)), (bits(x), bits(y)), "{} {}", w[0], w[1]);
    }
    let specials = [0.0f32, -0.0, 1.0, -1.0, 0.414_213_57, 1e-30, -1e-38, 3e7];
    let mut pairs: Vec<(f32, f32)> = (0..20_000)
        .map(|_| {
            let (y, x) = (rng.range(-2.0, 2.0), rng.range(-2.0, 2.0));
            (y * 10f32.powi((rng.next_u32() % 5) as i32 - 2), x)
        })
        .collect();
    for &a in &specials {
        for &b in &specials {
            pairs.push((a, b));
        }
    }
    for (y, x) in pairs {
        assert_eq!(
            atan2_turns_finite(y, x).to_bits(),
            atan2_turns(y, x).to_bits(),
            "atan2({y}, {x})"
        );
    }
}

/// The lookup takes the cylinder normal in the yarn basis as `(sin ψ, cos ψ, 0)` instead of
/// projecting `hit.normal` (docs/model.md §1: ψ is the normal's angle in the cross-section). This
/// holds for the hits of the real pattern mapping to a few ulps; the test fails if the mapping's
/// `normal` and `psi` ever drift apart. Its effect on the frame is bounded by
/// `fast_lookup_agrees_with_the_literal_transcription` (the reference projects `hit.normal`).
#[test]
fn mapped_normals_lie_at_psi_in_the_yarn_basis() {
    let mut rng = Pcg32::new(8, 1);
    let mut worst = 0.0f32;
    let mut n = 0;
    for pattern in [
        WeavePattern::plain(),
        WeavePattern::satin(5, 2, Face::Warp).unwrap(),
    ] {
        let geo = WeaveGeometry::new(WeaveParams::new(pattern, 16.0, 16.0)).unwrap();
        while n < 4000 {
            let p = MeshPoint::flat(rng.vec2(), 1.0, 1.0);
            let (e, a) = (rng.range(0.3, 1.5), rng.range(0.0, std::f32::consts::TAU));
            let wo = Vec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin());
            if let PatternResult::Yarn(h) = geo.map(&p, wo) {
                let (s, c) = h.psi.sin_cos();
                let at_psi = h.lateral * s + h.ref_normal * c;
                worst = worst.max((at_psi - h.normal).length());
                n += 1;
            }
        }
        n = 0;
    }
    eprintln!("mapped hits: |normal − n(ψ)| up to {worst:e}");
    assert!(worst < 2e-6, "|normal − n(ψ)| up to {worst:e}");
}

/// Time per call of the lookup and its parts, in one process (the per-call cost that the fibre
/// bench of the workspace sees only as a difference of `resolve` times): the fast lookup on the
/// quantised and the `f32` textures, the literal transcription, the smooth frame used when
/// detail is off, and one texture fetch. Ignored: a measurement, not a check.
/// `cargo test -p woven-core --release lookup_timing -- --ignored --nocapture`
#[test]
#[ignore]
fn lookup_timing() {
    use crate::fibre::detail::yarn_frame;
    use crate::fibre::texture::{TexelFetch, Texture1D, TextureF32};
    use std::hint::black_box;
    use std::time::Instant;
    let geo = WeaveGeometry::new(WeaveParams::new(WeavePattern::plain(), 16.0, 16.0)).unwrap();
    let mut rng = Pcg32::new(17, 3);
    let mut hits = Vec::new();
    while hits.len() < 1024 {
        let p = MeshPoint::flat(rng.vec2(), 1.0, 1.0);
        let (e, a) = (0.3 + 1.2 * rng.f32(), core::f32::consts::TAU * rng.f32());
        let wo = Vec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin());
        if let crate::weave::hit::PatternResult::Yarn(h) = geo.map(&p, wo) {
            hits.push(h);
        }
    }
    let det = FibreDetail::new(&FibreParams::default()).unwrap();
    let (tq, tf) = (
        Texture1D::from_baked(&det.baked.1).unwrap(),
        TextureF32::from_baked(&det.baked.1).unwrap(),
    );
    let turns: Vec<f32> = (0..1024).map(|_| rng.f32()).collect();
    let time = |name: &str, f: &dyn Fn(usize)| {
        let rounds = 200;
        let t0 = Instant::now();
        for _ in 0..rounds {
            for k in 0..1024 {
                f(k);
            }
        }
        let ns = t0.elapsed().as_nanos() as f64 / (rounds * 1024) as f64;
        eprintln!("{name:>18}: {ns:6.1} ns per call");
    };
    time("lookup_quantised", &|k| {
        black_box(det.lookup_quantised(black_box(&hits[k])));
    });
    time("lookup_f32", &|k| {
        black_box(det.lookup_f32(black_box(&hits[k])));
    });
    time("lookup_reference", &|k| {
        black_box(det.lookup_reference(black_box(&hits[k])));
    });
    time("detail_off", &|k| {
        black_box(yarn_frame(black_box(&hits[k])));
    });
    time("fetch_quantised", &|k| {
        black_box(tq.fetch(black_box(turns[k])));
    });
    time("fetch_f32", &|k| {
        black_box(tf.fetch(black_box(turns[k])));
    });
}
