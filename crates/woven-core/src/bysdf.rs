//! The four-lobe BYSDF of a yarn point (paper §5.1, Eq. 2, §6.1; model.md §5).
//!
//! Directions follow [`crate::frame`] / [`crate::bsdf`]: unit vectors pointing away from the
//! surface, `wo` towards the camera, `wi` towards the light, `eval = f · |cos θ_i|`.
//!
//! * The lobes ([`lobe`]) live in the **fibre frame** (x across the fibre, y along it, z the fibre
//!   normal, model.md §4.4); [`YarnBsdf`] takes directions in the **mesh's local shading frame**
//!   and holds the fibre frame expressed there, plus the geometric normal `n_g`.
//! * Which lobes apply where (model.md §5.7, refined here \[PROP\]): the **body** pair is split by
//!   the geometric normal `n_g` — `(wo·n_g)(wi·n_g) > 0` → `f_x^B`, else `f_y^B` — and both are
//!   functions of `|cos|` against the fibre normal over the whole geometric hemisphere, sampled
//!   cosine-weighted about the fibre normal and point-mirrored (`wi → −wi`) onto the wanted side
//!   of `n_g`. Since `∫_{w·g>0} h(|w·n|) dω = ∫_{w·n>0} h(w·n) dω` for any unit `g`, `n`, a
//!   tilted fibre normal loses no body energy (the earlier rule, 0 unless the fibre-frame
//!   hemisphere test also passes, lost 1 − (1 + cos tilt)/2 of each body lobe and all of a point
//!   whose fibre normal faces away from the viewer: white albedo 0.36 on a flat plain weave seen
//!   at 53°, see `tests/woven_energy.rs`). The **specular** pair follows its microfacet geometry
//!   in the fibre frame: `f_x^S` for `wi` above the fibre plane, `f_y^S` below it. Every lobe is
//!   two-sided: the frame is oriented so that `wo` is above the fibre plane.
//! * Forward lobes carry the double-layer attenuations `τ_S`, `τ_B` (paper §5.2, Eq. 4; computed
//!   by [`crate::weave::layer`]); body lobes carry the AO factor `S = S_p S_f` (model.md §4.4).
//! * Combination ([`CombineMode`], model.md §5.8): `Normalized` (default) is energy-safe for every
//!   parameter in range. The spec's argument (`F + (1 − F)² ≤ 1` per microfacet) only holds when
//!   `f_x^S` and `f_y^S` share a roughness; here `f_y^S` is scaled by the reciprocal factor
//!   `c(wo, wi) = min(1, q(wo), q(wi))`, `q(w) = (1 − k̂_x Ê_x(w)) / (k̂_y Ê_y(w))`, where `Ê_x`,
//!   `Ê_y` are upper bounds of the two lobes' colourless directional albedos read from small
//!   tables built with the material ([`EnergyTable`]) and `k̂` the largest colour channel. Then
//!   `∫ f_x^S + c f_y^S ≤ k̂_x Ê_x(wo) + q(wo) k̂_y Ê_y(wo) ≤ 1`, the body pair is ≤ 1 on its own,
//!   and `β`, `m_r` only mix: the total albedo is ≤ 1 (the furnace tests check it).
//! * Specular compensation (`Normalized` only) \[PROP\]: single-scattering GGX loses energy
//!   (`f_y^S` at the code's `α_y = 0.9` returns 0.33 of 1 at the lead's furnace points: its
//!   VNDF reflections that leave below the microsurface). A fifth, body-like lobe on the far
//!   side of `n_g`, `β τ_S k_Sy g(wo) g(wi) / π` with `g(w) = (1 − ê_p(|w_z|)) / sqrt(1 − ê_avg)`,
//!   returns it: `ê_p ≥ Ê_x + Ê_y` (an upper bound of the white pair's albedo, piecewise
//!   linear in `cos θ`, [`EnergyTable::compensation`]) and `ê_avg = ∫ ê_p 2μ dμ` exactly, so its
//!   albedo is `k_Sy τ_S (1 − ê_p(wo)) ≤ 1 − E_pair(wo)` and the specular share stays ≤ 1.
//!   Reciprocal. White yarn: pair 0.95, total 0.976 at those points (`tests/woven_energy.rs`).
//! * Sampling (paper §6.1, model.md §5.9): one lobe chosen with probabilities that depend on `wo`
//!   only (from `β`, `m_r`, the colours, `F(wo_z)`, `τ`, `S`, the compensation's albedo), GGX
//!   visible normals for the specular lobes, cosine for the body lobes and the compensation;
//!   `pdf` is the mixture `Σ p_k pdf_k`, and `eval`, `pdf`, `sample` share the same `p_k`.
//! * Cost: everything that depends on `wo` only (frame orientation, `wo` in the fibre frame,
//!   weights, `p_k` with `F(wo_z)`, `q(wo)`, `g(wo)`, and `G1(wo)` of both GGX lobes) is a
//!   [`ViewTerms`], built once per path vertex ([`YarnBsdf::view_terms`]); the `*_with`
//!   methods then do only the `wi`-dependent work, `eval_pdf_with` shares the half vector and
//!   `D(h)` between value and density, and a lobe of zero weight is skipped.

