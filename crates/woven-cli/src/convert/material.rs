//! `[material.<name>]`: the renderer material of each kind (the woven kind's in `woven.rs`).

use glam::Vec3;
use toml::Spanned;
use woven_render::{Material, Metal};

use super::{Cx, WovenEntry, woven};
use crate::scene_file::MaterialDesc;
use crate::scene_file::material::MaterialKind;

/// The renderer material of one `[material.<name>]`; a woven material's parameters and
/// pattern report also go to `woven`.
pub(super) fn material(
    cx: &mut Cx<'_>,
    name: &Spanned<String>,
    m: &Spanned<MaterialDesc>,
    woven: &mut Vec<WovenEntry>,
    metres: f32,
) -> Option<Material> {
    let key = format!("material.{}", name.get_ref());
    let k = |s: &str| format!("{key}.{s}");
    Some(match &m.get_ref().kind {
        MaterialKind::Diffuse(d) => Material::Diffuse {
            reflectance: cx.vec3(&d.albedo, &k("albedo"), 0.0, 1.0, Vec3::splat(0.5)),
            texture: None,
        },
        MaterialKind::Conductor(d) => {
            let metals = [
                ("gold", Metal::Gold),
                ("silver", Metal::Silver),
                ("copper", Metal::Copper),
                ("aluminium", Metal::Aluminium),
            ];
            let metal = cx.pick(&d.metal, &k("metal"), &metals, Metal::Aluminium);
            let (mut eta, mut kk) = metal.eta_k();
            eta = cx.vec3(&d.eta, &k("eta"), 1e-3, 100.0, eta);
            kk = cx.vec3(&d.k, &k("k"), 0.0, 100.0, kk);
            Material::Conductor {
                eta,
                k: kk,
                roughness: cx.range(&d.roughness, &k("roughness"), 0.0, 1.0, 0.1),
            }
        }
        MaterialKind::Dielectric(d) => Material::Dielectric {
            ior: cx.range(&d.ior, &k("ior"), 1.0, 4.0, 1.5),
            roughness: cx.range(&d.roughness, &k("roughness"), 0.0, 1.0, 0.0),
        },
        MaterialKind::ThinDielectric(d) => Material::ThinDielectric {
            ior: cx.range(&d.ior, &k("ior"), 1.0, 4.0, 1.5),
        },
        MaterialKind::Emission(d) => Material::Emission {
            radiance: cx.vec3(&d.radiance, &k("radiance"), 0.0, 1e9, Vec3::ONE),
            two_sided: d.two_sided.as_ref().is_some_and(|b| *b.get_ref()),
        },
        MaterialKind::Null(_) => Material::Null,
        MaterialKind::Woven(d, model) => {
            let (material, entry) = woven::woven(cx, name, m, d, model, &key, metres)?;
            woven.push(entry);
            material
        }
    })
}
