//! `[[shape]]`: the mesh of each kind (built in or read from OBJ), planar UVs, the transform.

use glam::{Affine3A, Quat, Vec3};
use toml::Spanned;
use woven_render::Mesh;

use super::Cx;
use crate::scene_file::Opt;
use crate::scene_file::ShapeDesc;
use crate::scene_file::shape::{InstanceDesc, ShapeKind};

/// One mesh of a shape with the material it is drawn with: the name and where it was given
/// (the shape's `material`, or an entry of an OBJ shape's `materials`), and the key to report.
pub(super) struct ShapePart {
    pub mesh: Mesh,
    pub material: Spanned<String>,
    pub key: String,
}

/// The meshes of one `[[shape]]`, each with its material. A built-in kind is one mesh; an OBJ
/// is one mesh per part (object, group, `usemtl`): with a `materials` table each `usemtl` name
/// is looked up in it (a name it lacks is an error) and faces without `usemtl` take
/// `material`; without one, every part takes `material`. A part whose material is woven must
/// have UVs (or `planar_uv`).
pub(super) fn shape_parts(
    cx: &mut Cx<'_>,
    s: &Spanned<ShapeDesc>,
    key: &str,
    woven_names: &[&str],
) -> Option<Vec<ShapePart>> {
    let d = s.get_ref();
    let k = |x: &str| format!("{key}.{x}");
    let single = |r: Result<Mesh, String>| r.map(|m| vec![(m, None, String::new())]);
    let result = match &d.kind {
        ShapeKind::Obj(o) => {
            let Some(p) = &o.path else {
                cx.err(s, key, "an `obj` shape needs a `path`");
                return None;
            };
            let file = cx.file(p, &k("path"))?;
            crate::mesh_io::load_obj_parts(&file)
                .map(|parts| {
                    parts
                        .into_iter()
                        .map(|part| {
                            let label = part.label();
                            (part.mesh, part.material, label)
                        })
                        .collect()
                })
                .map_err(|e| format!("{e:#}"))
        }
        ShapeKind::Rectangle(r) => {
            let sz = sizes(cx, &r.size, &k("size"), &[2.0, 2.0]);
            let [a, b] = segments(cx, &r.segments, &k("segments"), [1, 1]);
            single(Mesh::rectangle(sz[0], sz[1], a, b).map_err(|e| e.to_string()))
        }
        ShapeKind::Cuboid(c) => {
            let sz = sizes(cx, &c.size, &k("size"), &[1.0, 1.0, 1.0]);
            single(Mesh::cuboid(Vec3::new(sz[0], sz[1], sz[2])).map_err(|e| e.to_string()))
        }
        ShapeKind::Sphere(sp) => {
            let r = cx.range(&sp.radius, &k("radius"), 1e-6, 1e7, 1.0);
            let [a, b] = segments(cx, &sp.segments, &k("segments"), [64, 32]);
            single(Mesh::sphere(r, a.max(3), b.max(2)).map_err(|e| e.to_string()))
        }
        ShapeKind::Cylinder(c) => {
            let r = cx.range(&c.radius, &k("radius"), 1e-6, 1e7, 1.0);
            let h = cx.range(&c.height, &k("height"), 1e-6, 1e7, 1.0);
            let [a, _] = segments(cx, &c.segments, &k("segments"), [64, 64]);
            single(Mesh::cylinder(r, h, a.max(3)).map_err(|e| e.to_string()))
        }
        ShapeKind::Disk(dk) => {
            let r = cx.range(&dk.radius, &k("radius"), 1e-6, 1e7, 1.0);
            let [a, _] = segments(cx, &dk.segments, &k("segments"), [64, 64]);
            single(Mesh::disk(r, a.max(3)).map_err(|e| e.to_string()))
        }
    };
    let mut meshes = cx.ok(result, s, key)?;
    if let Some(pu) = &d.common.planar_uv {
        let (lo, hi) = crate::mesh_io::bounds(meshes.iter().map(|m| &m.0));
        for (mesh, _, _) in &mut meshes {
            match crate::mesh_io::planar_uvs(mesh, pu.get_ref(), lo, hi) {
                Some(uv) => {
                    let with_uvs = Mesh::new(
                        mesh.positions.clone(),
                        mesh.normals.clone(),
                        Some(uv),
                        mesh.indices.clone(),
                    );
                    *mesh = cx.ok(with_uvs, pu, &k("planar_uv"))?;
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
    }
    let table = match &d.kind {
        ShapeKind::Obj(o) => o.materials.as_ref(),
        _ => None,
    };
    let path_span = match &d.kind {
        ShapeKind::Obj(o) => o.path.as_ref().map_or(s.span(), |p| p.span()),
        _ => s.span(),
    };
    let file = match &d.kind {
        ShapeKind::Obj(o) => o.path.as_ref().map(|p| p.get_ref().clone()),
        _ => None,
    };
    if let Some(t) = table {
        // A `materials` entry naming a `usemtl` the file does not use is a typo.
        let used: Vec<&str> = meshes.iter().filter_map(|m| m.1.as_deref()).collect();
        for (name, v) in t.get_ref() {
            if !used.contains(&name.as_str()) {
                let mut listed = used.clone();
                listed.sort_unstable();
                listed.dedup();
                cx.err_help(
                    v,
                    &format!("{}.{name}", k("materials")),
                    format!("the OBJ file uses no material named `{name}`"),
                    if listed.is_empty() {
                        "the file has no `usemtl` lines".to_string()
                    } else {
                        format!("its `usemtl` names: {}", listed.join(", "))
                    },
                );
            }
        }
    }
    let mut out = Vec::with_capacity(meshes.len());
    let mut ok = true;
    for (mesh, usemtl, label) in meshes {
        let (material, mkey) = match (table, &usemtl) {
            (Some(t), Some(u)) => match t.get_ref().get(u) {
                Some(v) => (v.clone(), format!("{}.{u}", k("materials"))),
                None => {
                    let mut names: Vec<&str> = t.get_ref().keys().map(String::as_str).collect();
                    names.sort_unstable();
                    cx.err_help(
                        t,
                        &k("materials"),
                        format!(
                            "the OBJ material `{u}` ({label} of {}) is not mapped",
                            file.as_deref().unwrap_or("the file")
                        ),
                        format!(
                            "add `{u} = \"<material>\"` to `materials` (it maps: {})",
                            names.join(", ")
                        ),
                    );
                    ok = false;
                    continue;
                }
            },
            _ => match &d.common.material {
                Some(m) => (m.clone(), k("material")),
                None if table.is_some() => {
                    cx.err_help(
                        s,
                        key,
                        format!(
                            "{label} of {} has no `usemtl` and the shape has no `material`",
                            file.as_deref().unwrap_or("the file")
                        ),
                        "set `material`: it is the material of faces without `usemtl`",
                    );
                    ok = false;
                    continue;
                }
                None => {
                    cx.err(s, key, "the shape has no `material`");
                    return None;
                }
            },
        };
        if woven_names.contains(&material.get_ref().as_str()) && mesh.uvs.is_none() {
            let what = match &file {
                Some(f) if label.is_empty() => format!("{f} has no texture coordinates"),
                Some(f) => {
                    format!("{label} of {f} has no texture coordinates (every face needs `vt`)")
                }
                None => "this mesh has no texture coordinates".into(),
            };
            cx.diags.push(
                cx.src
                    .at(path_span.clone(), k("path"), format!("the woven material `{}` needs UVs: {what}", material.get_ref()))
                    .with_help("add UVs to the OBJ file, or set `planar_uv = \"xy\"` (or \"xz\", \"yz\") on the shape"),
            );
            ok = false;
            continue;
        }
        out.push(ShapePart {
            mesh,
            material,
            key: mkey,
        });
    }
    ok.then_some(out)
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