pub mod fresnel;
pub mod ggx;
pub mod lobe;
pub mod params;

pub use lobe::{BodyReflection, BodyTransmission, SpecularReflection, SpecularTransmission};
pub use params::{CombineMode, MIN_ROUGHNESS, ParamError, YarnAppearance};

use crate::bsdf::{Bsdf, BsdfSample};
use crate::frame::Frame;
use fresnel::fresnel_dielectric;
use ggx::{Ggx, reflect};
use glam::{Vec2, Vec3};

/// Luminance weights (model.md §1).
#[inline(always)]
pub fn lum(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

const MU_N: usize = 24;
const C2_N: usize = 5;
const MU_MIN: f32 = 0.001;
const STRATA: usize = 16;

/// Upper bounds of the colourless directional albedos of `f_x^S` (over `cos θ` and `cos² φ`, it
/// is anisotropic) and `f_y^S` (over `cos θ`), built once per yarn family by stratified
/// visible-normal quadrature (256 samples per entry) and read conservatively: the maximum of
/// the surrounding entries, times 1.02, plus 0.005.
#[derive(Clone, Debug, PartialEq)]
pub struct EnergyTable {
    ex: [f32; MU_N * C2_N],
    ey: [f32; MU_N],
    /// Per `cos θ` node: `min(1, Ê_x + Ê_y)` (maximised over azimuth and the neighbouring nodes);
    /// interpolated linearly, an upper bound `ê_p(μ)` of the white specular pair's albedo, for
    /// the compensation lobe.
    ep: [f32; MU_N],
    /// `∫ ê_p(μ) 2μ dμ` over `[0, 1]`, exact for the piecewise-linear `ê_p`.
    ep_avg: f32,
    /// `sqrt(1 − ê_avg)`, the compensation's normalisation (built once, not per sample).
    sqrt_rest: f32,
}

#[inline]
fn table_dir(mu: f32, c2: f32) -> Vec3 {
    let s = crate::math::safe_sqrt(1.0 - mu * mu);
    Vec3::new(
        s * crate::math::safe_sqrt(c2),
        s * crate::math::safe_sqrt(1.0 - c2),
        mu,
    )
}

/// `⌊p⌋` (truncation) as a table index, at most `max`, for `p ≥ 0` (the callers clamp `p` to
/// `[0, max + 1]`). One truncating `i32` conversion: the same index as `(p as usize).min(max)`
/// for every `p` in that range, without the saturating `u64` conversion's extra branches.
#[inline(always)]
fn node_index(p: f32, max: usize) -> usize {
    (p as i32).clamp(0, max as i32) as usize
}

#[inline]
fn mu_of(k: usize) -> f32 {
    MU_MIN + (1.0 - MU_MIN) * k as f32 / (MU_N - 1) as f32
}

impl EnergyTable {
    /// Tabulate `Ê_x` for the reflection GGX `gx` and `Ê_y` for the transmission GGX `gy`.
    pub fn build(gx: Ggx, gy: Ggx, eta: f32) -> EnergyTable {
        let mut ex = [0.0f32; MU_N * C2_N];
        let mut ey = [0.0f32; MU_N];
        for k in 0..MU_N {
            let mu = mu_of(k);
            for j in 0..C2_N {
                let wo = table_dir(mu, j as f32 / (C2_N - 1) as f32);
                ex[k * C2_N + j] = Self::albedo(gx, wo, eta, false);
            }
            ey[k] = Self::albedo(gy, table_dir(mu, 0.5), eta, true);
        }
        // Node k bounds the pair on both neighbouring cells, so the linear interpolation between
        // nodes k and k + 1 is ≥ max(E_k, E_k+1) on that cell (the same assumption as `bounds`).
        let mut node = [0.0f32; MU_N];
        for (k, e) in node.iter_mut().enumerate() {
            let (k0, k1) = (k.saturating_sub(1), (k + 1).min(MU_N - 1));
            let (mut x, mut y) = (0.0f32, 0.0f32);
            for kk in k0..=k1 {
                y = y.max(ey[kk]);
                for j in 0..C2_N {
                    x = x.max(ex[kk * C2_N + j]);
                }
            }
            *e = (Self::upper(x) + Self::upper(y)).min(1.0);
        }
        // Exact ∫ ê(μ) 2μ dμ: constant ê_0 on [0, μ_0], linear between nodes.
        let m0 = mu_of(0) as f64;
        let mut avg = node[0] as f64 * m0 * m0;
        for k in 0..MU_N - 1 {
            let (a, b) = (mu_of(k) as f64, mu_of(k + 1) as f64);
            let (ea, eb) = (node[k] as f64, node[k + 1] as f64);
            avg += ea * (b * b - a * a)
                + (eb - ea) / (b - a) * (2.0 * (b * b * b - a * a * a) / 3.0 - a * (b * b - a * a));
        }
        let ep_avg = avg.clamp(0.0, 1.0) as f32;
        EnergyTable {
            ex,
            ey,
            ep: node,
            ep_avg,
            sqrt_rest: crate::math::sqrt(1.0 - ep_avg),
        }
    }

    /// The compensation factor `(1 − ê_p(|w_z|)) / sqrt(1 − ê_avg)` (0 when the bound is 1), so
    /// that `g(wo) g(wi) / π` has directional albedo `1 − ê_p(wo_z) ≤ 1 − E_pair(wo)`.
    #[inline]
    pub fn compensation(&self, w: Vec3) -> f32 {
        let rest = 1.0 - self.ep_avg;
        if rest <= 1e-6 {
            return 0.0;
        }
        let mu = w.z.abs().clamp(MU_MIN, 1.0);
        let p = (mu - MU_MIN) / (1.0 - MU_MIN) * (MU_N - 1) as f32;
        let k = node_index(p, MU_N - 2);
        let t = (p - k as f32).clamp(0.0, 1.0);
        let e = self.ep[k] + (self.ep[k + 1] - self.ep[k]) * t;
        (1.0 - e).max(0.0) / self.sqrt_rest
    }

    /// Stratified estimate of `E[F G1(wi)]` (reflection) or `E[(1 − F)² G1(w̃i)]` (mirrored
    /// transmission) over visible normals: the colourless directional albedo.
    fn albedo(g: Ggx, wo: Vec3, eta: f32, transmit: bool) -> f32 {
        let mut sum = 0.0f32;
        for a in 0..STRATA {
            for b in 0..STRATA {
                let u = Vec2::new(
                    (a as f32 + 0.5) / STRATA as f32,
                    (b as f32 + 0.5) / STRATA as f32,
                );
                let m = g.sample_visible(wo, u);
                let wr = reflect(wo, m);
                if wr.z <= 0.0 {
                    continue;
                }
                let f = fresnel_dielectric(wo.dot(m), eta);
                let e = if transmit { (1.0 - f) * (1.0 - f) } else { f };
                sum += e * g.g1(wr);
            }
        }
        sum / (STRATA * STRATA) as f32
    }

    #[inline]
    fn upper(v: f32) -> f32 {
        (v * 1.02 + 0.005).min(1.0)
    }

    /// Conservative `Ê_x(w)` and `Ê_y(w)` for a direction in the fibre frame (either side).
    #[inline]
    pub fn bounds(&self, w: Vec3) -> (f32, f32) {
        self.cell_bounds(Self::cell(w))
    }

    /// The table cell `k0 · C2_N + j0` of a direction: `k0` its `cos θ` node, `j0` its `cos² φ`
    /// node (the bounds are constant on a cell: the maximum of its four corners).
    #[inline(always)]
    fn cell(w: Vec3) -> usize {
        let mu = w.z.abs().clamp(MU_MIN, 1.0);
        let p = (mu - MU_MIN) / (1.0 - MU_MIN) * (MU_N - 1) as f32;
        let k0 = node_index(p, MU_N - 1);
        let r2 = w.x * w.x + w.y * w.y;
        let c2 = if r2 > 0.0 { w.x * w.x / r2 } else { 0.5 };
        let pc = c2.clamp(0.0, 1.0) * (C2_N - 1) as f32;
        let j0 = node_index(pc, C2_N - 1);
        k0 * C2_N + j0
    }

    /// [`Self::bounds`] on one cell ([`Self::cell`]).
    #[inline]
    fn cell_bounds(&self, cell: usize) -> (f32, f32) {
        let (k0, j0) = (cell / C2_N, cell % C2_N);
        let k1 = (k0 + 1).min(MU_N - 1);
        let j1 = (j0 + 1).min(C2_N - 1);
        let ex = self.ex[k0 * C2_N + j0]
            .max(self.ex[k0 * C2_N + j1])
            .max(self.ex[k1 * C2_N + j0])
            .max(self.ex[k1 * C2_N + j1]);
        let ey = self.ey[k0].max(self.ey[k1]);
        (Self::upper(ex), Self::upper(ey))
    }
}

/// The per-family, per-material part of the BYSDF: lobes, splits and energy tables, built once
/// from a [`YarnAppearance`].
#[derive(Clone, Debug, PartialEq)]
pub struct FamilyLobes {
    /// `f_x^S`.
    pub spec_x: SpecularReflection,
    /// `f_y^S` (surface version).
    pub spec_y: SpecularTransmission,
    /// `f_x^B`.
    pub body_x: BodyReflection,
    /// `f_y^B`.
    pub body_y: BodyTransmission,
    /// `β`.
    pub beta: f32,
    /// `m_r`.
    pub m_r: f32,
    /// Combination mode.
    pub mode: CombineMode,
    table: EnergyTable,
    /// `q` per energy-table cell (see [`FamilyLobes::energy_q`]).
    q_cells: [f32; MU_N * C2_N],
    lum_kx: f32,
    lum_ky: f32,
    lum_rx: f32,
    lum_ry: f32,
    /// `f_x^B`'s [`BodyReflection::parts`] and `f_y^B`'s value `ρ_y/π`, per material (refreshed
    /// by [`FamilyLobes::tinted`]).
    bx_parts: (Vec3, Vec3),
    by_f: Vec3,
}

impl FamilyLobes {
    /// Build the lobes from validated parameters.
    pub fn new(p: &YarnAppearance, mode: CombineMode) -> Result<FamilyLobes, ParamError> {
        p.validate(None)?;
        let gx = Ggx {
            alpha: p.spec_roughness,
        };
        let gy = Ggx {
            alpha: Vec2::splat(p.trans_roughness),
        };
        let body_x = BodyReflection::from_albedo(p.body_reflection, p.eta);
        let table = EnergyTable::build(gx, gy, p.eta);
        let (kx_max, ky_max) = (p.spec_colour.max_element(), p.trans_colour.max_element());
        let mut q_cells = [0.0f32; MU_N * C2_N];
        for (cell, q) in q_cells.iter_mut().enumerate() {
            *q = Self::q_of_bounds(kx_max, ky_max, table.cell_bounds(cell));
        }
        Ok(FamilyLobes {
            spec_x: SpecularReflection {
                k: p.spec_colour,
                ggx: gx,
                eta: p.eta,
            },
            spec_y: SpecularTransmission {
                k: p.trans_colour,
                ggx: gy,
                eta: p.eta,
            },
            body_x,
            body_y: BodyTransmission {
                rho: p.body_transmission,
            },
            beta: p.beta,
            m_r: p.m_r,
            mode,
            table,
            q_cells,
            lum_kx: lum(p.spec_colour),
            lum_ky: lum(p.trans_colour),
            lum_rx: lum(body_x.albedo()),
            lum_ry: lum(p.body_transmission),
            bx_parts: body_x.parts(),
            by_f: p.body_transmission * crate::math::INV_PI,
        })
    }

    /// A copy with the body lobes scaled by the tint `t` (each channel in `[0, 1]`): `α'` and
    /// `R_d` of `f_x^B` and `ρ_y` of `f_y^B` (per-yarn tints, `woven`); selection weights and
    /// the specular lobes unchanged.
    pub fn tinted(&self, t: Vec3) -> FamilyLobes {
        let mut l = self.clone();
        l.body_x.alpha_prime *= t;
        l.body_x.rd *= t;
        l.body_y.rho *= t;
        l.bx_parts = l.body_x.parts();
        l.by_f = l.body_y.rho * crate::math::INV_PI;
        l
    }

    /// `q(w)` of the energy-normalised mode (module docs), in `[0, 1]`: piecewise constant on
    /// the energy table's cells, so read from [`FamilyLobes::q_cells`] (built once by
    /// [`Self::q_of_bounds`], the same operations bit for bit).
    #[inline]
    pub fn energy_q(&self, w: Vec3) -> f32 {
        self.q_cells[EnergyTable::cell(w)]
    }

    /// `q` from the bounds `(Ê_x, Ê_y)` of a cell.
    fn q_of_bounds(kx_max: f32, ky_max: f32, (ex, ey): (f32, f32)) -> f32 {
        let den = ky_max * ey;
        if den <= 0.0 {
            return 1.0;
        }
        ((1.0 - kx_max * ex) / den).clamp(0.0, 1.0)
    }
}

/// The BYSDF at one yarn point: the family's lobes plus the per-hit fibre frame, geometric
/// normal, attenuations and AO (model.md §5). Directions in the mesh's local shading frame.
#[derive(Clone, Copy, Debug)]
pub struct YarnBsdf<'a> {
    /// The family's lobes.
    pub lobes: &'a FamilyLobes,
    /// Fibre frame (`t` across the fibre, `b` along it, `n` the fibre normal), in the mesh's
    /// local shading frame.
    pub frame: Frame,
    /// Geometric normal in the mesh's local shading frame (unit).
    pub ng: Vec3,
    /// Attenuation of the specular forward lobe, `τ_S ∈ [0, 1]`.
    pub tau_s: f32,
    /// Attenuation of the body forward lobe, `τ_B ∈ [0, 1]`.
    pub tau_b: f32,
    /// AO factor `S_p S_f ∈ [0, 1]` on the body lobes.
    pub ao: f32,
}

