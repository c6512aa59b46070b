//! The tessellated tubes (`TubeSet::tessellate`) against the exact ones: vertex placement,
//! outward winding, closed surfaces, and rays (brute-force Möller–Trumbore over every triangle)
//! against `TubeSet::intersect` on hit/miss and on `t` within the chord-error bound.

use glam::Vec3;
use std::collections::HashMap;
use woven_core::YarnFamily;
use woven_core::reference::{ReferenceError, TubeMesh, TubeParams, TubeSet};
use woven_core::testing::Pcg32;
use woven_core::{Face, WeavePattern};

/// Möller–Trumbore, double-sided; the nearest `t > 1e-6`.
fn mesh_hit(mesh: &TubeMesh, o: Vec3, d: Vec3) -> Option<(f32, usize)> {
    let mut best: Option<(f32, usize)> = None;
    for (k, tri) in mesh.indices.iter().enumerate() {
        let p0 = mesh.positions[tri[0] as usize];
        let e1 = mesh.positions[tri[1] as usize] - p0;
        let e2 = mesh.positions[tri[2] as usize] - p0;
        let pv = d.cross(e2);
        let det = e1.dot(pv);
        if det.abs() < 1e-12 {
            continue;
        }
        let inv = 1.0 / det;
        let tv = o - p0;
        let u = tv.dot(pv) * inv;
        if !(0.0..=1.0).contains(&u) {
            continue;
        }
        let qv = tv.cross(e1);
        let v = d.dot(qv) * inv;
        if v < 0.0 || u + v > 1.0 {
            continue;
        }
        let t = e2.dot(qv) * inv;
        if t > 1e-6 && best.is_none_or(|b| t < b.0) {
            best = Some((t, k));
        }
    }
    best
}

fn plain_cases() -> Vec<(&'static str, WeavePattern, TubeParams)> {
    vec![
        (
            "plain R=0.5",
            WeavePattern::plain(),
            TubeParams::unit_cells(0.5),
        ),
        (
            "twill 2/2 R=0.35",
            WeavePattern::twill(2, 2, 1, Face::Warp).unwrap(),
            TubeParams::unit_cells(0.35),
        ),
        (
            "satin 5, unequal",
            WeavePattern::satin(5, 2, Face::Warp).unwrap(),
            TubeParams {
                spacing_u: 1.2,
                spacing_v: 0.9,
                radius_warp: 0.3,
                radius_weft: 0.55,
                tiles_u: 1.0,
                tiles_v: 2.0,
            },
        ),
    ]
}

