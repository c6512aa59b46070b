//! Diagnostic (temporary).
use glam::{Vec2, Vec3};
use woven_core::bsdf::Bsdf;
use woven_core::bysdf::{CombineMode, FamilyLobes, YarnAppearance, YarnBsdf};
use woven_core::testing::Pcg32;
use woven_core::weave::mapping::MeshPoint;
use woven_core::weave::pattern::WeavePattern;
use woven_core::woven::{Resolved, WovenMaterial, WovenParams};

fn white() -> YarnAppearance {
    YarnAppearance {
        spec_colour: Vec3::ONE,
        trans_colour: Vec3::ONE,
        body_reflection: Vec3::ONE,
        body_transmission: Vec3::ONE,
        sigma_spec_r: 0.0,
        sigma_body_r: 0.0,
        ao_floor_ply: 1.0,
        ao_floor_fibre: 1.0,
        ..YarnAppearance::default()
    }
}

fn albedo<B: Bsdf>(b: &B, wo: Vec3, rng: &mut Pcg32, n: usize) -> f64 {
    let mut acc = 0.0;
    for _ in 0..n {
        if let Some(s) = b.sample(wo, rng.f32(), rng.vec2()) {
            acc += s.weight.x as f64;
        }
    }
    acc / n as f64
}

#[test]
fn diag() {
    for detail in [true, false] {
        let mut p = WovenParams::new(WeavePattern::plain(), 8.0, 8.0);
        p.weave.radius_warp = 0.45;
        p.weave.radius_weft = 0.45;
        p.shadowing = false;
        p.fibre_detail = detail;
        p.warp.appearance = white();
        p.weft.appearance = white();
        let m = WovenMaterial::new(p).unwrap();
        let wo = Vec3::new(0.0, 0.6, 0.8);
        let a = white();
        let variants = [
            ("all", a),
            ("spec pair", YarnAppearance { beta: 1.0, ..a }),
            ("spec_x only", YarnAppearance { beta: 1.0, trans_colour: Vec3::ZERO, ..a }),
            ("spec_y only", YarnAppearance { beta: 1.0, spec_colour: Vec3::ZERO, ..a }),
            ("body_x", YarnAppearance { beta: 0.0, m_r: 1.0, ..a }),
            ("body_y", YarnAppearance { beta: 0.0, m_r: 0.0, ..a }),
        ];
        let lobes: Vec<_> = variants
            .iter()
            .map(|(n, v)| (*n, FamilyLobes::new(v, CombineMode::Normalized).unwrap()))
            .collect();
        let mut sums = vec![0.0f64; lobes.len()];
        let mut cnt = 0usize;
        let mut back = 0usize;
        let mut cosf = 0.0f64;
        let mut tilt = 0.0f64;
        let mut rng = Pcg32::new(1, 1);
        for i in 0..400 {
            let uv = Vec2::new(rng.f32(), rng.f32());
            let mp = MeshPoint { uv, dpdu: Vec3::X * 2.0, dpdv: Vec3::Y * 2.0, ng: Vec3::Z };
            let Resolved::Yarn(y) = m.resolve(&mp, wo) else { continue };
            cnt += 1;
            let fr = y.frame();
            let mut n = fr.n;
            if n.z < 0.0 { n = -n; }
            let c = n.dot(wo);
            if c <= 0.0 { back += 1; }
            cosf += c as f64;
            tilt += n.z.acos().to_degrees() as f64;
            for (k, (_, l)) in lobes.iter().enumerate() {
                let b = YarnBsdf { lobes: l, frame: fr, ng: Vec3::Z, tau_s: y.attenuation(), tau_b: y.body_attenuation(), ao: y.ao() };
                sums[k] += albedo(&b, wo, &mut rng, 2000);
            }
            let _ = i;
        }
        eprintln!("detail {detail}: {cnt} yarn points, {back} with n_f·wo<=0, mean n_f·wo {:.3}, mean tilt {:.1}°", cosf / cnt as f64, tilt / cnt as f64);
        for (k, (n, _)) in lobes.iter().enumerate() {
            eprintln!("  {n:12}: {:.4}", sums[k] / cnt as f64);
        }
    }
}