/// Lobe weights of the combination (before the per-pair factor `c`).
#[derive(Clone, Copy, Debug)]
struct Weights {
    sx: f32,
    sy: f32,
    bx: f32,
    by: f32,
    /// Weight of the specular compensation lobe (0 in the additive mode).
    cy: f32,
}

/// The `wo`-dependent terms of a [`YarnBsdf`], computed once per path vertex (model.md §5.9:
/// the lobe-selection probabilities depend on `wo` and the shading point only): the fibre
/// frame's orientation, `wo` in the oriented fibre frame, the side of `n_g`, the lobe weights
/// and probabilities (with `F(wo_z)`, `q(wo)` and the compensation's `g(wo)` inside), and both
/// GGX masking terms `G1(wo)`. With them [`YarnBsdf::eval_with`], [`YarnBsdf::pdf_with`],
/// [`YarnBsdf::eval_pdf_with`] and [`YarnBsdf::sample_with`] do only the `wi`-dependent work.
/// [`YarnBsdf`]'s own [`Bsdf`] methods build one per call, so both routes give the same values
/// bit for bit.
#[derive(Clone, Copy, Debug)]
pub struct ViewTerms {
    /// The `wo` (mesh local shading frame) these terms were computed for.
    wo: Vec3,
    /// `wo` in the oriented fibre frame (`z > 0`).
    wo_f: Vec3,
    /// Whether the fibre frame is flipped ([`Frame::flipped`]) so that `wo` is above it.
    flip: bool,
    /// `wo · n_g > 0`.
    front: bool,
    w: Weights,
    /// Lobe probabilities `(p_Sx, p_Sy, p_Bx, p_By, p_C)`.
    p: [f32; 5],
    /// `q(wo)` of the energy-normalised mode (1 in the additive mode).
    q_o: f32,
    /// `w_C g(wo)`: the compensation lobe's weight times its `wo` factor (0 when off).
    cg_o: f32,
    /// `G1(wo)` of `f_x^S` and of `f_y^S`.
    g1x_o: f32,
    g1y_o: f32,
}

