//! The whole BYSDF at points produced by `WovenMaterial::resolve` through the harness
//! (docs/model.md §5, §10.3): ≥ 100 configurations with random parameters in range, random UVs
//! (warps, wefts, near yarn edges), `wo` from normal to grazing on both sides, fibre detail on
//! and off, both combination modes; white furnace over random parameters in the default
//! (normalised) mode.

use crate::bsdf::Bsdf;
use crate::bsdf::BsdfSample;
use crate::bysdf::params::CombineMode;
use crate::bysdf::params::YarnAppearance;
use crate::fibre::detail::FibreParams;
use crate::fibre::xsection::Generator;
use crate::frame::Frame;
use crate::testing::ChiSquareConfig;
use crate::testing::FurnaceConfig;
use crate::testing::Pcg32;
use crate::testing::chi_square;
use crate::testing::furnace;
use crate::testing::reciprocity;
use crate::weave::hit::MeshPoint;
use crate::weave::hit::YarnFamily;
use crate::weave::pattern::Face;
use crate::weave::pattern::WeavePattern;
use crate::woven::material::WovenMaterial;
use crate::woven::params::WovenParams;
use crate::woven::yarn_point::Resolved;
use crate::woven::yarn_point::YarnPoint;
use glam::{Vec2, Vec3};

const GROUPS: usize = 4;
const MATERIALS_PER_GROUP: usize = 6;
const POINTS_PER_MATERIAL: usize = 5;
/// Chi-square tests in this file (Šidák): 4 × 6 × 5 = 120.
const TESTS: usize = GROUPS * MATERIALS_PER_GROUP * POINTS_PER_MATERIAL;

fn colour(rng: &mut Pcg32, white: bool) -> Vec3 {
    if white {
        Vec3::ONE
    } else {
        Vec3::new(rng.f32(), rng.f32(), rng.f32())
    }
}

fn random_appearance(rng: &mut Pcg32, white: bool) -> YarnAppearance {
    YarnAppearance {
        eta: rng.range(1.0, 3.0),
        spec_colour: colour(rng, white),
        spec_roughness: Vec2::new(rng.range(0.05, 1.0), rng.range(0.05, 1.0)),
        trans_colour: colour(rng, white),
        trans_roughness: rng.range(0.05, 1.0),
        body_reflection: colour(rng, white),
        body_transmission: colour(rng, white),
        m_r: rng.f32(),
        beta: rng.f32(),
        sigma_spec_r: if white { 0.0 } else { rng.range(0.0, 20.0) },
        sigma_body_r: if white { 0.0 } else { rng.range(0.0, 3.0) },
        ao_floor_ply: if white { 1.0 } else { rng.f32() },
        ao_floor_fibre: if white { 1.0 } else { rng.f32() },
    }
}

