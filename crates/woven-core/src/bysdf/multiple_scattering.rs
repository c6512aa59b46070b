//! The multiple-scattering lobe (docs/model.md §5.12): the light that the double layer takes
//! out of a yarn's forward lobes, returned after it has met the crossing yarn.
//!
//! **What is lost.** At a yarn point the forward lobes carry `τ_S`, `τ_B` (docs/model.md §6):
//! of the light the hit yarn scatters forward, the fraction `1 − τ` meets the other layer and
//! the single-vertex model drops it. For white lobes that loss is, per unit incident energy
//! from `w`,
//!
//! ```text
//! L(w) = a_S P(w) + a_B
//! ```
//!
//! with `a_S = β (1 − τ_S)`, `a_B = (1 − β) S (1 − m_r)(1 − τ_B)` in the normalised mode
//! (`(1 − m_r)(1 − τ_S)` and `(1 − m_r) S (1 − τ_B)` in the additive one) and `P(w)` the
//! colourless directional albedo of the forward specular pair (`c f_y^S` and the compensation
//! lobe `f_C` at `τ_S = 1`). [`ForwardTable`] holds a piecewise-linear lower bound `P̂(μ)` of it
//! over `μ = |cos θ|` in the fibre frame (the minimum over azimuth and the neighbouring nodes
//! of a stratified estimate, × 0.98 − 0.005, as [`super::energy::EnergyTable`] bounds from
//! above) and its exact cosine-weighted mean `P̄`; `L̂(w) = a_S P̂ + a_B ≤ L(w)`.
//!
//! **Where it goes.** The lost light enters the crossing yarn (family 2) under the hit yarn
//! (family 1). Each family has cosine-weighted mean albedos `R̄` (back to the side the light
//! came from: `f_x^S`, `f_x^B`) and `T̄` (on through it: the forward lobes at `τ = 1`),
//! [`LayerAlbedo`]. Between the two layers the light goes back and forth (`R̄_1 R̄_2` per round
//! trip); it leaves upwards through yarn 1 (`T̄_1`) or downwards through yarn 2 (`T̄_2`):
//!
//! ```text
//! C_R = R̄_2 T̄_1 / (1 − R̄_1 R̄_2),   C_T = T̄_2 / (1 − R̄_1 R̄_2)
//! ```
//!
//! For white lossless lobes (`R̄ + T̄ = 1`) `C_R + C_T = 1`: every lost unit comes back.
//!
//! **The lobe.** Kulla–Conty style, reciprocal and normalised by construction:
//!
//! ```text
//! f_M(wo, wi) = C g(wo) g(wi) / π,   g(w) = L̂_c(w) / sqrt(L̄_c),   L̂_c(w) = a_S k_Sy P̂(w) + a_B ρ_y
//! ```
//!
//! per channel (`L̄_c = a_S k_Sy P̄ + a_B ρ_y` its cosine-weighted mean: the loss in the colour
//! the forward lobes give it), on the near side of `n_g` with `C = C_R` and on the far side with
//! `C = C_T`, `|cos|` against the fibre normal as the body lobes. Its directional albedo is
//! `(C_R + C_T) L̂_c(wo)`, at most the coloured energy the double layer removed, so the BYSDF
//! stays at most as bright as with `τ = 1` (furnace ≤ 1). No constant is fitted: everything comes from the family's own
//! lobes, its `τ` and its AO (the crossing yarn's AO is taken as the hit point's: the same
//! textures and floors).

use super::energy::{C2_N, EnergyTable, MU_N, albedo_weighted, cosine_mean, lerp_nodes, mu_of};
use super::family::FamilyLobes;
use super::ggx::Ggx;
use super::params::CombineMode;
use glam::Vec3;

/// Lower bound `P̂(μ)` of the colourless forward specular pair's directional albedo at
/// `τ_S = 1`, and its cosine-weighted mean (module docs).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct ForwardTable {
    node: [f32; MU_N],
    mean: f32,
}

impl ForwardTable {
    /// Tabulate for the forward lobe's GGX `gy` and index `eta`, with the pair's reciprocal
    /// scale `c(wo, wi) = min(1, q(wo), q(wi))` and compensation lobe in the normalised mode
    /// (neither in the additive one).
    pub(crate) fn build(
        gy: Ggx,
        eta: f32,
        table: &EnergyTable,
        q: impl Fn(Vec3) -> f32,
        mode: CombineMode,
    ) -> ForwardTable {
        let normalized = mode == CombineMode::Normalized;
        let mut raw = [0.0f32; MU_N * C2_N];
        for k in 0..MU_N {
            for j in 0..C2_N {
                let wo = super::energy::table_dir(mu_of(k), j as f32 / (C2_N - 1) as f32);
                let q_o = if normalized { q(wo).min(1.0) } else { 1.0 };
                raw[k * C2_N + j] = albedo_weighted(gy, wo, eta, true, |wi| {
                    if normalized { q_o.min(q(wi)) } else { 1.0 }
                });
            }
        }
        let mut node = [0.0f32; MU_N];
        for (k, e) in node.iter_mut().enumerate() {
            let (k0, k1) = (k.saturating_sub(1), (k + 1).min(MU_N - 1));
            let lo = raw[k0 * C2_N..(k1 + 1) * C2_N]
                .iter()
                .fold(f32::INFINITY, |a, &b| a.min(b));
            // The compensation lobe's albedo `1 − ê_p` is itself linear between the nodes.
            let comp = if normalized {
                (1.0 - table.pair_node(k)).max(0.0)
            } else {
                0.0
            };
            *e = ((lo * 0.98 - 0.005).max(0.0) + comp).min(1.0);
        }
        ForwardTable {
            mean: cosine_mean(&node).clamp(0.0, 1.0),
            node,
        }
    }