impl ViewTerms {
    /// Whether these terms were computed for exactly this `wo` (bitwise).
    #[inline(always)]
    pub fn is_for(&self, wo: Vec3) -> bool {
        self.wo.x.to_bits() == wo.x.to_bits()
            && self.wo.y.to_bits() == wo.y.to_bits()
            && self.wo.z.to_bits() == wo.z.to_bits()
    }
}

impl<'a> YarnBsdf<'a> {
    #[inline]
    fn weights(&self) -> Weights {
        let l = self.lobes;
        match l.mode {
            CombineMode::Normalized => Weights {
                sx: l.beta,
                sy: l.beta * self.tau_s,
                bx: (1.0 - l.beta) * self.ao * l.m_r,
                by: (1.0 - l.beta) * self.ao * (1.0 - l.m_r) * self.tau_b,
                cy: l.beta * self.tau_s,
            },
            CombineMode::Additive => Weights {
                sx: l.m_r,
                sy: (1.0 - l.m_r) * self.tau_s,
                bx: l.m_r * self.ao,
                by: (1.0 - l.m_r) * self.ao * self.tau_b,
                cy: 0.0,
            },
        }
    }

    /// The fibre frame, flipped when `flip` ([`ViewTerms::flip`]). Every lobe is two-sided
    /// (symmetric under `n → −n`), so the orientation changes no value; it only lets the lobes
    /// be written for `wo_z > 0`.
    #[inline(always)]
    fn oriented_frame(&self, flip: bool) -> Frame {
        if flip {
            self.frame.flipped()
        } else {
            self.frame
        }
    }

