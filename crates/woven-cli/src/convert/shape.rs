//! `[[shape]]`: the mesh of each kind (built in or read from OBJ), planar UVs, the transform.

use glam::{Affine3A, Quat, Vec3};
use toml::Spanned;
use woven_render::Mesh;

use super::Cx;
use crate::scene_file::ShapeDesc;

pub(super) fn shape_mesh(
    cx: &mut Cx<'_>,
    s: &Spanned<ShapeDesc>,
    key: &str,
    woven: bool,
) -> Option<Mesh> {
    let d = s.get_ref();
    let k = |x: &str| format!("{key}.{x}");
    let segs = |cx: &mut Cx<'_>, default: [u32; 2]| -> [u32; 2] {
        match &d.segments {
            None => default,
            Some(v) => match v.get_ref().as_slice() {
                [n] if (1..=4096).contains(n) => [*n, *n],
                [a, b] if (1..=4096).contains(a) && (1..=4096).contains(b) => [*a, *b],
                _ => {
                    cx.err(v, &k("segments"), "one or two counts in 1..=4096");
                    default
                }
            },
        }
    };
    let kind = d.kind.as_ref().map(|x| x.get_ref().as_str())?;
    let size_n = |cx: &mut Cx<'_>, n: usize, default: &[f32]| -> Vec<f32> {
        match &d.size {
            None => default.to_vec(),
            Some(v)
                if v.get_ref().len() == n
                    && v.get_ref().iter().all(|x| x.is_finite() && *x > 0.0) =>
            {
                v.get_ref().clone()
            }
            Some(v) => {
                cx.err(v, &k("size"), format!("{n} positive numbers expected"));
                default.to_vec()
            }
        }
    };
    let result = match kind {
        "obj" => {
            let Some(p) = &d.path else {
                cx.err(s, key, "an `obj` shape needs a `path`");
                return None;
            };
            let file = cx.file(p, &k("path"))?;
            crate::mesh_io::load_obj(&file).map_err(|e| format!("{e:#}"))
        }
        "rectangle" => {
            let sz = size_n(cx, 2, &[2.0, 2.0]);
            let [a, b] = segs(cx, [1, 1]);
            Mesh::rectangle(sz[0], sz[1], a, b).map_err(|e| e.to_string())
        }
        "cuboid" => {
            let sz = size_n(cx, 3, &[1.0, 1.0, 1.0]);
            Mesh::cuboid(Vec3::new(sz[0], sz[1], sz[2])).map_err(|e| e.to_string())
        }
        "sphere" => {
            let r = cx.range(&d.radius, &k("radius"), 1e-6, 1e7, 1.0);
            let [a, b] = segs(cx, [64, 32]);
            Mesh::sphere(r, a.max(3), b.max(2)).map_err(|e| e.to_string())
        }
        "cylinder" => {
            let r = cx.range(&d.radius, &k("radius"), 1e-6, 1e7, 1.0);
            let h = cx.range(&d.height, &k("height"), 1e-6, 1e7, 1.0);
            let [a, _] = segs(cx, [64, 64]);
            Mesh::cylinder(r, h, a.max(3)).map_err(|e| e.to_string())
        }
        "disk" => {
            let r = cx.range(&d.radius, &k("radius"), 1e-6, 1e7, 1.0);
            let [a, _] = segs(cx, [64, 64]);
            Mesh::disk(r, a.max(3)).map_err(|e| e.to_string())
        }
        _ => return None,
    };
    let mut mesh = match result {
        Ok(m) => m,
        Err(e) => {
            cx.err(s, key, e);
            return None;
        }
    };
    if let Some(pu) = &d.planar_uv {
        match crate::mesh_io::planar_uvs(&mesh, pu.get_ref()) {
            Some(uv) => match Mesh::new(
                mesh.positions.clone(),
                mesh.normals.clone(),
                Some(uv),
                mesh.indices.clone(),
            ) {
                Ok(m) => mesh = m,
                Err(e) => {
                    cx.err(pu, &k("planar_uv"), e.to_string());
                    return None;
                }
            },
            None => {
                cx.err_help(
                    pu,
                    &k("planar_uv"),
                    format!("unknown projection `{}`", pu.get_ref()),
                    "one of `xy`, `xz`, `yz`",
                );
                return None;
            }
        }
    }
    if woven && mesh.uvs.is_none() {
        let span = d.path.as_ref().map_or(s.span(), |p| p.span());
        cx.diags.push(
            cx.src
                .at(span, k("path"), "a woven material needs texture coordinates, and this mesh has none")
                .with_help("add UVs to the OBJ file, or set `planar_uv = \"xy\"` (or \"xz\", \"yz\") on the shape"),
        );
        return None;
    }
    Some(mesh)
}

pub(super) fn transform(cx: &mut Cx<'_>, d: &ShapeDesc, key: &str) -> Option<Affine3A> {
    let k = |x: &str| format!("{key}.{x}");
    let t = cx.point(&d.translate, &k("translate"), Vec3::ZERO);
    let r = cx.vec3(&d.rotate, &k("rotate"), -3600.0, 3600.0, Vec3::ZERO);
    let s = match &d.scale {
        None => Vec3::ONE,
        Some(v) => {
            let x = Vec3::from_array(v.get_ref().vec3());
            if x.is_finite() && x.abs().min_element() > 1e-9 {
                x
            } else {
                cx.err(v, &k("scale"), "must be finite and non-zero");
                return None;
            }
        }
    };
    let q = Quat::from_rotation_z(r.z.to_radians())
        * Quat::from_rotation_y(r.y.to_radians())
        * Quat::from_rotation_x(r.x.to_radians());
    Some(Affine3A::from_scale_rotation_translation(s, q, t))
}
