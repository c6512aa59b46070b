//! Ply and fibre detail (docs/model.md §4, §10.3): bake periodicity and coverage, twist against an
//! explicitly rotated cross-section, quantisation error and storage.

use crate::bysdf::family::FamilyLobes;
use crate::bysdf::params::CombineMode;
use crate::bysdf::params::YarnAppearance;
use crate::bysdf::yarn::YarnBsdf;
use crate::fibre::detail::FibreDetail;
use crate::fibre::detail::FibreParams;
use crate::fibre::detail::yarn_offset;
use crate::fibre::xsection::CrossSection;
use crate::fibre::xsection::Generator;
use crate::fibre::xsection::psi_angle;
use crate::fibre::xsection::wrap_pi;
use crate::testing::FurnaceConfig;
use crate::testing::Pcg32;
use crate::testing::furnace;
use crate::weave::hit::YarnFamily;
use crate::weave::hit::YarnHit;
use crate::weave::pattern::WeavePattern;
use crate::woven::material::WovenMaterial;
use crate::woven::params::WovenParams;
use glam::{Vec2, Vec3};

fn ring(count: u32) -> CrossSection {
    CrossSection::generate(&Generator::Ring {
        count,
        radius: None,
        jitter: 0.0,
        seed: 0,
    })
    .unwrap()
}

#[test]
fn ring_bake_is_periodic_with_the_ring() {
    let n_tex = 1200;
    for count in [2u32, 3, 5, 40] {
        let b = ring(count).bake(n_tex, 64, 1).unwrap();
        let shift = n_tex / count as usize;
        let mut worst = 0.0f32;
        for j in 0..n_tex {
            let k = (j + shift) % n_tex;
            let prev = (j + n_tex - 1) % n_tex;
            let next = (j + 1) % n_tex;
            if b.index[prev] != b.index[j] || b.index[next] != b.index[j] {
                continue; // a ply/fibre boundary: ties between two circles
            }
            worst = worst.max(wrap_pi(b.delta[k] - b.delta[j]).abs());
            assert_eq!(
                b.index[k] as u32,
                (b.index[j] as u32 + 1) % count,
                "count {count}, texel {j}"
            );
        }
        assert!(worst < 1e-3, "count {count}: delta not periodic, {worst}");
    }
}

#[test]
fn every_texel_hits_a_circle_or_uses_the_fallback() {
    let sections = [
        ring(2),
        ring(3),
        ring(40),
        CrossSection::generate(&Generator::DartThrowing {
            count: 60,
            packing: 0.2,
            seed: 4,
        })
        .unwrap(),
        CrossSection::generate(&Generator::Density {
            count: 40,
            fibre_radius: 0.07,
            epsilon: 0.5,
            beta: 0.5,
            seed: 9,
        })
        .unwrap(),
    ];
    for (k, cs) in sections.iter().enumerate() {
        let n = 1000;
        let mut fallbacks = 0;
        for j in 0..n {
            let psi = std::f32::consts::TAU * j as f32 / n as f32;
            let (i, normal, q, fb) = cs.radial_hit(psi);
            let c = cs.circles()[i];
            // The recorded point is on the circle, the normal is its outward unit normal.
            assert!(
                (q.distance(c.centre) - c.radius).abs() < 1e-4,
                "section {k}, texel {j}"
            );
            assert!((normal.length() - 1.0).abs() < 1e-4);
            assert!((c.centre + normal * c.radius).distance(q) < 1e-4);
            if fb {
                fallbacks += 1;
            } else {
                // A true hit lies on the inward radial ray, inside the unit disk.
                let o = Vec2::new(psi.sin(), psi.cos());
                assert!(q.length() <= 1.0 + 1e-5 && o.perp_dot(q).abs() < 1e-4);
            }
        }
        let b = cs.bake(n, 32, 2).unwrap();
        assert_eq!(b.fallback_texels, fallbacks);
        assert!(b.ao.iter().all(|a| (0.0..=1.0).contains(a)));
        if k < 3 {
            assert!(
                fallbacks <= n / 100,
                "ring {k}: {fallbacks} fallback texels"
            );
        }
        eprintln!("section {k}: {fallbacks} fallback texels of {n}");
    }
}

fn synthetic_hit(s: f32, l: f64, id: i64) -> YarnHit {
    let t = Vec3::X;
    let nref = Vec3::Z;
    let lat = nref.cross(t);
    YarnHit {
        family: YarnFamily::Warp,
        yarn_id: id,
        cell: (0, 0),
        uv: Vec2::ZERO,
        s,
        psi: s.asin(),
        l,
        centre_height: 0.0,
        depth: 0.0,
        tangent: t,
        ref_normal: nref,
        lateral: lat,
        normal: lat * s + nref * (1.0 - s * s).sqrt(),
        radius: 1.0,
        other_present: false,
        s_other: 0.0,
        radius_other: 1.0,
    }
}

