//! OBJ meshes through `tobj` (all models of a file merged into one mesh), and planar UVs.

use std::path::Path;

use anyhow::{Context, Result, bail};
use glam::{Vec2, Vec3};
use woven_render::Mesh;

/// Largest accepted triangle count per OBJ file.
pub const MAX_TRIANGLES: usize = 1 << 26;

/// Load every model of an OBJ file (triangulated, one index per vertex) as one mesh. Normals
/// and UVs are kept only when every model has them.
pub fn load_obj(path: &Path) -> Result<Mesh> {
    if !path.is_file() {
        bail!("file not found: {}", path.display());
    }
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let (models, _materials) = tobj::load_obj(path, &opts)
        .with_context(|| format!("cannot read the OBJ file {}", path.display()))?;
    if models.is_empty() {
        bail!("{} contains no geometry", path.display());
    }
    let all_uvs = models.iter().all(|m| !m.mesh.texcoords.is_empty());
    let all_normals = models.iter().all(|m| !m.mesh.normals.is_empty());
    let (mut pos, mut nrm, mut uv, mut idx) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for m in &models {
        let base = pos.len() as u32;
        let mm = &m.mesh;
        if idx.len() + mm.indices.len() / 3 > MAX_TRIANGLES {
            bail!("{} has more than {MAX_TRIANGLES} triangles", path.display());
        }
        pos.extend(
            mm.positions
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0], p[1], p[2])),
        );
        if all_normals {
            nrm.extend(
                mm.normals
                    .chunks_exact(3)
                    .map(|n| Vec3::new(n[0], n[1], n[2]).normalize_or_zero()),
            );
        }
        if all_uvs {
            uv.extend(mm.texcoords.chunks_exact(2).map(|t| Vec2::new(t[0], t[1])));
        }
        idx.extend(
            mm.indices
                .chunks_exact(3)
                .map(|t| [base + t[0], base + t[1], base + t[2]]),
        );
    }
    Mesh::new(pos, all_normals.then_some(nrm), all_uvs.then_some(uv), idx)
        .with_context(|| format!("invalid mesh in {}", path.display()))
}

/// Planar UVs: the object-space bounding box projected on the plane of two axes (`xy`, `xz`,
/// `yz`), scaled to `[0, 1]` along each (the first axis becomes U).
pub fn planar_uvs(mesh: &Mesh, axes: &str) -> Option<Vec<Vec2>> {
    let (a, b) = match axes {
        "xy" => (0, 1),
        "xz" => (0, 2),
        "yz" => (1, 2),
        _ => return None,
    };
    let lo = mesh
        .positions
        .iter()
        .fold(Vec3::splat(f32::INFINITY), |m, p| m.min(*p));
    let hi = mesh
        .positions
        .iter()
        .fold(Vec3::splat(f32::NEG_INFINITY), |m, p| m.max(*p));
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

    #[test]
    fn obj_with_and_without_uvs() {
        let dir = std::env::temp_dir().join(format!("woven-obj-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let with = dir.join("q.obj");
        std::fs::write(
            &with,
            "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n",
        )
        .unwrap();
        let m = load_obj(&with).unwrap();
        assert_eq!(m.triangle_count(), 2);
        assert!(m.uvs.is_some());
        let without = dir.join("n.obj");
        std::fs::write(&without, "v 0 0 0\nv 2 0 0\nv 2 1 0\nf 1 2 3\n").unwrap();
        let m = load_obj(&without).unwrap();
        assert!(m.uvs.is_none());
        let uv = planar_uvs(&m, "xy").unwrap();
        assert_eq!(
            uv,
            [
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(1.0, 1.0)
            ]
        );
        assert!(planar_uvs(&m, "uv").is_none());
        assert!(
            load_obj(&dir.join("missing.obj"))
                .unwrap_err()
                .to_string()
                .contains("missing.obj")
        );
        std::fs::remove_dir_all(dir).unwrap();
    }
}
