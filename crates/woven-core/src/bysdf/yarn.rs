//! The BYSDF at one yarn point ([`YarnBsdf`]) and its `wo`-dependent terms ([`ViewTerms`]):
//! lobe selection, `eval`, `pdf` and `sample` (docs/model.md §5.7–§5.9; paper §5.1, §6.1).

use super::family::{FamilyLobes, lum};
use super::fresnel::fresnel_dielectric;
use super::lobe::BodyReflection;
use super::multiple_scattering::MsView;
use super::params::CombineMode;
use crate::bsdf::{Bsdf, BsdfSample};
use crate::frame::Frame;
use glam::{Vec2, Vec3};

/// The BYSDF at one yarn point: the family's lobes plus the per-hit fibre frame, geometric
/// normal, attenuations and AO (docs/model.md §5). Directions in the mesh's local shading frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct YarnBsdf<'a> {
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

/// The `wo`-dependent terms of a [`YarnBsdf`], computed once per path vertex (docs/model.md §5.9:
/// the lobe-selection probabilities depend on `wo` and the shading point only): the fibre
/// frame's orientation, `wo` in the oriented fibre frame, the side of `n_g`, the lobe weights
/// and probabilities (with `F(wo_z)`, `q(wo)` and the compensation's `g(wo)` inside), and both
/// GGX masking terms `G1(wo)`. With them [`YarnBsdf::eval_with`], [`YarnBsdf::pdf_with`],
/// [`YarnBsdf::eval_pdf_with`] and [`YarnBsdf::sample_with`] do only the `wi`-dependent work.
/// [`YarnBsdf`]'s own [`Bsdf`] methods build one per call, so both routes give the same values
/// bit for bit.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ViewTerms {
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
    /// The multiple-scattering lobe's terms (docs/model.md §5.12; all 0: off or nothing lost).
    ms: MsView,
}

impl ViewTerms {
    #[cfg(test)]
    /// The lobe probabilities `(p_Sx, p_Sy, p_Bx, p_By, p_C)`.
    pub(crate) fn probs(&self) -> [f32; 5] {
        self.p
    }

    /// The same terms, answering [`Self::is_for`] for the caller's `wo` (of which the terms'
    /// own `wo` is the unit direction, the [`Bsdf`] contract).
    #[inline(always)]
    pub(crate) fn answering(mut self, wo: Vec3) -> ViewTerms {
        self.wo = wo;
        self
    }

