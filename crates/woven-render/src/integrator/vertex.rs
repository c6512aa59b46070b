//! A scattering vertex: next-event estimation, BSDF sampling and Russian roulette.

use glam::{Vec2, Vec3, Vec3A};
use woven_core::Bsdf;
use woven_core::Lambert;
use woven_core::sampling::power_heuristic;

use super::primary::Primary;
use super::shadow::{ShadowCache, offset, transmittance, woven_shadow_factor};
use super::state::{Counters, PathContext, PathState};
use crate::bsdf::{ConductorBsdf, DielectricBsdf, ThinDielectricBsdf};
use crate::hit::SurfaceHit;
use crate::material::BsdfAtHit;
use crate::sampler::Sampler;
use crate::scene::Scene;

/// Next-event estimation's light sample at `p`: a light chosen uniformly (its number skipped
/// when there is one light), then its sample (two numbers, skipped by lights that read none).
/// Draws three numbers from `sampler` in every case; `None` where the light gives no sample.
#[inline(always)]
fn sample_light(
    scene: &Scene,
    sampler: &mut Sampler,
    p: Vec3,
) -> Option<crate::light::LightSample> {
    let n_lights = scene.lights.len();
    // One light: the choice is 0 whatever the number (it is below 1); skip it.
    let k = if n_lights == 1 {
        sampler.skip::<1>();
        0
    } else {
        ((sampler.next_1d() * n_lights as f32) as usize).min(n_lights - 1)
    };
    let light = &scene.lights[k];
    // Point, spot and parallel lights ignore the sample: skip its two numbers.
    let u = if light.uses_sample() {
        sampler.next_2d()
    } else {
        sampler.skip::<2>();
        Vec2::ZERO
    };
    light.sample(p, u)
}

/// The BSDF-specific part of a scattering vertex: [`Vertex::scatter`] is compiled once per
/// BSDF type, so the per-call `match` of [`crate::bsdf::HitBsdf`] (delta test, eval, pdf, sample,
/// the woven shadow test) happens once per vertex instead of once per call.
pub(super) trait VertexBsdf: Bsdf {
    /// A woven yarn point: the inter-yarn shadow factor applies (docs/model.md §8, paper §5.3,
    /// §6.3).
    const WOVEN: bool = false;
    /// [`Bsdf::sample`] reads its `uc` (lobe choice); when false the vertex skips that number
    /// of the stream instead of converting it (`tests::uc_free_bsdfs_ignore_uc`).
    const USES_UC: bool = true;

    /// Only delta lobes (no next-event estimation).
    #[inline(always)]
    fn delta_only(&self) -> bool {
        false
    }

    /// `(f · |cos θi|, pdf)` in one call, for BSDFs that compute both from shared terms.
    #[inline(always)]
    fn eval_with_pdf(&self, _wo: Vec3, _wi: Vec3) -> Option<(Vec3, f32)> {
        None
    }

    /// `(f · |cos θi|, pdf)` for a light sample; the pdf only where it comes with the value
    /// (otherwise [`Bsdf::pdf`] is called when MIS needs it; a delta light needs none).
    #[inline(always)]
    fn eval_for_light(&self, wo: Vec3, wi: Vec3, delta_light: bool) -> (Vec3, Option<f32>) {
        if !delta_light && let Some((f, pdf)) = self.eval_with_pdf(wo, wi) {
            return (f, Some(pdf));
        }
        (self.eval(wo, wi), None)
    }
}

impl VertexBsdf for Lambert {
    const USES_UC: bool = false;
}

impl VertexBsdf for ConductorBsdf {
    const USES_UC: bool = false;
    #[inline(always)]
    fn delta_only(&self) -> bool {
        self.is_delta()
    }
    /// Eval and pdf share the half vector, `D` and `Λ(wo)`.
    #[inline(always)]
    fn eval_with_pdf(&self, wo: Vec3, wi: Vec3) -> Option<(Vec3, f32)> {
        Some(self.eval_pdf(wo, wi))
    }
}

impl VertexBsdf for DielectricBsdf {
    #[inline(always)]
    fn delta_only(&self) -> bool {
        self.is_delta()
    }
}

impl VertexBsdf for ThinDielectricBsdf {
    #[inline(always)]
    fn delta_only(&self) -> bool {
        true
    }
}

impl VertexBsdf for woven_core::YarnPoint<'_> {
    const WOVEN: bool = true;
    /// The BYSDF gives eval and pdf in one call.
    #[inline(always)]
    fn eval_with_pdf(&self, wo: Vec3, wi: Vec3) -> Option<(Vec3, f32)> {
        Some(self.eval_pdf(wo, wi))
    }
}

impl VertexBsdf for crate::bsdf::ExplicitYarnHit<'_> {}

/// A scattering vertex of the path: what [`Vertex::scatter`] reads besides the path state.
pub(super) struct Vertex<'a, 's> {
    pub(super) cx: &'a PathContext<'s>,
    pub(super) hit: &'a SurfaceHit,
}