/// Rotating the cross-section by `k_p l + φ_yarn` and intersecting it explicitly at `ψ` gives the
/// normal the twisted texture lookup gives (docs/model.md §10.3 "twist"), with a negligible helix
/// tilt (`k_p R = 0.01`) and a single-circle ply texture (no fibre perturbation).
#[test]
fn twisted_lookup_matches_explicitly_rotated_cross_section() {
    let kpr = 0.01f32;
    let params = FibreParams {
        plies: Generator::Ring {
            count: 3,
            radius: Some(0.45),
            jitter: 0.0,
            seed: 0,
        },
        fibres: Generator::Ring {
            count: 1,
            radius: None,
            jitter: 0.0,
            seed: 0,
        },
        ply_twist_r: kpr,
        fibre_twist_r: 0.0,
        resolution: 1000,
        ao_rays: 0,
        seed: 0,
        ..FibreParams::default()
    };
    let det = FibreDetail::new(&params).unwrap();
    let cs = CrossSection::generate(&params.plies).unwrap();
    let mut rng = Pcg32::new(8, 8);
    let (mut compared, mut worst) = (0, 0.0f32);
    for _ in 0..2000 {
        let s = rng.range(-0.95, 0.95);
        let l = rng.range(0.0, 400.0) as f64;
        let id = (rng.next_u32() % 1000) as i64;
        let hit = synthetic_hit(s, l, id);
        let rot = (kpr as f64 * l + yarn_offset(YarnFamily::Warp, id)) as f32;
        // Explicit: circles rotated by +rot in the ψ sense, hit at ψ.
        let rotated = CrossSection::from_circles(
            cs.circles()
                .iter()
                .map(|c| {
                    let a = psi_angle(c.centre) + rot;
                    let mut c2 = *c;
                    c2.centre = Vec2::new(a.sin(), a.cos()) * c.centre.length();
                    c2
                })
                .collect(),
        )
        .unwrap();
        let (i, n2, _, fb) = rotated.radial_hit(hit.psi);
        // Skip texels next to a ply boundary (the texture interpolates across it).
        let (i_prev, ..) = rotated.radial_hit(hit.psi - 0.02);
        let (i_next, ..) = rotated.radial_hit(hit.psi + 0.02);
        if fb || i_prev != i || i_next != i {
            continue;
        }
        let explicit = hit.lateral * n2.x + hit.ref_normal * n2.y;
        let got = det.lookup(&hit).frame.n;
        let angle = got.dot(explicit).clamp(-1.0, 1.0).acos();
        if angle > 0.1 && worst < 0.1 {
            eprintln!(
                "s {s} l {l} id {id} rot {rot} psi {} got {got:?} explicit {explicit:?} i {i} tex {:?}",
                hit.psi,
                det.lookup(&hit)
            );
        }
        worst = worst.max(angle);
        compared += 1;
    }
    eprintln!("twist: {compared} points, max normal angle {worst:.2e} rad");
    assert!(compared > 1000);
    assert!(worst < 0.02, "max normal angle {worst}");
}

