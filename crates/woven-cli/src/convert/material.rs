//! `[material.<name>]` of every kind but `woven` (see `woven.rs`).

use glam::Vec3;
use woven_render::{Material, Metal};

use super::Cx;
use crate::scene_file::MaterialDesc;

pub(super) fn plain_material(
    cx: &mut Cx<'_>,
    d: &MaterialDesc,
    kind: &str,
    key: &str,
) -> Option<Material> {
    let k = |s: &str| format!("{key}.{s}");
    Some(match kind {
        "diffuse" => Material::Diffuse {
            reflectance: cx.vec3(&d.albedo, &k("albedo"), 0.0, 1.0, Vec3::splat(0.5)),
            texture: None,
        },
        "conductor" => {
            let (mut eta, mut kk) = Metal::Aluminium.eta_k();
            if let Some(m) = &d.metal {
                let metal = match cx.choice(
                    &d.metal,
                    &k("metal"),
                    &["gold", "silver", "copper", "aluminium"],
                    "aluminium",
                ) {
                    "gold" => Metal::Gold,
                    "silver" => Metal::Silver,
                    "copper" => Metal::Copper,
                    _ => Metal::Aluminium,
                };
                let _ = m;
                (eta, kk) = metal.eta_k();
            }
            eta = cx.vec3(&d.eta, &k("eta"), 1e-3, 100.0, eta);
            kk = cx.vec3(&d.k, &k("k"), 0.0, 100.0, kk);
            Material::Conductor {
                eta,
                k: kk,
                roughness: cx.range(&d.roughness, &k("roughness"), 0.0, 1.0, 0.1),
            }
        }
        "dielectric" => Material::Dielectric {
            ior: cx.range(&d.ior, &k("ior"), 1.0, 4.0, 1.5),
            roughness: cx.range(&d.roughness, &k("roughness"), 0.0, 1.0, 0.0),
        },
        "thin_dielectric" => Material::ThinDielectric {
            ior: cx.range(&d.ior, &k("ior"), 1.0, 4.0, 1.5),
        },
        "emission" => Material::Emission {
            radiance: cx.vec3(&d.radiance, &k("radiance"), 0.0, 1e9, Vec3::ONE),
            two_sided: d.two_sided.as_ref().is_some_and(|b| *b.get_ref()),
        },
        "null" => Material::Null,
        _ => return None,
    })
}
