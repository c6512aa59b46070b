//! A woven material's reflectance and transmittance at normal view, per yarn family, by a
//! deterministic quadrature over one pattern repeat (docs/model.md §13).
//!
//! **What is measured.** The cloth lies flat (`dP/dU`, `dP/dV` along `x`, `y` with equal
//! lengths, `n_g = z`) under uniform white light and is seen straight on (`wo = +z`). For each
//! family, over the part of one pattern repeat where that family is seen (gaps excluded):
//!
//! ```text
//! R_f = ⟨ ∫_{wi_z > 0} f(wo, wi) |cos θ_i| V(wi) dwi ⟩_f,    T_f = ⟨ ∫_{wi_z < 0} f |cos θ_i| dwi ⟩_f
//! ```
//!
//! the directional-hemispherical reflectance (every lobe, AO and the inter-yarn shadowing `V`
//! included: what a camera sees of the family under a white sky with a black backing) and the
//! diffuse transmittance (light through the yarns; what passes the gaps unchanged is not in it).
//! `⟨·⟩_f` is the mean over the repeat's area where family `f` is hit.
//!
//! **The quadrature.** [`POINTS`] positions of a 2D Roberts (R₂) sequence over the repeat; at
//! each yarn point, [`DIRECTIONS`] directions, half drawn from the BYSDF's own sampling and half
//! from a cosine distribution over the whole sphere, weighted by the two-technique balance
//! heuristic (so every lobe is covered whatever the albedo the proposal was built with); the
//! sample numbers come from a 3D Roberts sequence. All of it is fixed, so the result is a smooth
//! deterministic function of the body albedos: [`Quadrature::eval`] re-evaluates the stored
//! directions with other lobes, which is what the colour solve (`colour`) iterates on.

use super::material::WovenMaterial;
use super::yarn_point::Resolved;
use crate::bsdf::Bsdf;
use crate::bysdf::family::FamilyLobes;
use crate::bysdf::yarn::YarnBsdf;
use crate::frame::Frame;
use crate::math::INV_PI;
use crate::sampling::{open_unit_square, sample_cosine_hemisphere};
use crate::weave::hit::{MeshPoint, YarnFamily};
use alloc::vec::Vec;
use glam::{Vec2, Vec3};

/// Positions over the pattern repeat.
pub(crate) const POINTS: u32 = 2048;
/// Directions per yarn point (half BYSDF-sampled, half cosine over the sphere).
pub(crate) const DIRECTIONS: u32 = 32;

/// One family's reflectance and transmittance at normal view (module docs), and the range its
/// body albedo can move the reflectance over.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FamilyReflectance {
    /// Directional-hemispherical reflectance `R_f` per channel (front hemisphere, gaps
    /// excluded, shadowing included).
    pub reflectance: Vec3,
    /// Diffuse transmittance `T_f` per channel (back hemisphere, through the yarns only).
    pub transmittance: Vec3,
    /// Fraction of the pattern repeat where this family is seen from the front (0: the family
    /// is hidden, and every value here is 0).
    pub coverage: f32,
    /// The reachable range of `reflectance`: with the body albedo at 0 and at 1, every other
    /// parameter as built (what a family colour can ask for, `WovenMaterial::colour_fit`).
    pub range: [Vec3; 2],
}

/// One family's `R_f`, `T_f` and coverage from the quadrature.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Measured {
    pub reflectance: Vec3,
    pub transmittance: Vec3,
    pub coverage: f32,
}

/// The per-point part of a yarn point: its BYSDF without the lobes.
#[derive(Clone, Copy, Debug)]
struct PointRecord {
    family: YarnFamily,
    frame: Frame,
    ng: Vec3,
    tau_s: f32,
    tau_b: f32,
    ao: f32,
    /// Index of its first direction in [`Quadrature::dirs`].
    first: u32,
}

/// One direction at a point: `wi` and the factor `V(wi) / (M · p_mix(wi))`.
#[derive(Clone, Copy, Debug)]
struct DirRecord {
    wi: Vec3,
    scale: f32,
}

/// The fixed quadrature of a material (module docs).
#[derive(Clone, Debug)]
pub(crate) struct Quadrature {
    points: Vec<PointRecord>,
    dirs: Vec<DirRecord>,
    /// Points hit per family (warp, weft), of [`POINTS`].
    hits: [u32; 2],
}