#[test]
fn quantised_textures_are_small_and_change_nothing_that_matters() {
    // Storage: both families' textures at the default 1000 texels.
    let m = WovenMaterial::new(WovenParams::new(WeavePattern::plain(), 4.0, 4.0)).unwrap();
    let bytes = m.texture_bytes();
    eprintln!("texture storage per material: {bytes} bytes");
    assert!(bytes <= 20 * 1024, "{bytes} bytes");

    let det = FibreDetail::new(&FibreParams::default()).unwrap();
    let mut rng = Pcg32::new(3, 3);
    let n = 20_000;
    let mut angles: Vec<f32> = (0..n)
        .map(|_| {
            let hit = synthetic_hit(rng.range(-1.0, 1.0), rng.range(0.0, 50.0) as f64, 3);
            let a = det.lookup(&hit).frame.n;
            let b = det.lookup_f32(&hit).frame.n;
            a.cross(b).length().atan2(a.dot(b))
        })
        .collect();
    angles.sort_by(f32::total_cmp);
    let mean = angles.iter().map(|&a| a as f64).sum::<f64>() / n as f64;
    let (p50, p90, p99, max) = (
        angles[n / 2],
        angles[n * 9 / 10],
        angles[n * 99 / 100],
        angles[n - 1],
    );
    // The yarn-level δ error (≤ 5e-5 rad) shifts the ply-level lookup angle and is amplified by
    // the slope of the fibre texture (≈ 20×), and near a fibre boundary a lookup can switch
    // fibre, so the tail is larger than the step; all of it is far below the f32 texture's own
    // change from one texel to the next (≈ 0.1 rad for 40 fibres at 1000 texels).
    eprintln!(
        "quantisation: normal angle mean {mean:.2e}, median {p50:.2e}, p90 {p90:.2e}, p99 {p99:.2e}, max {max:.2e} rad"
    );
    assert!(
        p50 < 5e-4 && p90 < 2e-3 && p99 < 0.03 && mean < 1e-3,
        "mean {mean}, p50 {p50}, p99 {p99}"
    );

    // BYSDF albedo with the quantised vs f32 frames, same random numbers: the difference is far
    // below the Monte Carlo noise of 1e5 samples (≤ σ/2; the body sampler point-mirrors samples
    // that cross the geometric plane, so a 1e-3 rad frame change re-routes the few samples near
    // it and the two estimates are not perfectly correlated).
    let app = YarnAppearance {
        body_reflection: Vec3::splat(0.6),
        body_transmission: Vec3::splat(0.6),
        ..YarnAppearance::default()
    };
    let lobes = FamilyLobes::new(&app, CombineMode::Normalized).unwrap();
    for k in 0..5 {
        let hit = synthetic_hit(rng.range(-0.9, 0.9), rng.range(0.0, 50.0) as f64, k);
        let mk = |f| YarnBsdf {
            lobes: &lobes,
            frame: f,
            ng: Vec3::Z,
            tau_s: 0.5,
            tau_b: 0.8,
            ao: 1.0,
        };
        let wo = Vec3::new(0.3, -0.2, 0.93).normalize();
        let cfg = FurnaceConfig {
            samples: 100_000,
            seed: k as u64,
            cos_bins: 8,
            phi_bins: 16,
        };
        let fq = furnace(&mk(det.lookup(&hit).frame), wo, &cfg);
        let ff = furnace(&mk(det.lookup_f32(&hit).frame), wo, &cfg);
        let d = (fq.mean_weight[1] - ff.mean_weight[1]).abs();
        eprintln!(
            "albedo quantised {:.6} vs f32 {:.6} (σ {:.1e})",
            fq.mean_weight[1], ff.mean_weight[1], ff.sigma[1]
        );
        assert!(d <= 0.5 * ff.sigma[1], "Δ albedo {d} vs σ {}", ff.sigma[1]);
    }
}

/// The two-lane `exp_pair` behind `τ_S`, `τ_B` (docs/model.md §6) against `f64` `exp` over its whole
/// range, and `ln_1_2_pair` behind the path factors against the scalar `ln_1_2` bit for bit.
#[test]
fn paired_exp_and_ln_match_their_references() {
    use crate::math::exp_pair;
    use crate::math::ln_1_2;
    use crate::math::ln_1_2_pair;
    let mut rng = Pcg32::new(5, 77);
    let mut worst = 0.0f64;
    let mut xs: Vec<f32> = (0..40_000).map(|_| rng.range(-87.0, 88.0)).collect();
    xs.extend((0..20_000).map(|_| -10.0 * rng.f32()));
    xs.extend([
        0.0,
        -0.0,
        -87.0,
        88.0,
        -1e-8,
        1e-8,
        -0.346_573_6,
        0.346_573_6,
    ]);
    for w in xs.windows(2) {
        let (a, b) = exp_pair(w[0], w[1]);
        for (x, v) in [(w[0], a), (w[1], b)] {
            let e = (x as f64).exp();
            worst = worst.max((v as f64 - e).abs() / e);
        }
    }
    assert!(worst < 3e-7, "exp_pair worst relative error {worst:e}");
    assert_eq!(exp_pair(0.0, 0.0), (1.0, 1.0));
    // Clamped outside [−87, 88]: finite, positive, no panic.
    let (lo, hi) = exp_pair(-1e30, 1e30);
    assert!(lo > 0.0 && lo < 1e-37 && hi.is_finite() && hi > 1e38);
    let mut ys: Vec<f32> = (0..20_000).map(|_| rng.range(0.5, 2.5)).collect();
    ys.extend([1.0, 2.0, 1.5, 0.0, 3.0, -1.0]);
    for w in ys.windows(2) {
        let (a, b) = ln_1_2_pair(w[0], w[1]);
        assert_eq!(
            (a.to_bits(), b.to_bits()),
            (ln_1_2(w[0]).to_bits(), ln_1_2(w[1]).to_bits()),
            "{} {}",
            w[0],
            w[1]
        );
    }
}
