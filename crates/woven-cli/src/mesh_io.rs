//! OBJ meshes as garment and modelling tools export them: objects (`o`), groups (`g`) and
//! materials (`usemtl`) split a file into parts, polygons of any size are triangulated (ear
//! clipping in their plane), and a part without normals gets smooth ones
//! ([`crate::smooth_normals`], shared across UV seams: they are computed per `v`, not per
//! corner). Also planar UVs.

use std::collections::HashMap;
use std::path::Path;

use anyhow::{Context, Result, bail};
use glam::{Vec2, Vec3};
use woven_render::Mesh;

use crate::smooth_normals::smooth_normals;

/// Largest accepted triangle count per OBJ file.
pub const MAX_TRIANGLES: usize = 1 << 26;

/// One part of an OBJ file: the faces under one object, group and material.
#[derive(Clone, Debug)]
pub struct ObjPart {
    /// The `o` name (empty before any `o`).
    pub object: String,
    /// The `g` names, space separated (empty before any `g`).
    pub group: String,
    /// The `usemtl` name, if any.
    pub material: Option<String>,
    /// The faces, triangulated; UVs when every corner of the part has one; normals from the
    /// file when every corner has one, else smooth.
    pub mesh: Mesh,
}

impl ObjPart {
    /// `object `a`, group `b`, usemtl `c`` (what is set).
    pub fn label(&self) -> String {
        let mut l = Vec::new();
        if !self.object.is_empty() {
            l.push(format!("object `{}`", self.object));
        }
        if !self.group.is_empty() {
            l.push(format!("group `{}`", self.group));
        }
        if let Some(m) = &self.material {
            l.push(format!("usemtl `{m}`"));
        }
        if l.is_empty() {
            "the faces outside any object or group".into()
        } else {
            l.join(", ")
        }
    }
}

/// A part being read: its corners (`v`, `vt`, `vn` indices, 0-based) and triangles of corners.
#[derive(Default)]
struct Building {
    key: (String, String, Option<String>),
    corners: Vec<(u32, Option<u32>, Option<u32>)>,
    corner_ids: HashMap<(u32, Option<u32>, Option<u32>), u32>,
    triangles: Vec<[u32; 3]>,
}

/// Every part of an OBJ file, in the order each first appears.
pub fn load_obj_parts(path: &Path) -> Result<Vec<ObjPart>> {
    if !path.is_file() {
        bail!("file not found: {}", path.display());
    }
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the OBJ file {}", path.display()))?;
    parse_obj(&text).map_err(|e| anyhow::anyhow!("{}:{e}", path.display()))
}

/// Every part of an OBJ file merged into one mesh (UVs and normals kept when every part has
/// them).
pub fn load_obj(path: &Path) -> Result<Mesh> {
    let parts = load_obj_parts(path)?;
    merge(&parts).with_context(|| format!("invalid mesh in {}", path.display()))
}

/// The parts as one mesh.
pub fn merge(parts: &[ObjPart]) -> Result<Mesh, woven_render::MeshError> {
    let all_uvs = parts.iter().all(|p| p.mesh.uvs.is_some());
    let (mut pos, mut nrm, mut uv, mut idx) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for p in parts {
        let base = pos.len() as u32;
        pos.extend_from_slice(&p.mesh.positions);
        nrm.extend_from_slice(p.mesh.normals.as_deref().unwrap_or_default());
        if let (true, Some(u)) = (all_uvs, &p.mesh.uvs) {
            uv.extend_from_slice(u);
        }
        idx.extend(p.mesh.indices.iter().map(|t| t.map(|i| i + base)));
    }
    Mesh::new(pos, Some(nrm), all_uvs.then_some(uv), idx)
}