// `..default()` keeps the fields this test does not vary at their defaults.
#[allow(clippy::needless_update)]
fn random_fibre(rng: &mut Pcg32) -> FibreParams {
    let fibres = match rng.next_u32() % 3 {
        0 => Generator::Ring {
            count: 10 + rng.next_u32() % 40,
            radius: None,
            jitter: rng.f32(),
            seed: rng.next_u32() as u64,
        },
        1 => Generator::Density {
            count: 20 + rng.next_u32() % 30,
            fibre_radius: 0.08,
            epsilon: 0.5 * rng.f32(),
            beta: 2.0 * rng.f32(),
            seed: rng.next_u32() as u64,
        },
        _ => Generator::DartThrowing {
            count: 20 + rng.next_u32() % 40,
            packing: rng.range(0.1, 0.4),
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
        ply_twist_r: rng.range(-3.0, 3.0),
        fibre_twist_r: rng.range(-3.0, 3.0),
        resolution: 200 + rng.next_u32() % 800,
        ao_rays: 32,
        seed: rng.next_u32() as u64,
        ..FibreParams::default()
    }
}

fn random_material(rng: &mut Pcg32, white: bool, mode: CombineMode) -> WovenMaterial {
    let pattern = match rng.next_u32() % 4 {
        0 => WeavePattern::plain(),
        1 => WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(),
        2 => WeavePattern::satin(5, 2, Face::Weft).unwrap(),
        _ => WeavePattern::basket(2).unwrap(),
    };
    let mut p = WovenParams::new(pattern, 3.0, 3.0);
    p.weave.radius_warp = rng.range(0.3, 0.5);
    p.weave.radius_weft = rng.range(0.3, 0.5);
    p.warp.appearance = random_appearance(rng, white);
    p.weft.appearance = random_appearance(rng, white);
    p.warp.fibre = random_fibre(rng);
    p.weft.fibre = random_fibre(rng);
    p.fibre_detail = rng.f32() < 0.7;
    p.multiple_scattering = rng.f32() < 0.5;
    p.combine = mode;
    WovenMaterial::new(p).expect("parameters in range")
}

fn random_wo(rng: &mut Pcg32, k: usize) -> Vec3 {
    let c = match k % 5 {
        0 => 0.05,
        1 => 0.999,
        _ => rng.range(0.05, 1.0),
    };
    let c = if rng.f32() < 0.3 { -c } else { c };
    let s = (1.0 - c * c).sqrt();
    let phi = rng.range(0.0, std::f32::consts::TAU);
    Vec3::new(s * phi.cos(), s * phi.sin(), c)
}

/// A yarn point at a random UV (half of them pushed towards a band edge).
fn random_point<'a>(m: &'a WovenMaterial, rng: &mut Pcg32, wo: Vec3) -> (YarnPoint<'a>, MeshPoint) {
    loop {
        let mut uv = rng.vec2();
        if rng.f32() < 0.5 {
            // Near the edge of a warp band (rows along V) and of a weft band (columns along U).
            let g = m.geometry().pattern();
            let (cu, cv) = (3.0 * g.width() as f32, 3.0 * g.height() as f32);
            let (rw, rf) = (
                m.geometry().params().radius_warp,
                m.geometry().params().radius_weft,
            );
            // Offset from the band centre: 90–100 % of the yarn radius (|s| ∈ [0.9, 1]).
            let edge = |x: f32, cells: f32, radius: f32, r: f32| {
                let band = (x * cells).floor();
                let off = radius * (0.9 + 0.1 * (2.0 * r - 1.0).abs());
                (band + 0.5 + if r < 0.5 { off } else { -off }) / cells
            };
            uv = Vec2::new(edge(uv.x, cu, rf, rng.f32()), edge(uv.y, cv, rw, rng.f32()));
        }
        let p = MeshPoint::flat(uv, 1.0, 1.0);
        if let Resolved::Yarn(y) = m.resolve(&p, wo) {
            return (y, p);
        }
    }
}

/// The yarn point seen in its own fibre frame: `eval` carries `|cos|` against the fibre normal
/// (the BYSDF's shading normal), so reciprocity is tested on `eval / |wi_z|` in that frame.
struct InFibreFrame<'a> {
    y: YarnPoint<'a>,
    f: Frame,
}

impl Bsdf for InFibreFrame<'_> {
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.y.eval(self.f.to_world(wo), self.f.to_world(wi))
    }
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.y.pdf(self.f.to_world(wo), self.f.to_world(wi))
    }
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        let s = self.y.sample(self.f.to_world(wo), uc, u)?;
        Some(BsdfSample {
            wi: self.f.to_local(s.wi),
            ..s
        })
    }
}

#[derive(Default, Debug)]
struct Coverage {
    warp: usize,
    weft: usize,
    edge: usize,
    back_wo: usize,
    flipped_fibre: usize,
    detail: usize,
}