    /// Lobe selection probabilities `(p_Sx, p_Sy, p_Bx, p_By, p_C)` for `wo_f` (fibre frame,
    /// `z > 0`), with `q(wo)` (1 in the additive mode) and the compensation factor `g(wo)` (0
    /// when the compensation is off) they use.
    #[inline]
    fn probs(&self, w: &Weights, wo_f: Vec3) -> ([f32; 5], f32, f32) {
        let l = self.lobes;
        let f = fresnel_dielectric(wo_f.z, l.spec_x.eta);
        let qy = if l.mode == CombineMode::Normalized {
            l.energy_q(wo_f)
        } else {
            1.0
        };
        let gc = if w.cy > 0.0 {
            l.table.compensation(wo_f)
        } else {
            0.0
        };
        let mut p = [
            w.sx * l.lum_kx * f,
            w.sy * qy * l.lum_ky * (1.0 - f) * (1.0 - f),
            w.bx * l.lum_rx,
            w.by * l.lum_ry,
            // Albedo of the compensation lobe: k_y τ_S g(wo) ∫ g(wi)|cos|/π = k_y τ_S (1 − ê_p).
            w.cy * l.lum_ky * gc * l.table.sqrt_rest,
        ];
        let sum = p[0] + p[1] + p[2] + p[3] + p[4];
        if sum > 0.0 && sum.is_finite() {
            let inv = 1.0 / sum;
            for v in &mut p {
                *v *= inv;
            }
        } else {
            p = [0.0, 0.0, 0.5, 0.5, 0.0];
        }
        (p, qy, gc)
    }