/// Parse OBJ text; errors start with `line: `.
pub fn parse_obj(text: &str) -> Result<Vec<ObjPart>, String> {
    let (mut v, mut vt, mut vn) = (Vec::<Vec3>::new(), Vec::<Vec2>::new(), Vec::<Vec3>::new());
    let mut parts: Vec<Building> = Vec::new();
    let mut part_of: HashMap<(String, String, Option<String>), usize> = HashMap::new();
    let (mut object, mut group, mut material) = (String::new(), String::new(), None::<String>);
    let mut current: Option<usize> = None;
    let mut triangles = 0usize;
    for (ln, raw) in text.lines().enumerate() {
        let ln = ln + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut it = line.split_whitespace();
        let Some(tag) = it.next() else { continue };
        let rest: Vec<&str> = it.collect();
        let nums = |n: usize, what: &str| -> Result<Vec<f32>, String> {
            if rest.len() < n {
                return Err(format!("{ln}: `{what}` needs {n} numbers"));
            }
            rest[..n]
                .iter()
                .map(|s| {
                    s.parse::<f32>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| format!("{ln}: `{s}` is not a finite number"))
                })
                .collect()
        };
        match tag {
            "v" => {
                let c = nums(3, "v")?;
                v.push(Vec3::new(c[0], c[1], c[2]));
            }
            "vt" => {
                let c = nums(1, "vt")?;
                let second = if rest.len() > 1 {
                    nums(2, "vt")?[1]
                } else {
                    0.0
                };
                vt.push(Vec2::new(c[0], second));
            }
            "vn" => {
                let c = nums(3, "vn")?;
                vn.push(Vec3::new(c[0], c[1], c[2]));
            }
            "o" => {
                object = rest.join(" ");
                group.clear();
                current = None;
            }
            "g" => {
                group = rest.join(" ");
                current = None;
            }
            "usemtl" => {
                material = (!rest.is_empty()).then(|| rest.join(" "));
                current = None;
            }
            "f" => {
                if rest.len() < 3 {
                    return Err(format!("{ln}: a face needs at least 3 vertices"));
                }
                let pi = match current {
                    Some(i) => i,
                    None => {
                        let key = (object.clone(), group.clone(), material.clone());
                        let i = *part_of.entry(key.clone()).or_insert_with(|| {
                            parts.push(Building {
                                key,
                                ..Default::default()
                            });
                            parts.len() - 1
                        });
                        current = Some(i);
                        i
                    }
                };
                let mut corners = Vec::with_capacity(rest.len());
                for tok in &rest {
                    corners.push(
                        corner(tok, v.len(), vt.len(), vn.len())
                            .map_err(|e| format!("{ln}: {e}"))?,
                    );
                }
                let pts: Vec<Vec3> = corners.iter().map(|c| v[c.0 as usize]).collect();
                let part = &mut parts[pi];
                let ids: Vec<u32> = corners
                    .iter()
                    .map(|c| {
                        let next = part.corners.len() as u32;
                        *part.corner_ids.entry(*c).or_insert_with(|| {
                            part.corners.push(*c);
                            next
                        })
                    })
                    .collect();
                for t in triangulate(&pts) {
                    part.triangles.push(t.map(|k| ids[k]));
                }
                triangles += pts.len() - 2;
                if triangles > MAX_TRIANGLES {
                    return Err(format!("{ln}: more than {MAX_TRIANGLES} triangles"));
                }
            }
            _ => {} // s, mtllib, l, p, vp, ...: nothing to render
        }
    }
    if parts.is_empty() {
        return Err("0: the file contains no faces".into());
    }
    parts
        .into_iter()
        .map(|b| {
            let positions: Vec<Vec3> = b.corners.iter().map(|c| v[c.0 as usize]).collect();
            let uvs = b
                .corners
                .iter()
                .map(|c| c.1.map(|t| vt[t as usize]))
                .collect::<Option<Vec<_>>>();
            let normals = match b
                .corners
                .iter()
                .map(|c| c.2.map(|n| vn[n as usize].normalize_or(Vec3::Z)))
                .collect::<Option<Vec<_>>>()
            {
                Some(n) => n,
                None => {
                    // Smooth normals per `v` index, so a UV seam does not crease the shading.
                    let mut local: HashMap<u32, u32> = HashMap::new();
                    let mut lp = Vec::new();
                    let of: Vec<u32> = b
                        .corners
                        .iter()
                        .map(|c| {
                            *local.entry(c.0).or_insert_with(|| {
                                lp.push(v[c.0 as usize]);
                                lp.len() as u32 - 1
                            })
                        })
                        .collect();
                    let lt: Vec<[u32; 3]> = b
                        .triangles
                        .iter()
                        .map(|t| t.map(|k| of[k as usize]))
                        .collect();
                    let ln = smooth_normals(&lp, &lt);
                    of.iter().map(|&k| ln[k as usize]).collect()
                }
            };
            let (object, group, material) = b.key;
            let mesh = Mesh::new(positions, Some(normals), uvs, b.triangles)
                .map_err(|e| format!("0: {e}"))?;
            Ok(ObjPart {
                object,
                group,
                material,
                mesh,
            })
        })
        .collect()
}