    /// `P̂(|w_z|)`, `w` in the fibre frame.
    #[inline]
    pub(crate) fn at(&self, w: Vec3) -> f32 {
        lerp_nodes(&self.node, w)
    }

    /// `P̄ = ∫ P̂(μ) 2μ dμ`.
    #[inline]
    pub(crate) fn mean(&self) -> f32 {
        self.mean
    }
}

/// A family's cosine-weighted mean albedos as a layer (module docs): `R̄ = spec_r + S body_r`
/// back to the side the light came from, `T̄ = spec_t + S body_t` on through the yarn, per
/// channel, scaled so that `R̄ + T̄ ≤ 1` at `S = 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LayerAlbedo {
    spec_r: Vec3,
    body_r: Vec3,
    spec_t: Vec3,
    body_t: Vec3,
}

impl LayerAlbedo {
    /// The layer albedos of a family's lobes, with its forward table's mean `P̄`.
    pub(crate) fn of(l: &FamilyLobes, forward_mean: f32) -> LayerAlbedo {
        let ex = l.table.reflection_mean();
        let (ws, wb_r, wt, wb_t) = match l.mode {
            CombineMode::Normalized => (
                l.beta,
                (1.0 - l.beta) * l.m_r,
                l.beta,
                (1.0 - l.beta) * (1.0 - l.m_r),
            ),
            CombineMode::Additive => (l.m_r, l.m_r, 1.0 - l.m_r, 1.0 - l.m_r),
        };
        let mut a = LayerAlbedo {
            spec_r: l.spec_x.k * (ws * ex),
            body_r: l.body_x.albedo() * wb_r,
            spec_t: l.spec_y.k * (wt * forward_mean),
            body_t: l.body_y.rho * wb_t,
        };
        let sum = a.spec_r + a.body_r + a.spec_t + a.body_t;
        let scale = Vec3::ONE / sum.max(Vec3::ONE);
        a.spec_r *= scale;
        a.body_r *= scale;
        a.spec_t *= scale;
        a.body_t *= scale;
        a
    }

    /// `(R̄, T̄)` with the AO factor `ao` on the body parts.
    #[inline]
    pub(crate) fn at(&self, ao: f32) -> (Vec3, Vec3) {
        (
            self.spec_r + self.body_r * ao,
            self.spec_t + self.body_t * ao,
        )
    }
}

/// The multiple-scattering data of a family: its own forward table and layer albedos, and the
/// crossing family's layer albedos (built once per material, `WovenMaterial`).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct MultipleScattering {
    pub(crate) forward: ForwardTable,
    pub(crate) own: LayerAlbedo,
    pub(crate) other: LayerAlbedo,
}

/// The per-vertex part of the lobe, per channel: the `wi` factor `g(wi) = s_S P̂(wi) + s_B` and
/// the two sides' `C g(wo) / π` (all 0: off, or nothing lost).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct MsView {
    /// `a_S k_Sy / sqrt(L̄)`.
    pub(crate) s_s: Vec3,
    /// `a_B ρ_y / sqrt(L̄)`.
    pub(crate) s_b: Vec3,
    /// `C_R g(wo) / π` (near side of `n_g`).
    pub(crate) near: Vec3,
    /// `C_T g(wo) / π` (far side).
    pub(crate) far: Vec3,
}

impl MultipleScattering {
    /// The lobe's terms at a yarn point (`a_S`, `a_B` the white losses' weights, module docs)
    /// for `wo_f` (oriented fibre frame), with the hit family's forward colours `k_Sy`, `ρ_y`,
    /// and `π sqrt(L̄)` per channel (a side's albedo is its `C g(wo) / π` times this); `None`
    /// when nothing is lost (`L̄ = 0`).
    #[inline]
    pub(crate) fn view(
        &self,
        a_s: f32,
        a_b: f32,
        ao: f32,
        (k_y, rho_y): (Vec3, Vec3),
        wo_f: Vec3,
    ) -> Option<(MsView, Vec3)> {
        let (cs, cb) = (k_y * a_s, rho_y * a_b);
        let lbar = cs * self.forward.mean() + cb;
        if lbar.max_element() <= 1e-7 {
            return None;
        }
        let inv = Vec3::new(inv_sqrt(lbar.x), inv_sqrt(lbar.y), inv_sqrt(lbar.z));
        let (s_s, s_b) = (cs * inv, cb * inv);
        let g_o = s_s * self.forward.at(wo_f) + s_b;
        let (r1, t1) = self.own.at(ao);
        let (r2, t2) = self.other.at(ao);
        let k = g_o * crate::math::INV_PI / (Vec3::ONE - r1 * r2);
        Some((
            MsView {
                s_s,
                s_b,
                near: k * r2 * t1,
                far: k * t2,
            },
            lbar * inv * core::f32::consts::PI,
        ))
    }
}

/// `1 / sqrt(x)`, 0 for `x ≤ 0` (a channel with nothing lost).
#[inline(always)]
fn inv_sqrt(x: f32) -> f32 {
    if x > 0.0 {
        1.0 / crate::math::sqrt(x)
    } else {
        0.0
    }
}

impl MsView {
    /// Whether the lobe is present (something is lost at this point).
    #[inline(always)]
    pub(crate) fn is_on(&self) -> bool {
        (self.s_s + self.s_b).max_element() > 0.0
    }

    /// `g(wi)` per channel for `wi_f` in the oriented fibre frame.
    #[inline(always)]
    pub(crate) fn g(&self, forward: &ForwardTable, wi_f: Vec3) -> Vec3 {
        self.s_s * forward.at(wi_f) + self.s_b
    }
}