    /// The `wo`-dependent terms ([`ViewTerms`]), or `None` when `wo` lies in the fibre plane or
    /// in the geometric plane (then every value is 0 and sampling fails).
    #[inline]
    pub fn view_terms(&self, wo: Vec3) -> Option<ViewTerms> {
        let c = wo.dot(self.frame.n);
        let so = wo.dot(self.ng);
        if c == 0.0 || so == 0.0 {
            return None;
        }
        let flip = c < 0.0;
        let wo_f = self.oriented_frame(flip).to_local(wo);
        if wo_f.z <= 0.0 {
            return None;
        }
        let w = self.weights();
        let (p, q_o, g_o) = self.probs(&w, wo_f);
        let l = self.lobes;
        Some(ViewTerms {
            wo,
            wo_f,
            flip,
            front: so > 0.0,
            w,
            p,
            q_o,
            cg_o: w.cy * g_o,
            g1x_o: l.spec_x.ggx.g1(wo_f),
            g1y_o: l.spec_y.ggx.g1(wo_f),
        })
    }

    /// `wi` in the oriented fibre frame and the branch (`reflect` = same side of `n_g` as
    /// `wo`), or `None` when `wi` lies in the geometric or the fibre plane.
    #[inline(always)]
    fn split(&self, v: &ViewTerms, wi: Vec3) -> Option<(Vec3, bool)> {
        let si = wi.dot(self.ng);
        if si == 0.0 {
            return None;
        }
        let reflect = v.front == (si > 0.0);
        let wi_f = self.oriented_frame(v.flip).to_local(wi);
        if wi_f.z == 0.0 {
            return None;
        }
        Some((wi_f, reflect))
    }

