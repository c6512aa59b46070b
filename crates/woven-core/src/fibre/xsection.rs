//! Yarn and ply cross-sections and their 1D textures (paper §4.2; docs/model.md §4.1–§4.3).
//!
//! A [`CrossSection`] is a list of circles in the unit disk (parent strand radius 1; scale only
//! enters through the twist products `r·k`, docs/model.md §4.4). Generators: the KZP*24 ring \[C\],
//! the ZLB16 fibre density \[Z\] and dart throwing with a packing density \[N\]; all deterministic
//! from a seed ([`SplitMix64`], no `rand`). [`CrossSection::bake_with`] casts one inward radial
//! ray per texel from the outer boundary (radius 1) and records the hit circle and the normal
//! perturbation, plus an AO ([`AoModel`]: the code's rescaled AO, or the exact geometric one),
//! into a [`BakedTexture`] (`f32`). Render-time copies implement [`TexelFetch`]:
//! [`Texture1D`], quantised (4 bytes per texel: `delta` as `i16` — fewer bits on request —,
//! circle index `u8`, AO `u8`; the circle phase and centre distance come from a per-circle
//! table), ≈ 4 kB per 1000 texels; and [`TextureF32`], the unquantised reference.

use crate::error::ParamError;
use crate::math::{PI, TAU, atan2, cos, rem_euclid, safe_sqrt, sin, sqrt};
use alloc::vec::Vec;
use glam::Vec2;

use super::hash::SplitMix64;

/// One strand of a cross-section: centre (normalised), radius, phase = `ψ`-angle of the centre
/// (docs/model.md §1: from `+Y` towards `+X`), in `[0, 2π)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Circle {
    /// Centre, `(X, Y)` in units of the parent radius.
    pub centre: Vec2,
    /// Radius, in units of the parent radius.
    pub radius: f32,
    /// `ψ`-angle of the centre.
    pub phase: f32,
}

/// `ψ`-angle of a 2-D vector (`atan2(x, y)`), in `[0, 2π)`.
#[inline]
pub(crate) fn psi_angle(v: Vec2) -> f32 {
    rem_euclid(atan2(v.x, v.y), TAU)
}

/// Wrap an angle to `(−π, π]`.
#[inline]
pub(crate) fn wrap_pi(a: f32) -> f32 {
    let r = rem_euclid(a + PI, TAU) - PI;
    if r <= -PI { r + TAU } else { r }
}

/// How a cross-section's circles are placed (docs/model.md §4.1).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Generator {
    /// `count` circles on a ring, neighbours touching (KZP*24 code \[C\]).
    Ring {
        /// Number of circles, `1..=255` (1: one centred circle of radius 1, no detail).
        count: u32,
        /// Circle radius (fraction of the parent radius); `None`: inscribed,
        /// `sin(π/n) / (1 + sin(π/n))` \[PROP\]. Must satisfy `r0 + ρ ≤ 1`, `r0 = ρ / sin(π/n)`.
        radius: Option<f32>,
        /// Radial jitter `c_i = (r0 − U_i · jitter · 2ρ)(sin φ_i, cos φ_i)`, `[0, 1]` (the code's
        /// fibre ring uses 1; 0 = exact ring).
        jitter: f32,
        /// Seed of the jitter.
        seed: u64,
    },
    /// ZLB16 density `p(R) = (1 − 2ε)((e − e^R)/(e − 1))^β + ε` by rejection, no overlaps \[Z\].
    Density {
        /// Fibres wanted, `1..=255` (fewer if they do not fit in `1000 × count` attempts).
        count: u32,
        /// Fibre radius, `(0, 0.5]`.
        fibre_radius: f32,
        /// `ε ∈ [0, 0.5]` (ZLB16; KZP*24 builds 0.5).
        epsilon: f32,
        /// `β ∈ [0, 10]`.
        beta: f32,
        /// Seed.
        seed: u64,
    },
    /// Dart throwing with a packing density: `ρ_f = sqrt(packing / count)`, `10 × count`
    /// candidates \[N\].
    DartThrowing {
        /// Fibres wanted, `1..=255`.
        count: u32,
        /// Area fraction covered by fibres, `(0, 0.6]`.
        packing: f32,
        /// Seed.
        seed: u64,
    },
}

