//! Upper bounds of the specular lobes' directional albedos, tabulated once per yarn family: the
//! energy-normalised combination's factor `q` and the specular compensation lobe (docs/model.md §5.8).

use super::fresnel::fresnel_dielectric;
use super::ggx::{Ggx, reflect};
use glam::{Vec2, Vec3};

pub(crate) const MU_N: usize = 24;
pub(crate) const C2_N: usize = 5;
const MU_MIN: f32 = 0.001;
const STRATA: usize = 16;

/// Upper bounds of the colourless directional albedos of `f_x^S` (over `cos θ` and `cos² φ`, it
/// is anisotropic) and `f_y^S` (over `cos θ`), built once per yarn family by stratified
/// visible-normal quadrature (256 samples per entry) and read conservatively: the maximum of
/// the surrounding entries, times 1.02, plus 0.005.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct EnergyTable {
    ex: [f32; MU_N * C2_N],
    ey: [f32; MU_N],
    /// Per `cos θ` node: `min(1, Ê_x + Ê_y)` (maximised over azimuth and the neighbouring nodes);
    /// interpolated linearly, an upper bound `ê_p(μ)` of the white specular pair's albedo, for
    /// the compensation lobe.
    ep: [f32; MU_N],
    /// `∫ ê_p(μ) 2μ dμ` over `[0, 1]`, exact for the piecewise-linear `ê_p`.
    ep_avg: f32,
    /// `sqrt(1 − ê_avg)`, the compensation's normalisation (built once, not per sample).
    pub(crate) sqrt_rest: f32,
}

/// The table direction of node `(cos θ = mu, cos² φ = c2)`.
#[inline]
pub(crate) fn table_dir(mu: f32, c2: f32) -> Vec3 {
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

/// `cos θ` of node `k`.
#[inline]
pub(crate) fn mu_of(k: usize) -> f32 {
    MU_MIN + (1.0 - MU_MIN) * k as f32 / (MU_N - 1) as f32
}

impl EnergyTable {
    /// Tabulate `Ê_x` for the reflection GGX `gx` and `Ê_y` for the transmission GGX `gy`.
    pub(crate) fn build(gx: Ggx, gy: Ggx, eta: f32) -> EnergyTable {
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
        let ep_avg = cosine_mean(&node).clamp(0.0, 1.0);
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
    pub(crate) fn compensation(&self, w: Vec3) -> f32 {
        let rest = 1.0 - self.ep_avg;
        if rest <= 1e-6 {
            return 0.0;
        }
        (1.0 - lerp_nodes(&self.ep, w)).max(0.0) / self.sqrt_rest
    }

    /// Stratified estimate of `E[F G1(wi)]` (reflection) or `E[(1 − F)² G1(w̃i)]` (mirrored
    /// transmission) over visible normals: the colourless directional albedo.
    fn albedo(g: Ggx, wo: Vec3, eta: f32, transmit: bool) -> f32 {
        albedo_weighted(g, wo, eta, transmit, |_| 1.0)
    }

    /// `ê_p` at node `k` (the white specular pair's albedo bound, [`EnergyTable::compensation`]).
    #[inline]
    pub(crate) fn pair_node(&self, k: usize) -> f32 {
        self.ep[k]
    }

    /// The cosine-weighted mean over directions of the colourless `f_x^S` albedo estimates
    /// (not the bounds): `∫ E_x(μ) 2μ dμ`, averaged over the azimuth nodes.
    pub(crate) fn reflection_mean(&self) -> f32 {
        let mut node = [0.0f32; MU_N];
        for (k, e) in node.iter_mut().enumerate() {
            *e = self.ex[k * C2_N..(k + 1) * C2_N].iter().sum::<f32>() / C2_N as f32;
        }
        cosine_mean(&node)
    }

    #[inline]
    fn upper(v: f32) -> f32 {
        (v * 1.02 + 0.005).min(1.0)
    }
}

/// Stratified estimate over visible normals of `E[F G1(wi) w(wi)]` (reflection) or
/// `E[(1 − F)² G1(w̃i) w(w̃i)]` (mirrored transmission, `w̃i` the mirrored direction above the
/// plane): the colourless directional albedo of the lobe with the extra reciprocal weight `w`.
pub(crate) fn albedo_weighted(
    g: Ggx,
    wo: Vec3,
    eta: f32,
    transmit: bool,
    weight: impl Fn(Vec3) -> f32,
) -> f32 {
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
            sum += e * g.g1(wr) * weight(wr);
        }
    }
    sum / (STRATA * STRATA) as f32
}

/// `∫ e(μ) 2μ dμ` over `[0, 1]` of the piecewise-linear function through the nodes
/// (`e_0` constant on `[0, μ_0]`), exactly (in `f64`).
pub(crate) fn cosine_mean(node: &[f32; MU_N]) -> f32 {
    let m0 = mu_of(0) as f64;
    let mut avg = node[0] as f64 * m0 * m0;
    for k in 0..MU_N - 1 {
        let (a, b) = (mu_of(k) as f64, mu_of(k + 1) as f64);
        let (ea, eb) = (node[k] as f64, node[k + 1] as f64);
        avg += ea * (b * b - a * a)
            + (eb - ea) / (b - a) * (2.0 * (b * b * b - a * a * a) / 3.0 - a * (b * b - a * a));
    }
    avg as f32
}

/// The piecewise-linear function through the nodes at `|w_z|` (clamped to the node range).
#[inline]
pub(crate) fn lerp_nodes(node: &[f32; MU_N], w: Vec3) -> f32 {
    let mu = w.z.abs().clamp(MU_MIN, 1.0);
    let p = (mu - MU_MIN) / (1.0 - MU_MIN) * (MU_N - 1) as f32;
    let k = node_index(p, MU_N - 2);
    let t = (p - k as f32).clamp(0.0, 1.0);
    node[k] + (node[k + 1] - node[k]) * t
}

impl EnergyTable {
    #[cfg(test)]
    /// Conservative `Ê_x(w)` and `Ê_y(w)` for a direction in the fibre frame (either side).
    #[inline]
    pub(crate) fn bounds(&self, w: Vec3) -> (f32, f32) {
        self.cell_bounds(Self::cell(w))
    }

    /// The table cell `k0 · C2_N + j0` of a direction: `k0` its `cos θ` node, `j0` its `cos² φ`
    /// node (the bounds are constant on a cell: the maximum of its four corners).
    #[inline(always)]
    pub(crate) fn cell(w: Vec3) -> usize {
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
    pub(crate) fn cell_bounds(&self, cell: usize) -> (f32, f32) {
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