    /// `(f · |wi_z|, pdf)` for `wi_f` in the oriented fibre frame (`reflect` = same side of
    /// `n_g`); the `EVAL` / `PDF` flags drop the part a caller does not need. The specular
    /// pair is split by the fibre plane (its microfacet geometry), the body pair by `n_g` with
    /// `|cos|` against the fibre normal; a lobe of zero weight is skipped (its probability is 0
    /// too).
    #[inline(always)]
    fn local<const EVAL: bool, const PDF: bool>(
        &self,
        v: &ViewTerms,
        wi_f: Vec3,
        reflect: bool,
    ) -> (Vec3, f32) {
        let l = self.lobes;
        let w = &v.w;
        let wo_f = v.wo_f;
        let (mut spec, mut spec_pdf) = (Vec3::ZERO, 0.0f32);
        if wi_f.z > 0.0 {
            if w.sx > 0.0 {
                let (s, pd) = l.spec_x.scalar_pdf_up(wo_f, wi_f, v.g1x_o);
                spec = l.spec_x.k * s * w.sx;
                spec_pdf = v.p[0] * pd;
            }
        } else if w.sy > 0.0 {
            let (s, pd) = l.spec_y.scalar_pdf_up(wo_f, wi_f, v.g1y_o);
            if EVAL {
                let c = if l.mode == CombineMode::Normalized {
                    v.q_o.min(l.energy_q(wi_f))
                } else {
                    1.0
                };
                spec = l.spec_y.k * s * (w.sy * c);
            }
            spec_pdf = v.p[1] * pd;
        }
        let f = if EVAL {
            let body = if reflect {
                // `f_x^B.f_up(wo_f, up(wi_f))` with its parts read from the material: both
                // z components are > 0 here (`split` and `view_terms` exclude 0).
                let (m, s) = l.bx_parts;
                BodyReflection::f_up_parts(m, s, wo_f.z, wi_f.z.abs()) * w.bx
            } else {
                let comp = if v.cg_o > 0.0 {
                    l.spec_y.k * (v.cg_o * l.table.compensation(wi_f) * crate::math::INV_PI)
                } else {
                    Vec3::ZERO
                };
                // `f_y^B.f_up(wo_f, down(wi_f))` = ρ_y/π (`down(wi_f)` is below the plane).
                l.by_f * w.by + comp
            };
            (spec + body) * wi_f.z.abs()
        } else {
            Vec3::ZERO
        };
        let pdf = if PDF {
            // Body lobes: cosine about the fibre normal, folded onto the wanted side of `n_g`
            // (module docs): density `|wi_z|/π` there.
            let pb = if reflect { v.p[2] } else { v.p[3] + v.p[4] };
            spec_pdf + pb * wi_f.z.abs() * crate::math::INV_PI
        } else {
            0.0
        };
        (f, pdf)
    }

    /// `f(wo, wi) · |cos θ_i|` for the `wo` of `v` (local shading frame).
    #[inline]
    pub fn eval_with(&self, v: &ViewTerms, wi: Vec3) -> Vec3 {
        match self.split(v, wi) {
            Some((wi_f, reflect)) => self.local::<true, false>(v, wi_f, reflect).0,
            None => Vec3::ZERO,
        }
    }

    /// The mixture pdf for the `wo` of `v`.
    #[inline]
    pub fn pdf_with(&self, v: &ViewTerms, wi: Vec3) -> f32 {
        match self.split(v, wi) {
            Some((wi_f, reflect)) => self.local::<false, true>(v, wi_f, reflect).1,
            None => 0.0,
        }
    }

    /// `eval` and `pdf` together for the `wo` of `v` (one half vector, one `D(h)`).
    #[inline]
    pub fn eval_pdf_with(&self, v: &ViewTerms, wi: Vec3) -> (Vec3, f32) {
        match self.split(v, wi) {
            Some((wi_f, reflect)) => self.local::<true, true>(v, wi_f, reflect),
            None => (Vec3::ZERO, 0.0),
        }
    }