/// A normalised cross-section (docs/model.md §4.1).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct CrossSection {
    circles: Vec<Circle>,
}

pub(crate) fn bad(field: &'static str, value: f32, min: f32, max: f32) -> ParamError {
    ParamError::OutOfRange {
        family: None,
        field,
        value: value as f64,
        min: min as f64,
        max: max as f64,
    }
}

impl CrossSection {
    /// Build from explicit circles (each must lie in the unit disk; at most 255).
    pub(crate) fn from_circles(mut circles: Vec<Circle>) -> Result<CrossSection, ParamError> {
        if circles.is_empty() || circles.len() > 255 {
            return Err(bad("circles", circles.len() as f32, 1.0, 255.0));
        }
        for c in &mut circles {
            let ext = c.centre.length() + c.radius;
            if c.radius.is_nan() || c.radius <= 0.0 || ext.is_nan() || ext > 1.0 + 1e-5 {
                return Err(bad("circle extent", ext, 0.0, 1.0));
            }
            c.phase = if c.centre.length() > 0.0 {
                psi_angle(c.centre)
            } else {
                0.0
            };
        }
        Ok(CrossSection { circles })
    }

    /// Run a generator.
    pub(crate) fn generate(g: &Generator) -> Result<CrossSection, ParamError> {
        let mut out = Vec::new();
        match *g {
            Generator::Ring {
                count,
                radius,
                jitter,
                seed,
            } => {
                if !(1..=255).contains(&count) {
                    return Err(bad("ring.count", count as f32, 1.0, 255.0));
                }
                if !(0.0..=1.0).contains(&jitter) {
                    return Err(bad("ring.jitter", jitter, 0.0, 1.0));
                }
                if count == 1 {
                    out.push(Circle {
                        centre: Vec2::ZERO,
                        radius: 1.0,
                        phase: 0.0,
                    });
                } else {
                    let sp = sin(PI / count as f32);
                    let rho = radius.unwrap_or(sp / (1.0 + sp));
                    let r0 = rho / sp;
                    if rho.is_nan() || rho <= 0.0 || r0 + rho > 1.0 + 1e-5 {
                        return Err(bad("ring.radius", rho, 0.0, sp / (1.0 + sp)));
                    }
                    let mut rng = SplitMix64(seed);
                    for i in 0..count {
                        let phi = TAU * i as f32 / count as f32;
                        let r = r0 - rng.next_f32() * jitter * 2.0 * rho;
                        out.push(Circle {
                            centre: Vec2::new(sin(phi), cos(phi)) * r.max(0.0),
                            radius: rho,
                            phase: 0.0,
                        });
                    }
                }
            }
            Generator::Density {
                count,
                fibre_radius,
                epsilon,
                beta,
                seed,
            } => {
                if !(1..=255).contains(&count) {
                    return Err(bad("density.count", count as f32, 1.0, 255.0));
                }
                if !(fibre_radius > 0.0 && fibre_radius <= 0.5) {
                    return Err(bad("density.fibre_radius", fibre_radius, 0.0, 0.5));
                }
                if !(0.0..=0.5).contains(&epsilon) {
                    return Err(bad("density.epsilon", epsilon, 0.0, 0.5));
                }
                if !(0.0..=10.0).contains(&beta) {
                    return Err(bad("density.beta", beta, 0.0, 10.0));
                }
                let e = core::f32::consts::E;
                let mut rng = SplitMix64(seed);
                let lim = 1.0 - fibre_radius;
                for _ in 0..1000 * count {
                    if out.len() == count as usize {
                        break;
                    }
                    let r = sqrt(rng.next_f32());
                    let a = TAU * rng.next_f32();
                    let p = (1.0 - 2.0 * epsilon)
                        * crate::math::powf(((e - crate::math::exp(r)) / (e - 1.0)).max(0.0), beta)
                        + epsilon;
                    if rng.next_f32() >= p {
                        continue;
                    }
                    let c = Vec2::new(sin(a), cos(a)) * (r * lim);
                    if out
                        .iter()
                        .all(|o: &Circle| o.centre.distance(c) >= 2.0 * fibre_radius)
                    {
                        out.push(Circle {
                            centre: c,
                            radius: fibre_radius,
                            phase: 0.0,
                        });
                    }
                }
            }
            Generator::DartThrowing {
                count,
                packing,
                seed,
            } => {
                if !(1..=255).contains(&count) {
                    return Err(bad("dart.count", count as f32, 1.0, 255.0));
                }
                if !(packing > 0.0 && packing <= 0.6) {
                    return Err(bad("dart.packing", packing, 0.0, 0.6));
                }
                let rf = sqrt(packing / count as f32);
                let mut rng = SplitMix64(seed);
                for _ in 0..10 * count {
                    if out.len() == count as usize {
                        break;
                    }
                    let c = Vec2::new(rng.next_f32() * 2.0 - 1.0, rng.next_f32() * 2.0 - 1.0);
                    if c.length() > 1.0 - rf {
                        continue;
                    }
                    if out
                        .iter()
                        .all(|o: &Circle| o.centre.distance(c) >= 2.0 * rf)
                    {
                        out.push(Circle {
                            centre: c,
                            radius: rf,
                            phase: 0.0,
                        });
                    }
                }
            }
        }
        CrossSection::from_circles(out)
    }