/// One face corner `v`, `v/vt`, `v//vn` or `v/vt/vn` (1-based, negative: from the end).
fn corner(
    tok: &str,
    nv: usize,
    nt: usize,
    nn: usize,
) -> Result<(u32, Option<u32>, Option<u32>), String> {
    let mut f = tok.split('/');
    let index = |s: Option<&str>, n: usize, what: &str| -> Result<Option<u32>, String> {
        match s {
            None | Some("") => Ok(None),
            Some(s) => {
                let i: i64 = s
                    .parse()
                    .map_err(|_| format!("`{tok}`: `{s}` is not an index"))?;
                let k = if i < 0 { n as i64 + i } else { i - 1 };
                if i == 0 || k < 0 || k >= n as i64 {
                    Err(format!(
                        "`{tok}`: {what} index {i} out of range (the file has {n} so far)"
                    ))
                } else {
                    Ok(Some(k as u32))
                }
            }
        }
    };
    let p = index(f.next(), nv, "vertex")?.ok_or_else(|| format!("`{tok}`: no vertex index"))?;
    Ok((
        p,
        index(f.next(), nt, "texture")?,
        index(f.next(), nn, "normal")?,
    ))
}

/// Triangles of a polygon (indices into `pts`, same orientation): ear clipping in the plane of
/// its Newell normal, a fan where that fails (degenerate polygons).
fn triangulate(pts: &[Vec3]) -> Vec<[usize; 3]> {
    let n = pts.len();
    let fan = |from: &[usize]| -> Vec<[usize; 3]> {
        (1..from.len() - 1)
            .map(|k| [from[0], from[k], from[k + 1]])
            .collect()
    };
    if n == 3 {
        return vec![[0, 1, 2]];
    }
    let mut normal = Vec3::ZERO;
    for i in 0..n {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        normal += Vec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    let all: Vec<usize> = (0..n).collect();
    let Some(normal) = normal.try_normalize() else {
        return fan(&all);
    };
    let (ax, ay) = normal.any_orthonormal_pair();
    // (ax, ay, normal) may be left-handed: orient so that the polygon is counter-clockwise.
    let flip = ax.cross(ay).dot(normal) < 0.0;
    let p2: Vec<Vec2> = pts
        .iter()
        .map(|p| Vec2::new(p.dot(ax), if flip { -p.dot(ay) } else { p.dot(ay) }))
        .collect();
    let cross = |o: Vec2, a: Vec2, b: Vec2| (a - o).perp_dot(b - o);
    let mut left = all.clone();
    let mut out = Vec::with_capacity(n - 2);
    while left.len() > 3 {
        let m = left.len();
        let ear = (0..m).find(|&k| {
            let (a, b, c) = (left[(k + m - 1) % m], left[k], left[(k + 1) % m]);
            cross(p2[a], p2[b], p2[c]) > 0.0
                && left.iter().all(|&q| {
                    q == a
                        || q == b
                        || q == c
                        || !(cross(p2[a], p2[b], p2[q]) >= 0.0
                            && cross(p2[b], p2[c], p2[q]) >= 0.0
                            && cross(p2[c], p2[a], p2[q]) >= 0.0)
                })
        });
        match ear {
            Some(k) => {
                out.push([left[(k + m - 1) % m], left[k], left[(k + 1) % m]]);
                left.remove(k);
            }
            None => {
                out.extend(fan(&left));
                return out;
            }
        }
    }
    out.push([left[0], left[1], left[2]]);
    out
}

/// The bounding box of some meshes' positions.
pub fn bounds<'a>(meshes: impl IntoIterator<Item = &'a Mesh>) -> (Vec3, Vec3) {
    meshes.into_iter().flat_map(|m| &m.positions).fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    )
}