    /// Whether these terms were computed for exactly this `wo` (bitwise).
    #[inline(always)]
    pub(crate) fn is_for(&self, wo: Vec3) -> bool {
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

    /// The multiple-scattering lobe's terms at this point for `wo_f` (docs/model.md §5.12):
    /// the white losses' weights `a_S`, `a_B` from `τ`, AO and the splits.
    #[inline]
    fn ms_view(&self, wo_f: Vec3) -> Option<(MsView, Vec3)> {
        let l = self.lobes;
        let ms = l.ms.as_ref()?;
        let (a_s, a_b) = match l.mode {
            CombineMode::Normalized => (
                l.beta * (1.0 - self.tau_s),
                (1.0 - l.beta) * self.ao * (1.0 - l.m_r) * (1.0 - self.tau_b),
            ),
            CombineMode::Additive => (
                (1.0 - l.m_r) * (1.0 - self.tau_s),
                (1.0 - l.m_r) * self.ao * (1.0 - self.tau_b),
            ),
        };
        ms.view(a_s, a_b, self.ao, (l.spec_y.k, l.body_y.rho), wo_f)
    }

    /// Lobe selection probabilities `(p_Sx, p_Sy, p_Bx, p_By, p_C)` for `wo_f` (fibre frame,
    /// `z > 0`), with `q(wo)` (1 in the additive mode) and the compensation factor `g(wo)` (0
    /// when the compensation is off) they use. The multiple-scattering lobe `ms` shares the
    /// body lobes' cosine sampler: its near side's albedo adds to `p_Bx`, its far side's to
    /// `p_C`.
    #[inline]
    fn probs(&self, w: &Weights, wo_f: Vec3, ms: &Option<(MsView, Vec3)>) -> ([f32; 5], f32, f32) {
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
        if let Some((m, albedo_scale)) = ms {
            p[2] += lum(m.near * *albedo_scale);
            p[4] += lum(m.far * *albedo_scale);
        }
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
    pub(crate) fn view_terms(&self, wo: Vec3) -> Option<ViewTerms> {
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
        let ms = self.ms_view(wo_f);
        let (p, q_o, g_o) = self.probs(&w, wo_f, &ms);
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
            ms: ms.map_or(MsView::default(), |m| m.0),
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
                let b = BodyReflection::f_up_parts(m, s, wo_f.z, wi_f.z.abs()) * w.bx;
                match &l.ms {
                    Some(ms) if v.ms.is_on() => b + v.ms.near * v.ms.g(&ms.forward, wi_f),
                    _ => b,
                }
            } else {
                let comp = if v.cg_o > 0.0 {
                    l.spec_y.k * (v.cg_o * l.table.compensation(wi_f) * crate::math::INV_PI)
                } else {
                    Vec3::ZERO
                };
                // `f_y^B.f_up(wo_f, down(wi_f))` = ρ_y/π (`down(wi_f)` is below the plane).
                let b = l.by_f * w.by + comp;
                match &l.ms {
                    Some(ms) if v.ms.is_on() => b + v.ms.far * v.ms.g(&ms.forward, wi_f),
                    _ => b,
                }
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
    pub(crate) fn eval_with(&self, v: &ViewTerms, wi: Vec3) -> Vec3 {
        match self.split(v, wi) {
            Some((wi_f, reflect)) => self.local::<true, false>(v, wi_f, reflect).0,
            None => Vec3::ZERO,
        }
    }

    /// The mixture pdf for the `wo` of `v`.
    #[inline]
    pub(crate) fn pdf_with(&self, v: &ViewTerms, wi: Vec3) -> f32 {
        match self.split(v, wi) {
            Some((wi_f, reflect)) => self.local::<false, true>(v, wi_f, reflect).1,
            None => 0.0,
        }
    }

    /// `eval` and `pdf` together for the `wo` of `v` (one half vector, one `D(h)`).
    #[inline]
    pub(crate) fn eval_pdf_with(&self, v: &ViewTerms, wi: Vec3) -> (Vec3, f32) {
        match self.split(v, wi) {
            Some((wi_f, reflect)) => self.local::<true, true>(v, wi_f, reflect),
            None => (Vec3::ZERO, 0.0),
        }
    }

    /// Sample for the `wo` of `v`: one lobe chosen with `uc` and `v`'s probabilities, then its
    /// own sampler with `u` (docs/model.md §5.9).
    #[inline]
    pub(crate) fn sample_with(&self, v: &ViewTerms, uc: f32, u: Vec2) -> Option<BsdfSample> {
        let p = &v.p;
        let l = self.lobes;
        let fr = self.oriented_frame(v.flip);
        let wo_f = v.wo_f;
        let lobe = pick_lobe(p, uc);
        let wi = if lobe == 0 {
            fr.to_world(l.spec_x.sample_up(wo_f, u)?)
        } else if lobe == 1 {
            fr.to_world(l.spec_y.sample_up(wo_f, u)?)
        } else {
            // Body lobes: a cosine sample about the fibre normal, point-mirrored (`wi → −wi`,
            // which keeps `|wi·n_f|`) when it lands on the wrong side of `n_g`.
            let want_reflect = lobe == 2;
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
}

/// The lobe that `uc` picks from the probabilities `p` (`0`: `f_x^S`, `1`: `f_y^S`, `2`: body
/// reflection, `3`: body transmission with the compensation, probability `p_By + p_C`): the
/// first whose cumulative probability exceeds `uc`. Where none does (`uc = 1`, or `uc` above a
/// sum that rounded below 1), the last lobe of positive probability, so every `uc` in
/// `[0, 1]` picks a lobe that can produce the direction (a negative or NaN `uc` counts as 0).
#[inline(always)]
pub(crate) fn pick_lobe(p: &[f32; 5], uc: f32) -> usize {
    let uc = uc.max(0.0);
    let c1 = p[0] + p[1];
    let c2 = c1 + p[2];
    if uc < p[0] {
        0
    } else if uc < c1 {
        1
    } else if uc < c2 || p[3] + p[4] <= 0.0 {
        // Past every bound with no transmission: the last lobe of positive probability.
        if uc < c2 || p[2] > 0.0 {
            2
        } else if p[1] > 0.0 {
            1
        } else {
            0
        }
    } else {
        3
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