    /// The circles.
    pub(crate) fn circles(&self) -> &[Circle] {
        &self.circles
    }

    /// Mean distance of the circle centres from the axis (the ring radius `r0` for a ring).
    pub(crate) fn mean_centre_distance(&self) -> f32 {
        self.circles.iter().map(|c| c.centre.length()).sum::<f32>() / self.circles.len() as f32
    }

    /// The inward radial ray from the boundary point at angle `psi` (radius 1): the first circle
    /// hit (`t ≥ 0`) and the outward normal there, or — when the ray slips between circles — the
    /// circle nearest to the ray and its normal towards the ray's closest approach (the
    /// documented fallback, docs/model.md §4.3). Returns `(index, normal, hit point, fallback)`.
    pub(crate) fn radial_hit(&self, psi: f32) -> (usize, Vec2, Vec2, bool) {
        let o = Vec2::new(sin(psi), cos(psi));
        let d = -o;
        let mut best = (usize::MAX, f32::INFINITY);
        for (i, c) in self.circles.iter().enumerate() {
            let oc = c.centre - o;
            let b = d.dot(oc);
            let disc = b * b - oc.length_squared() + c.radius * c.radius;
            if disc < 0.0 {
                continue;
            }
            let sq = sqrt(disc);
            if b + sq < 0.0 {
                continue; // behind the ray
            }
            // An origin inside a circle (rounding: circles touch the boundary) is an entry at
            // t = 0, never the exit through the far side.
            let t = (b - sq).max(0.0);
            if t < best.1 {
                best = (i, t);
            }
        }
        if best.0 != usize::MAX {
            let c = &self.circles[best.0];
            let n = (o + d * best.1 - c.centre).normalize_or(o);
            return (best.0, n, c.centre + n * c.radius, false);
        }
        // Fallback: the circle whose boundary passes nearest to the ray.
        let mut near = (0usize, f32::INFINITY, Vec2::ZERO);
        for (i, c) in self.circles.iter().enumerate() {
            let t = d.dot(c.centre - o).max(0.0);
            let p = o + d * t;
            let gap = p.distance(c.centre) - c.radius;
            if gap < near.1 {
                near = (i, gap, p);
            }
        }
        let c = &self.circles[near.0];
        let n = (near.2 - c.centre).normalize_or(o);
        (near.0, n, c.centre + n * c.radius, true)
    }

    #[cfg(test)]
    /// Bake the 1D texture (docs/model.md §4.3) with the code's AO ([`AoModel::Code`]):
    /// `resolution` texels (16..=65536), `ao_rays` AO segments per texel (the code's full-circle,
    /// min–max rescaled AO; 0 = no AO, all 1).
    pub(crate) fn bake(
        &self,
        resolution: usize,
        ao_rays: usize,
        seed: u64,
    ) -> Result<BakedTexture, ParamError> {
        self.bake_with(resolution, AoModel::Code, ao_rays, seed)
    }