/// Planar UVs: the box `lo..hi` projected on the plane of two axes (`xy`, `xz`, `yz`), scaled
/// to `[0, 1]` along each (the first axis becomes U).
pub fn planar_uvs(mesh: &Mesh, axes: &str, lo: Vec3, hi: Vec3) -> Option<Vec<Vec2>> {
    let (a, b) = match axes {
        "xy" => (0, 1),
        "xz" => (0, 2),
        "yz" => (1, 2),
        _ => return None,
    };
    let ext = (hi - lo).max(Vec3::splat(1e-12));
    Some(
        mesh.positions
            .iter()
            .map(|p| Vec2::new((p[a] - lo[a]) / ext[a], (p[b] - lo[b]) / ext[b]))
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("woven-obj-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn obj_with_and_without_uvs() {
        let with = temp(
            "q.obj",
            "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n",
        );
        let m = load_obj(&with).unwrap();
        assert_eq!(m.triangle_count(), 2);
        assert!(m.uvs.is_some());
        let without = temp("n.obj", "v 0 0 0\nv 2 0 0\nv 2 1 0\nf 1 2 3\n");
        let m = load_obj(&without).unwrap();
        assert!(m.uvs.is_none());
        let (lo, hi) = bounds([&m]);
        let uv = planar_uvs(&m, "xy", lo, hi).unwrap();
        assert_eq!(
            uv,
            [
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(1.0, 1.0)
            ]
        );
        assert!(planar_uvs(&m, "uv", lo, hi).is_none());
        let missing = with.with_file_name("missing.obj");
        assert!(
            load_obj(&missing)
                .unwrap_err()
                .to_string()
                .contains("missing.obj")
        );
    }

    #[test]
    fn objects_groups_and_materials_make_parts() {
        let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\n\
            o shirt\ng front\nusemtl Cotton\nf 1/1 2/2 3/3\nusemtl Buttons\nf 1 3 4\n\
            g back\nusemtl Cotton\nf 1/1 3/3 4/1\no trousers\nf 2 3 4\n\
            o shirt\ng front\nusemtl Cotton\nf 2/2 3/3 4/1\n";
        let parts = parse_obj(text).unwrap();
        let keys: Vec<(&str, &str, Option<&str>, usize)> = parts
            .iter()
            .map(|p| {
                (
                    p.object.as_str(),
                    p.group.as_str(),
                    p.material.as_deref(),
                    p.mesh.triangle_count(),
                )
            })
            .collect();
        assert_eq!(
            keys,
            [
                ("shirt", "front", Some("Cotton"), 2),
                ("shirt", "front", Some("Buttons"), 1),
                ("shirt", "back", Some("Cotton"), 1),
                ("trousers", "", Some("Cotton"), 1),
            ]
        );
        assert!(parts[0].mesh.uvs.is_some());
        assert!(parts[1].mesh.uvs.is_none());
        assert_eq!(
            parts[1].label(),
            "object `shirt`, group `front`, usemtl `Buttons`"
        );
    }

    #[test]
    fn quads_and_concave_ngons_are_triangulated_with_their_area() {
        // An L-shaped hexagon (concave), area 3, counter-clockwise seen from +z.
        let text = "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nf 1 2 3 4 5 6\n";
        let m = &parse_obj(text).unwrap()[0].mesh;
        assert_eq!(m.triangle_count(), 4);
        let mut area = 0.0;
        for t in &m.indices {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let n = (b - a).cross(c - a);
            assert!(n.z > 0.0, "a triangle is flipped or outside");
            area += 0.5 * n.length();
        }
        assert!((area - 3.0).abs() < 1e-6, "area {area}");
        // A quad in the xz plane, negative indices.
        let quad = "v 0 0 0\nv 1 0 0\nv 1 0 1\nv 0 0 1\nf -4 -3 -2 -1\n";
        assert_eq!(parse_obj(quad).unwrap()[0].mesh.triangle_count(), 2);
    }

    #[test]
    fn missing_normals_are_smooth_and_shared_across_uv_seams() {
        // Two faces of a roof meeting at the ridge x = 0, z = 1, with different UVs on the two
        // sides of the ridge (a seam): the ridge normal is +z on both sides.
        let text = "v -1 0 0\nv 0 0 1\nv 0 1 1\nv -1 1 0\nv 1 0 0\nv 1 1 0\n\
            vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 5 5\nvt 6 6\n\
            f 1/1 2/2 3/3 4/4\nf 2/5 5/6 6/6 3/5\n";
        let m = &parse_obj(text).unwrap()[0].mesh;
        assert_eq!(m.positions.len(), 8);
        let n = m.normals.as_ref().unwrap();
        for (p, n) in m.positions.iter().zip(n) {
            if p.x == 0.0 {
                assert!((*n - Vec3::Z).length() < 1e-6, "ridge normal {n}");
            } else {
                assert!(n.z > 0.5 && n.z < 0.99, "side normal {n}");
            }
        }
        // Normals from the file are kept.
        let given = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nf 1//1 2//1 3//1\n";
        assert_eq!(
            parse_obj(given).unwrap()[0].mesh.normals.as_ref().unwrap()[0],
            Vec3::Z
        );
    }

    #[test]
    fn bad_faces_name_their_line() {
        let e = parse_obj("v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap_err();
        assert!(
            e.starts_with("3: ") && e.contains("vertex index 3 out of range"),
            "{e}"
        );
        let e = parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n").unwrap_err();
        assert!(e.starts_with("4: "), "{e}");
        let e = parse_obj("v 0 0 nan\n").unwrap_err();
        assert!(e.starts_with("1: "), "{e}");
        assert!(parse_obj("v 0 0 0\n").unwrap_err().contains("no faces"));
    }
}
