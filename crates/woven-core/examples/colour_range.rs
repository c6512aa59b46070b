//! The reflectance a family colour can reach (docs/model.md §13): for each pattern and set of
//! lobe parameters, the warp's reflectance at normal view with the body albedo at 0 and at 1,
//! and its transmittance at albedo 1, without and with the multiple-scattering lobe
//! (docs/model.md §5.12).
//!
//! `cargo run --release -p woven-core --example colour_range`

use woven_core::{Face, WeavePattern, WovenMaterial, WovenParams};

fn main() {
    let patterns = [
        ("plain", WeavePattern::plain()),
        (
            "twill 2/2",
            WeavePattern::twill(2, 2, 1, Face::Warp).expect("twill"),
        ),
        (
            "satin 5",
            WeavePattern::satin(5, 2, Face::Warp).expect("satin"),
        ),
    ];
    // (beta, m_r, ply AO floor, fibre AO floor)
    let sets = [
        (0.5, 0.5, 0.6, 0.5),
        (0.5, 0.9, 0.8, 0.8),
        (0.3, 0.9, 0.8, 0.8),
        (0.2, 0.8, 0.8, 0.8),
        (0.1, 0.9, 0.9, 0.9),
        (0.05, 1.0, 1.0, 1.0),
    ];
    println!(
        "| pattern | beta | m_r | AO floors | reflectance at albedo 0 .. 1 | transmittance at 1 | with multiple scattering: reflectance 0 .. 1 | transmittance at 1 |"
    );
    println!("|---|---:|---:|---|---|---:|---|---:|");
    for (name, pattern) in &patterns {
        for &(beta, m_r, tp, tf) in &sets {
            let mut p = WovenParams::new(pattern.clone(), 8.0, 8.0);
            for f in [&mut p.warp, &mut p.weft] {
                f.appearance.beta = beta;
                f.appearance.m_r = m_r;
                f.appearance.ao_floor_ply = tp;
                f.appearance.ao_floor_fibre = tf;
                f.appearance.body_reflection = woven_core::glam::Vec3::ONE;
                f.appearance.body_transmission = woven_core::glam::Vec3::ONE;
            }
            let r = WovenMaterial::new(p.clone())
                .expect("valid parameters")
                .reflectance()[0];
            p.multiple_scattering = true;
            let rm = WovenMaterial::new(p)
                .expect("valid parameters")
                .reflectance()[0];
            println!(
                "| {name} | {beta} | {m_r} | {tp} / {tf} | {:.3} .. {:.3} | {:.3} | {:.3} .. {:.3} | {:.3} |",
                r.range[0].x,
                r.range[1].x,
                r.transmittance.x,
                rm.range[0].x,
                rm.range[1].x,
                rm.transmittance.x
            );
        }
    }
}