    /// Bake with a choice of AO model (docs/model.md §4.3); `ao_rays` and `seed` are used by
    /// [`AoModel::Code`] only.
    pub(crate) fn bake_with(
        &self,
        resolution: usize,
        ao_model: AoModel,
        ao_rays: usize,
        seed: u64,
    ) -> Result<BakedTexture, ParamError> {
        if !(16..=65536).contains(&resolution) {
            return Err(bad("resolution", resolution as f32, 16.0, 65536.0));
        }
        if ao_rays > 100_000 {
            return Err(bad("ao_rays", ao_rays as f32, 0.0, 100_000.0));
        }
        let mut delta = Vec::with_capacity(resolution);
        let mut index = Vec::with_capacity(resolution);
        let mut ao_raw = Vec::with_capacity(resolution);
        let mut fallback = 0usize;
        let mut rng = SplitMix64(seed);
        let mut scratch = Vec::new();
        for j in 0..resolution {
            let psi = TAU * j as f32 / resolution as f32;
            let (i, n, q, fb) = self.radial_hit(psi);
            fallback += fb as usize;
            delta.push(wrap_pi(psi_angle(n) - psi));
            index.push(i as u8);
            match ao_model {
                AoModel::Code => {
                    let mut count = 0usize;
                    let jit = rng.next_f32();
                    for k in 0..ao_rays {
                        let a = TAU * (k as f32 + jit) / ao_rays as f32;
                        let dir = Vec2::new(cos(a), sin(a));
                        if self.circles.iter().any(|c| segment_hits(q, dir, 1.0, c)) {
                            count += 1;
                        }
                    }
                    ao_raw.push(if ao_rays > 0 {
                        count as f32 / ao_rays as f32
                    } else {
                        0.0
                    });
                }
                AoModel::Geometric => ao_raw.push(self.geometric_ao_with(i, q, n, &mut scratch)),
            }
        }
        let ao = match ao_model {
            AoModel::Geometric => ao_raw,
            AoModel::Code => {
                let (mn, mx) = ao_raw
                    .iter()
                    .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| {
                        (a.min(v), b.max(v))
                    });
                ao_raw
                    .iter()
                    .map(|&v| {
                        if mx > mn {
                            1.0 - (v - mn) / (mx - mn)
                        } else {
                            1.0
                        }
                    })
                    .collect()
            }
        };
        Ok(BakedTexture {
            delta,
            index,
            ao,
            fallback_texels: fallback,
            circles: self.circles.clone(),
        })
    }

    #[cfg(test)]
    /// Geometric AO at a boundary point (docs/model.md §4.3 "physical variant", exact): the
    /// cosine-weighted fraction of the outward half-plane `{d : d·n > 0}` at `q` (on circle
    /// `own`, outward unit normal `n`) whose rays escape every *other* circle of the section.
    /// In 2-D the cosine-weighted measure of directions at angle `θ ∈ [−π/2, π/2]` from `n` is
    /// `cos θ dθ / 2`; circle `k` at distance `D_k` (centre at angle `β_k` from `n`) blocks
    /// `[β_k − asin(ρ_k/D_k), β_k + asin(ρ_k/D_k)]`, so the AO is
    /// `1 − ½ Σ_union (sin b − sin a)` over the union of those intervals clipped to the
    /// half-plane. A point on or inside another circle (touching circles) has that circle block
    /// the whole half-plane facing it. `1` = open, `0` = fully blocked.
    pub(crate) fn geometric_ao(&self, own: usize, q: Vec2, n: Vec2) -> f32 {
        self.geometric_ao_with(own, q, n, &mut Vec::new())
    }

    fn geometric_ao_with(&self, own: usize, q: Vec2, n: Vec2, iv: &mut Vec<(f32, f32)>) -> f32 {
        const HALF_PI: f32 = core::f32::consts::FRAC_PI_2;
        iv.clear();
        for (k, c) in self.circles.iter().enumerate() {
            if k == own {
                continue;
            }
            let v = c.centre - q;
            let dist = v.length();
            if dist <= 0.0 {
                return 0.0;
            }
            let half = crate::math::asin((c.radius / dist).min(1.0));
            let beta = atan2(n.perp_dot(v), n.dot(v));
            let (a, b) = ((beta - half).max(-HALF_PI), (beta + half).min(HALF_PI));
            if b > a {
                iv.push((a, b));
            }
        }
        iv.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut blocked = 0.0f32;
        let mut cur: Option<(f32, f32)> = None;
        for &(a, b) in iv.iter() {
            cur = match cur {
                Some((ca, cb)) if a <= cb => Some((ca, cb.max(b))),
                Some((ca, cb)) => {
                    blocked += sin(cb) - sin(ca);
                    Some((a, b))
                }
                None => Some((a, b)),
            };
        }
        if let Some((ca, cb)) = cur {
            blocked += sin(cb) - sin(ca);
        }
        (1.0 - 0.5 * blocked).clamp(0.0, 1.0)
    }
}