/// The `n`-th point of the `d`-dimensional Roberts sequence, component `k` (`0.5` offset).
fn roberts(n: u32, d: usize, k: usize) -> f32 {
    // φ_d: the root of x^(d+1) = x + 1 (d = 2: the plastic number).
    const PHI: [f64; 3] = [
        1.618_033_988_749_895,
        1.324_717_957_244_746,
        1.220_744_084_605_759,
    ];
    let phi = PHI[d - 1];
    let mut a = 1.0f64;
    for _ in 0..=k {
        a /= phi;
    }
    let x = 0.5 + a * n as f64;
    (x - crate::math::f64::floor(x)) as f32
}

fn family_index(f: YarnFamily) -> usize {
    match f {
        YarnFamily::Warp => 0,
        YarnFamily::Weft => 1,
    }
}

impl Quadrature {
    /// Sample the material once: positions, yarn points, directions and their shadowing.
    pub(crate) fn build(m: &WovenMaterial) -> Quadrature {
        let (tiles_u, tiles_v) = m.tiles();
        let wo = Vec3::Z;
        let mut points = Vec::new();
        let mut dirs = Vec::new();
        let mut hits = [0u32; 2];
        let half = DIRECTIONS / 2;
        for i in 0..POINTS {
            let uv = Vec2::new(roberts(i, 2, 0) / tiles_u, roberts(i, 2, 1) / tiles_v);
            let p = MeshPoint::flat(uv, 1.0, 1.0);
            let Resolved::Yarn(y) = m.resolve(&p, wo) else {
                continue;
            };
            let bsdf = y.bsdf;
            hits[family_index(y.family())] += 1;
            let first = dirs.len() as u32;
            for j in 0..DIRECTIONS {
                let n = i * DIRECTIONS + j;
                let (uc, u) = (
                    roberts(n, 3, 0),
                    open_unit_square(Vec2::new(roberts(n, 3, 1), roberts(n, 3, 2))),
                );
                let wi = if j < half {
                    match y.sample(wo, uc, u) {
                        Some(s) if s.wi.is_finite() => s.wi,
                        _ => continue,
                    }
                } else {
                    let w = sample_cosine_hemisphere(u);
                    if uc < 0.5 {
                        w
                    } else {
                        Vec3::new(w.x, w.y, -w.z)
                    }
                };
                if wi.z == 0.0 {
                    continue;
                }
                // Balance heuristic over the two techniques, `half` samples each.
                let p_cos = wi.z.abs() * INV_PI * 0.5;
                let p_mix = 0.5 * (bsdf.pdf(wo, wi) + p_cos);
                if p_mix.is_nan() || p_mix <= 0.0 || !p_mix.is_finite() {
                    continue;
                }
                let vis = if wi.z > 0.0 {
                    m.shadow(&y, &p, wo, wi)
                } else {
                    1.0
                };
                dirs.push(DirRecord {
                    wi,
                    scale: vis / (DIRECTIONS as f32 * p_mix),
                });
            }
            points.push(PointRecord {
                family: y.family(),
                frame: bsdf.frame,
                ng: bsdf.ng,
                tau_s: bsdf.tau_s,
                tau_b: bsdf.tau_b,
                ao: bsdf.ao,
                first,
            });
        }
        Quadrature { points, dirs, hits }
    }

    /// Reflectance and transmittance of both families (warp, weft) with these lobes.
    pub(crate) fn eval(&self, warp: &FamilyLobes, weft: &FamilyLobes) -> [Measured; 2] {
        let wo = Vec3::Z;
        let mut sum = [(Vec3::ZERO, Vec3::ZERO); 2];
        for (k, pr) in self.points.iter().enumerate() {
            let end = self
                .points
                .get(k + 1)
                .map_or(self.dirs.len(), |n| n.first as usize);
            let fi = family_index(pr.family);
            let bsdf = YarnBsdf {
                lobes: if fi == 0 { warp } else { weft },
                frame: pr.frame,
                ng: pr.ng,
                tau_s: pr.tau_s,
                tau_b: pr.tau_b,
                ao: pr.ao,
            };
            for d in &self.dirs[pr.first as usize..end] {
                let f = bsdf.eval(wo, d.wi) * d.scale;
                if d.wi.z > 0.0 {
                    sum[fi].0 += f;
                } else {
                    sum[fi].1 += f;
                }
            }
        }
        core::array::from_fn(|fi| {
            let n = self.hits[fi];
            if n == 0 {
                return Measured {
                    reflectance: Vec3::ZERO,
                    transmittance: Vec3::ZERO,
                    coverage: 0.0,
                };
            }
            Measured {
                reflectance: sum[fi].0 / n as f32,
                transmittance: sum[fi].1 / n as f32,
                coverage: n as f32 / POINTS as f32,
            }
        })
    }
}