    /// Sample for the `wo` of `v`: one lobe chosen with `uc` and `v`'s probabilities, then its
    /// own sampler with `u` (model.md §5.9).
    #[inline]
    pub fn sample_with(&self, v: &ViewTerms, uc: f32, u: Vec2) -> Option<BsdfSample> {
        let p = &v.p;
        let l = self.lobes;
        let fr = self.oriented_frame(v.flip);
        let wo_f = v.wo_f;
        let wi = if uc < p[0] {
            fr.to_world(l.spec_x.sample_up(wo_f, u)?)
        } else if uc < p[0] + p[1] {
            fr.to_world(l.spec_y.sample_up(wo_f, u)?)
        } else {
            // Body lobes: a cosine sample about the fibre normal, point-mirrored (`wi → −wi`,
            // which keeps `|wi·n_f|`) when it lands on the wrong side of `n_g`.
            let want_reflect = uc < p[0] + p[1] + p[2];
            let wi = fr.to_world(l.body_x.sample_up(wo_f, u)?);
            let same = (wi.dot(self.ng) > 0.0) == v.front;
            if same == want_reflect { wi } else { -wi }
        };
        // Re-derive the local direction from the world `wi` exactly as `eval`/`pdf` do, so that
        // the returned pdf equals `pdf(wo, wi)` bit for bit (no rounding flips at the horizon).
        let (wi_f, reflect) = self.split(v, wi)?;
        let (f, pdf) = self.local::<true, true>(v, wi_f, reflect);
        BsdfSample::from_eval(wi, f, pdf)
    }

    /// `eval` and `pdf` together (what a path tracer needs for MIS), local shading frame.
    #[inline]
    pub fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        match self.view_terms(wo) {
            Some(v) => self.eval_pdf_with(&v, wi),
            None => (Vec3::ZERO, 0.0),
        }
    }
}

impl Bsdf for YarnBsdf<'_> {
    /// `f(wo, wi) · |cos θ_i|` (θ_i against the fibre normal, the lobes' frame).
    #[inline]
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        match self.view_terms(wo) {
            Some(v) => self.eval_with(&v, wi),
            None => Vec3::ZERO,
        }
    }

    #[inline]
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        match self.view_terms(wo) {
            Some(v) => self.pdf_with(&v, wi),
            None => 0.0,
        }
    }

    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        self.sample_with(&self.view_terms(wo)?, uc, u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The per-material caches read by the per-sample code equal what they replace, bit for
    /// bit: `q(w)` per energy-table cell against `q` from [`EnergyTable::bounds`], and the body
    /// parts after [`FamilyLobes::tinted`] against the tinted lobes' own.
    #[test]
    fn cached_terms_equal_the_direct_formulas() {
        let p = YarnAppearance {
            spec_colour: Vec3::new(0.9, 0.7, 0.5),
            trans_colour: Vec3::new(0.3, 0.6, 0.8),
            ..YarnAppearance::default()
        };
        let l = FamilyLobes::new(&p, CombineMode::Normalized).unwrap();
        let (kx, ky) = (p.spec_colour.max_element(), p.trans_colour.max_element());
        for i in 0..200 {
            for j in 0..64 {
                let z = (i as f32 + 0.5) / 200.0;
                let phi = core::f32::consts::TAU * (j as f32 + 0.25) / 64.0;
                let r = crate::math::safe_sqrt(1.0 - z * z);
                let (s, c) = crate::math::sin_cos_turns(phi / core::f32::consts::TAU);
                for w in [Vec3::new(r * c, r * s, z), Vec3::new(r * c, r * s, -z)] {
                    let want = FamilyLobes::q_of_bounds(kx, ky, l.table.bounds(w));
                    assert_eq!(l.energy_q(w).to_bits(), want.to_bits(), "{w:?}");
                }
            }
        }
        let t = l.tinted(Vec3::new(0.25, 0.5, 1.0));
        let (m, s) = t.body_x.parts();
        assert_eq!(t.bx_parts.0.to_array(), m.to_array());
        assert_eq!(t.bx_parts.1.to_array(), s.to_array());
        assert_eq!(
            t.by_f.to_array(),
            (t.body_y.rho * crate::math::INV_PI).to_array()
        );
        let (wo, wi) = (Vec3::new(0.3, 0.1, 0.9), Vec3::new(-0.2, 0.5, 0.4));
        assert_eq!(
            BodyReflection::f_up_parts(m, s, wo.z, wi.z).to_array(),
            t.body_x.f_up(wo, wi).to_array()
        );
    }
}