/// How the baked AO is computed (docs/model.md §4.3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum AoModel {
    /// The KZP*24 code's AO \[C\]: `ao_rays` segments of length 1 over the full circle, the hit
    /// count min–max rescaled over all texels, `ao = 1 − rescaled` (darkens the least
    /// occluded texel's neighbours even on an open ring; the rescale makes the value depend on
    /// the other texels, not on the geometry alone).
    Code,
    /// Geometric AO \[PROP\], the default: the exact cosine-weighted unblocked fraction of the
    /// outward half-plane at each texel, no rescale. Chosen as the default
    /// because it is the physical quantity the AO factor stands for (the fraction of the
    /// cross-section's exterior a boundary point sees), deterministic and exact; the code's
    /// variant is kept for comparison with KZP*24.
    #[default]
    Geometric,
}

/// Does the segment `q + t dir`, `1e-3 < t ≤ len`, meet circle `c`?
#[inline]
fn segment_hits(q: Vec2, dir: Vec2, len: f32, c: &Circle) -> bool {
    let oc = q - c.centre;
    let b = oc.dot(dir);
    let cc = oc.length_squared() - c.radius * c.radius;
    let disc = b * b - cc;
    if disc < 0.0 {
        return false;
    }
    let sq = safe_sqrt(disc);
    let (t1, t2) = (-b - sq, -b + sq);
    (t1 > 1e-3 && t1 <= len) || (t2 > 1e-3 && t2 <= len)
}

#[cfg(test)]
/// One texture lookup (docs/model.md §4.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Texel {
    /// Normal perturbation `δ` (signed angle from the radial to the hit circle's normal).
    pub delta: f32,
    /// Phase `φ_i` of the hit circle.
    pub phase: f32,
    /// Centre distance `|c_i|` of the hit circle (normalised).
    pub rad: f32,
    /// Radius of the hit circle (normalised).
    pub radius: f32,
    /// AO in `[0, 1]` (1 = open).
    pub ao: f32,
    /// Index of the hit circle.
    pub index: u8,
}

/// The full-precision bake (kept for tests; the renderer uses [`Texture1D`]).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct BakedTexture {
    /// `δ` per texel, `(−π, π]`.
    pub delta: Vec<f32>,
    /// Hit circle per texel.
    pub index: Vec<u8>,
    /// AO per texel, `[0, 1]`.
    pub ao: Vec<f32>,
    /// Texels that used the nearest-circle fallback.
    pub fallback_texels: usize,
    /// The circles.
    pub circles: Vec<Circle>,
}

#[cfg(test)]
#[inline]
fn lookup_with(
    n: usize,
    theta: f32,
    delta: impl Fn(usize) -> f32,
    ao: impl Fn(usize) -> f32,
    index: impl Fn(usize) -> u8,
    circles: &[Circle],
) -> Texel {
    let u = rem_euclid(theta, TAU) * (n as f32 / TAU);
    let j = (u as usize).min(n - 1);
    let w = (u - j as f32).clamp(0.0, 1.0);
    let j1 = if j + 1 == n { 0 } else { j + 1 };
    let (d0, d1) = (delta(j), delta(j1));
    let d = d0 + w * wrap_pi(d1 - d0);
    let a = ao(j) + w * (ao(j1) - ao(j));
    let idx = if w < 0.5 { index(j) } else { index(j1) };
    let c = &circles[idx as usize];
    Texel {
        delta: d,
        phase: c.phase,
        rad: c.centre.length(),
        radius: c.radius,
        ao: a,
        index: idx,
    }
}

#[cfg(test)]
impl BakedTexture {
    /// Interpolated lookup at angle `theta` (any real; wrapped).
    pub(crate) fn lookup(&self, theta: f32) -> Texel {
        lookup_with(
            self.delta.len(),
            theta,
            |j| self.delta[j],
            |j| self.ao[j],
            |j| self.index[j],
            &self.circles,
        )
    }
}
