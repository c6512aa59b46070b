//! Property tests (proptest): for any parameters in range and any directions, the BYSDF's
//! `eval`, `pdf` and `sample` are finite and non-negative, samples are unit vectors with
//! `weight = eval/pdf`, and out-of-range parameters are refused rather than accepted.

use crate::bsdf::Bsdf;
use crate::bysdf::family::FamilyLobes;
use crate::bysdf::params::CombineMode;
use crate::bysdf::params::YarnAppearance;
use crate::bysdf::yarn::YarnBsdf;
use crate::frame::Frame;
use glam::{Vec2, Vec3};
use proptest::prelude::*;

fn unit(x: f32, y: f32, z: f32) -> Option<Vec3> {
    let v = Vec3::new(x, y, z);
    (v.length() > 1e-3).then(|| v.normalize())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn bysdf_outputs_are_finite_and_consistent(
        ax in 0.05f32..=1.0, ay in 0.05f32..=1.0, a_y in 0.05f32..=1.0, eta in 1.0f32..=3.0,
        beta in 0.0f32..=1.0, m_r in 0.0f32..=1.0, c in 0.0f32..=1.0,
        tau_s in 0.0f32..=1.0, tau_b in 0.0f32..=1.0, ao in 0.0f32..=1.0, additive in any::<bool>(),
        n in (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
        t in (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
        wo in (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
        wi in (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
        uc in 0.0f32..1.0, u in (0.0f32..1.0, 0.0f32..1.0),
    ) {
        let (Some(n), Some(t), Some(wo), Some(wi)) =
            (unit(n.0, n.1, n.2), unit(t.0, t.1, t.2), unit(wo.0, wo.1, wo.2), unit(wi.0, wi.1, wi.2))
        else {
            return Ok(());
        };
        let app = YarnAppearance {
            eta,
            spec_colour: Vec3::splat(c),
            spec_roughness: Vec2::new(ax, ay),
            trans_colour: Vec3::splat(1.0 - c),
            trans_roughness: a_y,
            body_reflection: Vec3::new(c, 0.5, 1.0 - c),
            body_transmission: Vec3::splat(c),
            m_r,
            beta,
            ..YarnAppearance::default()
        };
        let mode = if additive { CombineMode::Additive } else { CombineMode::Normalized };
        let lobes = FamilyLobes::new(&app, mode).unwrap();
        let b = YarnBsdf { lobes: &lobes, frame: Frame::from_normal_tangent(n, t), ng: Vec3::Z, tau_s, tau_b, ao };
        let f = b.eval(wo, wi);
        let p = b.pdf(wo, wi);
        prop_assert!(f.is_finite() && f.min_element() >= 0.0, "{f:?}");
        prop_assert!(p.is_finite() && p >= 0.0, "{p}");
        if let Some(s) = b.sample(wo, uc, Vec2::new(u.0, u.1)) {
            prop_assert!((s.wi.length() - 1.0).abs() < 1e-4);
            prop_assert!(s.weight.is_finite() && s.weight.min_element() >= 0.0 && s.pdf > 0.0);
            prop_assert!((s.pdf - b.pdf(wo, s.wi)).abs() <= 1e-4 * s.pdf.max(1.0));
            let r = b.eval(wo, s.wi) / s.pdf;
            prop_assert!((r - s.weight).abs().max_element() <= 1e-3 * r.max_element().max(1e-3));
        }
    }

    #[test]
    fn out_of_range_appearance_is_refused(v in prop_oneof![-10.0f32..-1e-3, 1.001f32..10.0]) {
        let app = YarnAppearance { beta: v, ..YarnAppearance::default() };
        prop_assert!(FamilyLobes::new(&app, CombineMode::Normalized).is_err());
        let app = YarnAppearance { spec_roughness: Vec2::new(0.3, v), ..YarnAppearance::default() };
        prop_assert!(FamilyLobes::new(&app, CombineMode::Normalized).is_err());
    }
}