#[test]
fn vertices_sit_on_the_tubes_and_the_mesh_is_closed_and_outward() {
    for (name, p, params) in plain_cases() {
        let tubes = TubeSet::new(&p, params).unwrap();
        let (h, w) = (p.height(), p.width());
        let (tx, ty, along, around) = (2u32, 1u32, 6u32, 12u32);
        let mesh = tubes.tessellate(tx, ty, along, around).unwrap();
        // Sizes: every tube has rings·around wall vertices plus two caps of around + 1.
        let warps = ty as usize * h;
        let wefts = tx as usize * w;
        let warp_rings = wefts * along as usize + 1;
        let weft_rings = warps * along as usize + 1;
        let a = around as usize;
        let verts = warps * (warp_rings * a + 2 * (a + 1)) + wefts * (weft_rings * a + 2 * (a + 1));
        assert_eq!(mesh.positions.len(), verts, "{name}");
        assert_eq!(mesh.normals.len(), verts);
        assert_eq!(mesh.uvs.len(), verts);
        assert_eq!(mesh.indices.len(), mesh.yarn.len());
        assert_eq!(
            mesh.triangle_count(),
            warps * (2 * (warp_rings - 1) * a + 2 * a) + wefts * (2 * (weft_rings - 1) * a + 2 * a)
        );

        // Wall vertices: at the radius from their own centreline point in the plane ⊥ T, with
        // the normal pointing from the centreline to the vertex; never outside the union.
        // Triangles on the union's boundary wind outwards; only those folded inside the union
        // (rings reaching past the centreline's radius of curvature) may flip.
        let (mut on_surface, mut folded_flipped, mut walls) = (0usize, 0usize, 0usize);
        let tube_len = |f: YarnFamily| match f {
            YarnFamily::Warp => (tx as usize * w) as f32 * params.spacing_u,
            YarnFamily::Weft => (ty as usize * h) as f32 * params.spacing_v,
        };
        for (k, tri) in mesh.indices.iter().enumerate() {
            let (family, id) = mesh.yarn[k];
            let r = tubes.radius(family);
            let pts = tri.map(|i| mesh.positions[i as usize]);
            let face = (pts[1] - pts[0]).cross(pts[2] - pts[0]);
            let vn = tri.iter().map(|&i| mesh.normals[i as usize]).sum::<Vec3>();
            let boundary = pts.iter().all(|&p| tubes.signed_distance(p) > -1e-4);
            if boundary {
                on_surface += 1;
                assert!(
                    face.dot(vn) > 0.0,
                    "{name}: boundary triangle {k} winds inwards"
                );
            } else if face.dot(vn) <= 0.0 {
                folded_flipped += 1;
            }
            for &i in tri {
                let v = mesh.positions[i as usize];
                let n = mesh.normals[i as usize];
                assert!((n.length() - 1.0).abs() < 1e-5);
                assert!((mesh.uvs[i as usize] - tubes.uv_of(v)).abs().max_element() < 1e-6);
                assert!(
                    tubes.signed_distance(v) < 2e-5,
                    "{name}: vertex {v} outside the tubes"
                );
                let lateral = match family {
                    YarnFamily::Warp => (id as f32 + 0.5) * params.spacing_v,
                    YarnFamily::Weft => (id as f32 + 0.5) * params.spacing_u,
                };
                let axis = |along: f32| {
                    let (hc, slope) = tubes.centreline(family, id, along as f64);
                    match family {
                        YarnFamily::Warp => (
                            Vec3::new(along, lateral, hc as f32),
                            Vec3::new(1.0, 0.0, slope as f32).normalize(),
                        ),
                        YarnFamily::Weft => (
                            Vec3::new(lateral, along, hc as f32),
                            Vec3::new(0.0, 1.0, slope as f32).normalize(),
                        ),
                    }
                };
                let (c, t) = axis(match family {
                    YarnFamily::Warp => v.x - r * n.x,
                    YarnFamily::Weft => v.y - r * n.y,
                });
                let off = v - c;
                let wall = (off.length() - r).abs() < 2e-5
                    && off.dot(t).abs() < 2e-5
                    && (off / r - n).length() < 1e-4;
                // Otherwise a cap vertex: normal ±T at a tube end, in the end plane, within
                // the radius of the end's axis point.
                let cap = [0.0, tube_len(family)].iter().any(|&end| {
                    let (c, t) = axis(end);
                    let off = v - c;
                    n.dot(t).abs() > 1.0 - 1e-5
                        && off.dot(t).abs() < 2e-5
                        && off.length() < r + 2e-5
                });
                assert!(
                    wall || cap,
                    "{name}: vertex {v} (normal {n}) neither on a ring nor on a cap"
                );
                if wall {
                    walls += 1;
                }
            }
        }
        assert!(
            on_surface * 10 > mesh.indices.len(),
            "{name}: {on_surface} on the surface"
        );
        assert!(
            walls > 2 * mesh.indices.len(),
            "{name}: {walls} wall vertex uses"
        );
        eprintln!(
            "{name}: {on_surface} of {} triangles on the boundary, {folded_flipped} folded and flipped",
            mesh.indices.len()
        );

        // Closed and consistently wound: every edge (by vertex position: the caps duplicate
        // the end rings for their flat normals) is used once in each direction.
        let mut by_pos: HashMap<[u32; 6], i32> = HashMap::new();
        for tri in &mesh.indices {
            for e in 0..3 {
                let (a, b) = (
                    mesh.positions[tri[e] as usize],
                    mesh.positions[tri[(e + 1) % 3] as usize],
                );
                let (ka, kb) = (
                    a.to_array().map(f32::to_bits),
                    b.to_array().map(f32::to_bits),
                );
                let (key, s) = if ka < kb {
                    ([ka, kb].concat(), 1)
                } else {
                    ([kb, ka].concat(), -1)
                };
                *by_pos.entry(key.try_into().unwrap()).or_default() += s;
            }
        }
        assert!(
            by_pos.values().all(|&v| v == 0),
            "{name}: mesh not closed / inconsistently wound"
        );
        assert!(by_pos.len() > mesh.indices.len());
    }
}