impl<'s> Vertex<'_, 's> {
    /// The scattering vertex with BSDF `b` (the variant inside `bh.bsdf`): the first-hit
    /// record, the depth cap, next-event estimation, BSDF sampling and Russian roulette; updates
    /// `st` for the next ray. False when the path ends here.
    #[inline(always)]
    pub(super) fn scatter<B: VertexBsdf, const AOV: bool>(
        &self,
        b: &B,
        bh: &BsdfAtHit<'_>,
        st: &mut PathState,
        sampler: &mut Sampler,
        counters: &mut Counters,
        primary: &mut Primary,
    ) -> bool {
        if !AOV {
            primary.hit |= st.bounces == 0;
        } else if st.bounces == 0 && !primary.hit {
            primary.record_scatter(bh, &self.hit.ctx, st.travelled);
        }
        if st.bounces >= self.cx.opts.max_depth {
            return false;
        }
        let (scene, hit, opts) = (self.cx.scene, self.hit, self.cx.opts);
        let frame = &bh.frame;
        let ctx = &hit.ctx;
        let n_lights = scene.lights.len();
        let p = ctx.position;
        let ng = ctx.geometric_normal;
        let wo_l = frame.to_local(ctx.wo);
        let mut shadow_cache: ShadowCache = None;
        let shadow = |wi: Vec3, cache: &mut ShadowCache| {
            if B::WOVEN {
                woven_shadow_factor(scene, bh, hit, wo_l, wi, cache)
            } else {
                1.0
            }
        };

        // Next-event estimation.
        if n_lights > 0 && !b.delta_only() && !opts.bsdf_only {
            if let Some(ls) = sample_light(scene, sampler, p) {
                let wi_l = frame.to_local(ls.wi);
                let (f, pdf_b) = b.eval_for_light(wo_l, wi_l, ls.delta);
                // The woven shadow test only where the light sample can contribute.
                let f = if f.max_element() > 0.0 && ls.pdf > 0.0 {
                    f * shadow(ls.wi, &mut shadow_cache)
                } else {
                    f
                };
                if f.max_element() > 0.0 && ls.pdf > 0.0 {
                    let origin = offset(p, ng, ls.wi, hit.eps);
                    let tr = transmittance(scene, origin, ls.wi, ls.dist, hit.slot, opts, counters);
                    if tr.max_element() > 0.0 {
                        let pl = ls.pdf * self.cx.light_pdf;
                        let w = if ls.delta {
                            1.0
                        } else {
                            let pdf_b = pdf_b.unwrap_or_else(|| b.pdf(wo_l, wi_l));
                            power_heuristic(pl, pdf_b)
                        };
                        st.l += st.beta
                            * Vec3A::from(f)
                            * Vec3A::from(ls.li)
                            * Vec3A::from(tr)
                            * (w / pl);
                    }
                }
            }
        } else {
            // Keep the random stream aligned between delta and non-delta vertices.
            sampler.skip::<3>();
        }

        // BSDF sampling.
        let uc = if B::USES_UC {
            sampler.next_1d()
        } else {
            sampler.skip::<1>();
            0.0
        };
        let u = sampler.next_2d();
        let Some(bs) = b.sample(wo_l, uc, u) else {
            return false;
        };
        let wi = frame.to_world(bs.wi).normalize();
        if AOV && st.bounces == 0 && bh.bsdf.albedo().is_none() {
            primary.albedo = bs.weight;
        }
        st.beta *= Vec3A::from(bs.weight) * shadow(wi, &mut shadow_cache);
        if !(st.beta.max_element() > 0.0) {
            return false;
        }
        st.prev_pdf = bs.pdf;
        st.prev_delta = bs.delta;
        st.prev_p = p;
        st.bounces += 1;
        st.o = offset(p, ng, wi, hit.eps);
        st.d = wi;
        st.skip = hit.slot;

        // Russian roulette.
        if st.bounces >= opts.rr_depth {
            let q = st.beta.max_element().min(0.95);
            let ur = sampler.next_1d();
            if ur >= q {
                return false;
            }
            st.beta /= q;
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The BSDFs marked `USES_UC = false` give the same sample for any `uc` (so skipping the
    /// number does not change an image), over directions on both sides and many `u`.
    #[test]
    fn uc_free_bsdfs_ignore_uc() {
        fn check<B: VertexBsdf>(b: &B) {
            assert!(!B::USES_UC);
            let mut n = 0;
            for i in 0..16 {
                let t = 0.05 + 0.1 * i as f32;
                for side in [1.0f32, -1.0] {
                    let wo = Vec3::new(t.cos() * 0.6, t.sin() * 0.6, side * 0.8).normalize();
                    for j in 0..16 {
                        let u =
                            Vec2::new((j as f32 + 0.5) / 16.0, ((j * 7 % 16) as f32 + 0.5) / 16.0);
                        let a = b.sample(wo, 0.01, u);
                        let c = b.sample(wo, 0.99, u);
                        match (a, c) {
                            (None, None) => {}
                            (Some(a), Some(c)) => {
                                assert_eq!(
                                    (a.wi, a.weight, a.pdf, a.delta),
                                    (c.wi, c.weight, c.pdf, c.delta)
                                );
                                n += 1;
                            }
                            _ => panic!("uc changed whether a sample exists"),
                        }
                    }
                }
            }
            assert!(n > 100, "only {n} samples compared");
        }
        check(&Lambert {
            albedo: Vec3::new(0.8, 0.5, 0.2),
        });
        for alpha in [0.0, 0.3] {
            check(&ConductorBsdf {
                eta: Vec3::new(0.143, 0.374, 1.442),
                k: Vec3::new(3.983, 2.385, 1.603),
                alpha,
            });
        }
    }
}
