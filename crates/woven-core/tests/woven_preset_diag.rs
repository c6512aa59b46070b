use glam::Vec3;
use woven_core::bsdf::Bsdf;
use woven_core::testing::Pcg32;
use woven_core::weave::mapping::MeshPoint;
use woven_core::woven::{Preset, Resolved, WovenMaterial, WovenParams};
#[test]
fn presets() {
    for pr in [Preset::CottonPlain, Preset::SilkSatin, Preset::PolyesterTwill, Preset::DenimTwill] {
        let m = WovenMaterial::new(WovenParams::preset(pr, 8.0, 8.0)).unwrap();
        let wo = Vec3::new(0.0, 0.6, 0.8);
        let mut rng = Pcg32::new(3, 3);
        let (mut n, mut acc, mut refl, mut ao, mut tb) = (0, Vec3::ZERO, Vec3::ZERO, 0.0, 0.0);
        while n < 300 {
            let mp = MeshPoint::flat(rng.vec2(), 2.0, 2.0);
            let Resolved::Yarn(y) = m.resolve(&mp, wo) else { continue };
            n += 1; ao += y.ao(); tb += y.body_attenuation();
            for _ in 0..1000 {
                if let Some(s) = y.sample(wo, rng.f32(), rng.vec2()) {
                    acc += s.weight;
                    if s.wi.z > 0.0 { refl += s.weight; }
                }
            }
        }
        let k = 1.0 / (n as f32 * 1000.0);
        eprintln!("{pr:?}: albedo {:.3?} (reflected {:.3?}), mean AO {:.3}, mean tau_B {:.3}", acc * k, refl * k, ao / n as f32, tb / n as f32);
    }
}