#[test]
fn rays_on_the_mesh_agree_with_the_exact_tubes() {
    let mut rng = Pcg32::new(99, 0);
    for (name, p, params) in plain_cases() {
        let tubes = TubeSet::new(&p, params).unwrap();
        let (along, around) = (12u32, 24u32);
        let mesh = tubes.tessellate(2, 2, along, around).unwrap();
        let (lx, ly) = (
            2.0 * p.width() as f32 * params.spacing_u,
            2.0 * p.height() as f32 * params.spacing_v,
        );
        let r = params.radius_warp.max(params.radius_weft) as f64;
        let a = tubes.amplitude() as f64;
        // Chord error bound. Around the ring: R(1 − cos(π/n)). Along the yarn the ring points
        // follow r(ξ) = c(ξ) + R e(ξ), e rotating with the slope angle θ = atan h', so
        // |r''| ≤ |h''| + R(|θ''| + θ'²) with |h''| ≤ Aπ²/Δ², |θ'| ≤ |h''|,
        // |θ''| ≤ |h'''| + 2|h'||h''|², |h'''| ≤ Aπ³/Δ³, |h'||h''|² ≤ (2/3√3) A³π⁵/Δ⁵ (the
        // cosine piece: sin·cos² ≤ 2/3√3); the chord sags by at most
        // |r''|·step²/8 (doubled for the split of each quad into two triangles).
        let pi = std::f64::consts::PI;
        let dmin = params.spacing_u.min(params.spacing_v) as f64;
        let step = params.spacing_u.max(params.spacing_v) as f64 / along as f64;
        let (h2, h3) = (a * pi * pi / dmin.powi(2), a * pi.powi(3) / dmin.powi(3));
        let h1h2sq = 2.0 / (3.0 * 3f64.sqrt()) * a.powi(3) * pi.powi(5) / dmin.powi(5);
        let r2 = h2 + r * (h3 + 2.0 * h1h2sq + h2 * h2);
        let bound = (r * (1.0 - (pi / around as f64).cos()) + 2.0 * r2 * step * step / 8.0) as f32;
        let (mut rays, mut agree, mut within) = (0usize, 0usize, 0usize);
        let (mut compared, mut both, mut same_yarn) = (0usize, 0usize, 0usize);
        for _ in 0..400 {
            let elev = (30.0 + 60.0 * rng.f32()).to_radians();
            let phi = rng.f32() * std::f32::consts::TAU;
            let wo = Vec3::new(elev.cos() * phi.cos(), elev.cos() * phi.sin(), elev.sin());
            // Aim at the middle half of the patch, far from the capped ends.
            let target = Vec3::new(
                lx * (0.25 + 0.5 * rng.f32()),
                ly * (0.25 + 0.5 * rng.f32()),
                0.0,
            );
            let o = target + wo * (2.0 / wo.z);
            let d = -wo;
            let exact = tubes.intersect(o, d, 100.0);
            let tri = mesh_hit(&mesh, o, d);
            rays += 1;
            match (exact, tri) {
                (None, None) => agree += 1,
                (Some(e), Some((t, k))) => {
                    agree += 1;
                    both += 1;
                    if mesh.yarn[k] == (e.family, e.yarn_id) {
                        same_yarn += 1;
                    }
                    let cos = e.normal.dot(d).abs();
                    if cos > 0.3 {
                        compared += 1;
                        if (t - e.t).abs() <= bound / cos + 1e-5 {
                            within += 1;
                        } else {
                            eprintln!("{name}: |Δt| = {} > {}", (t - e.t).abs(), bound / cos);
                        }
                    }
                }
                _ => {}
            }
        }
        eprintln!(
            "{name}: bound {bound:.2e}, hit/miss agree {agree}/{rays}, same yarn {same_yarn}/{both}, \
             t within bound {within}/{compared}"
        );
        assert!(
            same_yarn as f64 >= 0.97 * both as f64,
            "{name}: same yarn {same_yarn}/{both}"
        );
        assert!(
            agree as f64 >= 0.97 * rays as f64,
            "{name}: hit/miss agree {agree}/{rays}"
        );
        assert!(
            within as f64 >= 0.97 * compared as f64,
            "{name}: t within bound {within}/{compared}"
        );
        assert!(compared > 100);
    }
}

#[test]
fn absurd_tessellations_are_refused_before_allocating() {
    let tubes = TubeSet::new(&WeavePattern::plain(), TubeParams::unit_cells(0.5)).unwrap();
    assert!(matches!(
        tubes.tessellate(100_000, 100_000, 64, 64),
        Err(ReferenceError::TooManyVertices { .. })
    ));
    assert!(matches!(
        tubes.tessellate(u32::MAX, u32::MAX, u32::MAX, u32::MAX),
        Err(ReferenceError::TooManyVertices { .. })
    ));
    for (args, name) in [
        ((0, 1, 1, 3), "tiles_x"),
        ((1, 0, 1, 3), "tiles_y"),
        ((1, 1, 0, 3), "segments_along_per_cell"),
        ((1, 1, 1, 2), "segments_around"),
    ] {
        match tubes.tessellate(args.0, args.1, args.2, args.3) {
            Err(ReferenceError::NotPositive { name: n, .. }) => assert_eq!(n, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}