fn run_group(group: usize, mode: CombineMode) -> Coverage {
    let mut rng = Pcg32::new(500 + group as u64, 3);
    let mut cov = Coverage::default();
    for mi in 0..MATERIALS_PER_GROUP {
        let m = random_material(&mut rng, false, mode);
        for k in 0..POINTS_PER_MATERIAL {
            let idx = (group * MATERIALS_PER_GROUP + mi) * POINTS_PER_MATERIAL + k;
            let wo = random_wo(&mut rng, k);
            let (y, p) = random_point(&m, &mut rng, wo);
            match y.family() {
                YarnFamily::Warp => cov.warp += 1,
                YarnFamily::Weft => cov.weft += 1,
            }
            cov.edge += (y.s().abs() > 0.9) as usize;
            cov.back_wo += (wo.dot(p.ng) < 0.0) as usize;
            cov.flipped_fibre += ((y.frame().n.dot(p.ng) > 0.0) != (wo.dot(p.ng) > 0.0)) as usize;
            cov.detail += (y.ao() < 1.0) as usize;
            let cfg = ChiSquareConfig {
                samples: if k == 0 { 1_000_000 } else { 200_000 },
                tests: TESTS,
                seed: idx as u64,
                ..ChiSquareConfig::default()
            };
            let r = chi_square(&y, wo, &cfg);
            assert!(r.passed(), "config {idx}: {:?}\n{r}", y.hit());
            let f = furnace(
                &y,
                wo,
                &FurnaceConfig {
                    samples: 40_000,
                    seed: idx as u64,
                    ..FurnaceConfig::default()
                },
            );
            assert!(f.pdf_integral_ok() && f.consistent(), "config {idx}:\n{f}");
            if mode == CombineMode::Normalized {
                assert!(f.energy_ok(), "config {idx}:\n{f}");
            }
            let rr = reciprocity(&InFibreFrame { y, f: y.frame() }, 400, idx as u64, 2e-3);
            assert!(rr.passed(), "config {idx}:\n{rr}");
        }
    }
    eprintln!("group {group} ({mode:?}): {cov:?}");
    cov
}

/// Every group must have covered warps, wefts, yarn edges, back-side views and fibre normals
/// facing away from the viewer's side.
fn check_coverage(c: &Coverage) {
    assert!(
        c.warp > 0 && c.weft > 0 && c.edge >= 3 && c.back_wo > 0 && c.flipped_fibre > 0,
        "{c:?}"
    );
}

#[test]
fn bysdf_group_0_normalized() {
    check_coverage(&run_group(0, CombineMode::Normalized));
}

#[test]
fn bysdf_group_1_normalized() {
    check_coverage(&run_group(1, CombineMode::Normalized));
}

#[test]
fn bysdf_group_2_normalized() {
    check_coverage(&run_group(2, CombineMode::Normalized));
}

#[test]
fn bysdf_group_3_additive() {
    check_coverage(&run_group(3, CombineMode::Additive));
}

/// White furnace (docs/model.md §10.3 (v)): colours 1, τ = 1, AO 1, normalised mode, random
/// roughnesses, η, β, m_r; 1000 random `wo` in total over 50 materials.
#[test]
fn white_furnace_normalized_random_parameters() {
    let mut rng = Pcg32::new(99, 4);
    let mut worst = 0.0f64;
    for mi in 0..50 {
        let m = random_material(&mut rng, true, CombineMode::Normalized);
        for k in 0..20 {
            let wo = random_wo(&mut rng, k);
            let (y, _) = random_point(&m, &mut rng, wo);
            let f = furnace(
                &y,
                wo,
                &FurnaceConfig {
                    samples: 20_000,
                    seed: (mi * 100 + k) as u64,
                    cos_bins: 8,
                    phi_bins: 16,
                },
            );
            assert!(f.energy_ok(), "material {mi}, wo {k}:\n{f}");
            worst = worst.max(f.mean_weight[0]);
        }
    }
    eprintln!("white furnace: max albedo {worst:.4}");
}
