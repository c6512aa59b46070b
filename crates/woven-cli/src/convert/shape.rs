//! `[[shape]]`: the mesh of each kind (built in or read from OBJ), planar UVs, the transform.

use glam::{Affine3A, Quat, Vec3};
use toml::Spanned;
use woven_render::Mesh;

use super::Cx;
use crate::scene_file::Opt;
use crate::scene_file::ShapeDesc;
use crate::scene_file::shape::{InstanceDesc, ShapeKind};

/// The mesh of one `[[shape]]` (`woven`: its material is woven, so the mesh needs UVs).
pub(super) fn shape_mesh(
    cx: &mut Cx<'_>,
    s: &Spanned<ShapeDesc>,
    key: &str,
    woven: bool,
) -> Option<Mesh> {
    let d = s.get_ref();
    let k = |x: &str| format!("{key}.{x}");
    let result = match &d.kind {
        ShapeKind::Obj(o) => {
            let Some(p) = &o.path else {
                cx.err(s, key, "an `obj` shape needs a `path`");
                return None;
            };
            let file = cx.file(p, &k("path"))?;
            crate::mesh_io::load_obj(&file).map_err(|e| format!("{e:#}"))
        }
        ShapeKind::Rectangle(r) => {
            let sz = sizes(cx, &r.size, &k("size"), &[2.0, 2.0]);
            let [a, b] = segments(cx, &r.segments, &k("segments"), [1, 1]);
            Mesh::rectangle(sz[0], sz[1], a, b).map_err(|e| e.to_string())
        }
        ShapeKind::Cuboid(c) => {
            let sz = sizes(cx, &c.size, &k("size"), &[1.0, 1.0, 1.0]);
            Mesh::cuboid(Vec3::new(sz[0], sz[1], sz[2])).map_err(|e| e.to_string())
        }
        ShapeKind::Sphere(sp) => {
            let r = cx.range(&sp.radius, &k("radius"), 1e-6, 1e7, 1.0);
            let [a, b] = segments(cx, &sp.segments, &k("segments"), [64, 32]);
            Mesh::sphere(r, a.max(3), b.max(2)).map_err(|e| e.to_string())
        }
        ShapeKind::Cylinder(c) => {
            let r = cx.range(&c.radius, &k("radius"), 1e-6, 1e7, 1.0);
            let h = cx.range(&c.height, &k("height"), 1e-6, 1e7, 1.0);
            let [a, _] = segments(cx, &c.segments, &k("segments"), [64, 64]);
            Mesh::cylinder(r, h, a.max(3)).map_err(|e| e.to_string())
        }
        ShapeKind::Disk(dk) => {
            let r = cx.range(&dk.radius, &k("radius"), 1e-6, 1e7, 1.0);
            let [a, _] = segments(cx, &dk.segments, &k("segments"), [64, 64]);
            Mesh::disk(r, a.max(3)).map_err(|e| e.to_string())
        }
    };
    let mut mesh = cx.ok(result, s, key)?;
    if let Some(pu) = &d.common.planar_uv {
        match crate::mesh_io::planar_uvs(&mesh, pu.get_ref()) {
            Some(uv) => {
                let with_uvs = Mesh::new(
                    mesh.positions.clone(),
                    mesh.normals.clone(),
                    Some(uv),
                    mesh.indices.clone(),
                );
                mesh = cx.ok(with_uvs, pu, &k("planar_uv"))?;
            }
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
        let span = match &d.kind {
            ShapeKind::Obj(o) => o.path.as_ref().map_or(s.span(), |p| p.span()),
            _ => s.span(),
        };
        cx.diags.push(
            cx.src
                .at(span, k("path"), "a woven material needs texture coordinates, and this mesh has none")
                .with_help("add UVs to the OBJ file, or set `planar_uv = \"xy\"` (or \"xz\", \"yz\") on the shape"),
        );
        return None;
    }
    Some(mesh)
}

pub(super) fn transform(cx: &mut Cx<'_>, d: &InstanceDesc, key: &str) -> Option<Affine3A> {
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

/// `segments`: one count for both directions or `[u, v]`, each in `1..=4096`.
fn segments(cx: &mut Cx<'_>, v: &Opt<Vec<u32>>, key: &str, default: [u32; 2]) -> [u32; 2] {
    match v {
        None => default,
        Some(v) => match v.get_ref().as_slice() {
            [n] if (1..=4096).contains(n) => [*n, *n],
            [a, b] if (1..=4096).contains(a) && (1..=4096).contains(b) => [*a, *b],
            _ => {
                cx.err(v, key, "one or two counts in 1..=4096");
                default
            }
        },
    }
}

/// `size`: as many positive numbers as `default` has.
fn sizes(cx: &mut Cx<'_>, v: &Opt<Vec<f32>>, key: &str, default: &[f32]) -> Vec<f32> {
    let n = default.len();
    match v {
        None => default.to_vec(),
        Some(v)
            if v.get_ref().len() == n && v.get_ref().iter().all(|x| x.is_finite() && *x > 0.0) =>
        {
            v.get_ref().clone()
        }
        Some(v) => {
            cx.err(v, key, format!("{n} positive numbers expected"));
            default.to_vec()
        }
    }
}
