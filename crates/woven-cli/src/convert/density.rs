//! Physical yarn density: a woven material given as a textile is specified (`density`: warp
//! ends and weft picks per length, or `spacing`: the yarn spacing in scene units) instead of
//! pattern tiles per UV unit (`repeat`).
//!
//! The UV-to-surface scale comes from each shape's own mesh: the area-weighted mean of
//! `|dP/dU|` and `|dP/dV|` over its triangles, in metres after the shape's transform and the
//! scene's `units`. The shape's UVs are then multiplied by the tiles per UV unit that give the
//! specified spacing (`n_U = J_U / (W Δ_U)`, `n_V = J_V / (H Δ_V)` for a `H × W` pattern,
//! docs/model.md §3.1), once, when the scene is built: one material, with its fibre tables,
//! serves every shape, and nothing is added per sample. A uniform scale per shape keeps the
//! pattern continuous wherever the UV layout is continuous; across a UV seam the pattern jumps
//! as any tiled texture does.
//!
//! Where a layout is stretched non-uniformly the yarn count varies over the shape: [`ShapeFit`]
//! gives the range of the local spacing relative to the specified one, which `woven validate`
//! prints.

use glam::{Affine3A, Vec2};
use woven_render::Mesh;

/// Yarn spacing of a woven material in metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YarnSpacing {
    /// Centre distance of neighbouring warps (`Δ_V`: warps run along U).
    pub warp: f32,
    /// Centre distance of neighbouring wefts (`Δ_U`).
    pub weft: f32,
}

/// How one shape's UV layout was fitted to its material's yarn spacing.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeFit {
    /// The shape's key (`shape[2]`).
    pub shape: String,
    /// Pattern tiles per UV unit that give the spacing on average, `[u, v]`.
    pub repeat: [f32; 2],
    /// Smallest and largest local weft spacing (along U) over the triangles, as a multiple of
    /// the specified.
    pub stretch_u: [f32; 2],
    /// The same for the warp spacing (along V).
    pub stretch_v: [f32; 2],
}

impl ShapeFit {
    /// One line for `woven validate`.
    pub fn describe(&self) -> String {
        let within = |s: [f32; 2], tol: f32| s[0] >= 1.0 - tol && s[1] <= 1.0 + tol;
        let verdict = if within(self.stretch_u, 0.03) && within(self.stretch_v, 0.03) {
            "the UV layout is uniform within 3 %"
        } else {
            "the UV layout is stretched, so the yarn count varies over the shape"
        };
        format!(
            "{}: repeat [{:.4}, {:.4}] per UV unit; local weft spacing {:.2}x to {:.2}x the \
             specified, warp spacing {:.2}x to {:.2}x: {verdict}",
            self.shape,
            self.repeat[0],
            self.repeat[1],
            self.stretch_u[0],
            self.stretch_u[1],
            self.stretch_v[0],
            self.stretch_v[1]
        )
    }
}

/// Per-triangle `dP/dU`, `dP/dV` lengths (world, after `xf`) and world area; `None` for a
/// triangle whose UVs or positions are degenerate.
fn triangle_jacobian(mesh: &Mesh, xf: &Affine3A, t: usize) -> Option<(f32, f32, f32)> {
    let uvs = mesh.uvs.as_ref()?;
    let [a, b, c] = mesh.indices[t].map(|i| i as usize);
    let p = [a, b, c].map(|i| xf.transform_point3(mesh.positions[i]));
    let uv: [Vec2; 3] = [uvs[a], uvs[b], uvs[c]];
    let (dp1, dp2) = (p[1] - p[0], p[2] - p[0]);
    let (d1, d2) = (uv[1] - uv[0], uv[2] - uv[0]);
    let det = d1.x * d2.y - d2.x * d1.y;
    let area = 0.5 * dp1.cross(dp2).length();
    if det.abs() <= f32::MIN_POSITIVE || area.is_nan() || area <= 0.0 {
        return None;
    }
    let dpdu = (dp1 * d2.y - dp2 * d1.y) / det;
    let dpdv = (dp2 * d1.x - dp1 * d2.x) / det;
    let (ju, jv) = (dpdu.length(), dpdv.length());
    (ju.is_finite() && jv.is_finite() && ju > 0.0 && jv > 0.0).then_some((ju, jv, area))
}

/// Fit `mesh` (placed by `xf`, in metres) to `spacing` for a pattern of `width` columns and
/// `height` rows: the mesh with its UVs scaled, and the fit. An error when the mesh has no UVs
/// or no triangle with a usable UV layout.
pub(super) fn fit(
    mut mesh: Mesh,
    xf: &Affine3A,
    spacing: YarnSpacing,
    (width, height): (usize, usize),
    shape: &str,
) -> Result<(Mesh, ShapeFit), String> {
    if mesh.uvs.is_none() {
        return Err(
            "a woven material with a `density` or `spacing` needs texture coordinates".into(),
        );
    };
    let tris: Vec<(f32, f32, f32)> = (0..mesh.indices.len())
        .filter_map(|t| triangle_jacobian(&mesh, xf, t))
        .collect();
    let total: f64 = tris.iter().map(|t| t.2 as f64).sum();
    if tris.is_empty() || total <= 0.0 {
        return Err("no triangle of the mesh has a usable UV layout (all UVs degenerate)".into());
    }
    let mean = |f: fn(&(f32, f32, f32)) -> f32| {
        (tris.iter().map(|t| f(t) as f64 * t.2 as f64).sum::<f64>() / total) as f32
    };
    let (ju, jv) = (mean(|t| t.0), mean(|t| t.1));
    let repeat = [
        ju / (width as f32 * spacing.weft),
        jv / (height as f32 * spacing.warp),
    ];
    let range = |f: fn(&(f32, f32, f32)) -> f32, j: f32| {
        tris.iter().fold([f32::INFINITY, 0.0f32], |[lo, hi], t| {
            let r = f(t) / j;
            [lo.min(r), hi.max(r)]
        })
    };
    let fit = ShapeFit {
        shape: shape.to_string(),
        repeat,
        stretch_u: range(|t| t.0, ju),
        stretch_v: range(|t| t.1, jv),
    };
    // Scaling U by `s` divides dP/dU by `s` (and the per-vertex averages of it with them):
    // the mesh keeps its geometry and is not built again.
    let scale = Vec2::from_array(repeat);
    if let Some(uvs) = &mut mesh.uvs {
        uvs.iter_mut().for_each(|uv| *uv *= scale);
    }
    mesh.dpdu.iter_mut().for_each(|d| *d /= scale.x);
    mesh.dpdv.iter_mut().for_each(|d| *d /= scale.y);
    Ok((mesh, fit))
}
