//! Eight hits reconstructed at once: lane `i` of [`reconstruct8_into`] is the shading-relevant part
//! of [`Scene::reconstruct`] for lane `i`'s hit, to the bit. The per-slot and per-vertex data
//! are gathered lane by lane; the barycentric interpolation, the instance transforms, the
//! normalisations, the shading-normal flip and the frame construction run in eight-lane form
//! with the scalar code's operations in the scalar code's order.
//!
//! API (for `path.rs`): [`Hit8`], [`reconstruct8_into`], [`from_normal_tangent8`].

use glam::{Vec2, Vec3};

use crate::accel::HitPacket8;
use crate::scene::{Scene, triangle_uvs};
use crate::wide::frame8::Frame8;
use crate::wide::lanes::{F8, LANES, M8, V3x8};

/// The shading-relevant part of eight hits, lane by lane: lane `i` holds the
/// [`HitContext`](crate::material::HitContext) fields `position`, `geometric_normal`, `wo`,
/// `frame`, `uv` and `t` of lane `i`'s hit. Lanes outside the mask passed to
/// [`reconstruct8_into`] hold unspecified values.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Hit8 {
    /// Hit positions (the barycentric point; `o + d t` where that is not finite).
    pub p: V3x8,
    /// Unit geometric normals (front face = the object-space winding side).
    pub ng: V3x8,
    /// `−d`: towards the ray origin.
    pub wo: V3x8,
    /// Shading frames.
    pub frame: Frame8,
    /// Texture coordinates `(u, v)`.
    pub uv: (F8, F8),
    /// Hit distances.
    pub t: F8,
}

/// [`woven_core::Frame::from_normal_tangent`] lane by lane: the tangent projected onto the
/// plane of `n` and normalised (times the reciprocal square root, as the scalar code), the
/// bitangent `n × t`; [`Frame8::from_normal`] on the lanes where the projection is (nearly)
/// zero or not finite.
#[inline(always)]
pub(crate) fn from_normal_tangent8(n: V3x8, t: V3x8) -> Frame8 {
    let tp = t - n * n.dot(t);
    let len2 = tp.dot(tp);
    // `!(len2.is_nan() || len2 <= 1e-12 || !len2.is_finite())`, as two compares (NaN fails both).
    let ok = len2.gt(F8::splat(1e-12)) & len2.lt(F8::splat(f32::INFINITY));
    let tt = tp * (1.0 / len2.sqrt());
    let built = Frame8 {
        t: tt,
        b: n.cross(tt),
        n,
    };
    if all(ok) {
        return built;
    }
    let fb = Frame8::from_normal(n);
    Frame8 {
        t: ok.select3(built.t, fb.t),
        b: ok.select3(built.b, fb.b),
        n,
    }
}

/// Stores a triangle's three texture coordinates in lane `i`.
#[inline(always)]
fn put_uv(uv: &mut [(F8, F8); 3], i: usize, uvs: [Vec2; 3]) {
    for k in 0..3 {
        uv[k].0.0[i] = uvs[k].x;
        uv[k].1.0[i] = uvs[k].y;
    }
}

/// Whether every lane of `m` is set (an AND reduction: cheaper than [`M8::bits`]).
#[inline(always)]
fn all(m: M8) -> bool {
    m.0.iter().fold(u32::MAX, |a, &b| a & b) == u32::MAX
}

/// Whether no lane of `m` is set.
#[inline(always)]
fn none(m: M8) -> bool {
    m.0.iter().fold(0, |a, &b| a | b) == 0
}

/// `(m.x_axis · v.x + m.y_axis · v.y) + m.z_axis · v.z` lane by lane: glam's
/// `Affine3A::transform_vector3` and `Mat3 * Vec3` (same order), columns `c`.
#[inline(always)]
fn mat_vec8(c: &[V3x8; 3], v: V3x8) -> V3x8 {
    c[0] * v.x + c[1] * v.y + c[2] * v.z
}

/// `a b0 + b b1 + c b2` lane by lane (the barycentric interpolation of [`Scene::reconstruct`]).
#[inline(always)]
fn lerp8(a: &[V3x8; 3], b0: F8, b1: F8, b2: F8) -> V3x8 {
    a[0] * b0 + a[1] * b1 + a[2] * b2
}

/// [`reconstruct8_into`] returning the result (tests).
#[cfg(test)]
#[inline(always)]
pub(crate) fn reconstruct8<const UV: bool>(
    scene: &Scene,
    h: &HitPacket8,
    o: &V3x8,
    d: &V3x8,
    mask: u8,
) -> Hit8 {
    let mut out = Hit8::default();
    reconstruct8_into::<UV>(scene, h, o, d, mask, &mut out);
    out
}

/// Lane `i` (bit `i` of `mask`; every such lane must have `h.slot[i] != u32::MAX`) is the
/// `position`, `geometric_normal`, `wo`, `frame`, `uv` and `t` of
/// `scene.reconstruct(h.slot[i], h.t[i], h.b1[i], h.b2[i], o_i, d_i)`, to the bit. Flat
/// triangles (build-time shading, [`Scene::flat`]) and triangles with interpolated shading
/// (with or without normals, UVs, instance transforms) may be mixed in one call. Lanes
/// outside `mask` are unspecified. With `UV = false` the texture coordinates are neither
/// gathered nor interpolated and `uv` is zero in every lane (for untextured materials).
///
/// `#[inline(always)]`: compiled with the caller's target features (AVX2 in the wide path).
/// Written into `out` (every field): no copy of the result when `out` lives in the caller's
/// lane state.
#[inline(always)]
pub(crate) fn reconstruct8_into<const UV: bool>(
    scene: &Scene,
    h: &HitPacket8,
    o: &V3x8,
    d: &V3x8,
    mask: u8,
    out: &mut Hit8,
) {
    let (t, b1, b2) = (F8(h.t), F8(h.b1), F8(h.b2));
    let b0 = (F8::ONE - b1) - b2;

    // Per lane gathers, first what every hit needs (the triangle, its normal, the flat
    // shading), then the vertex data of the lanes with interpolated shading.
    let mut w = [V3x8::ZERO; 3];
    let mut uv = [(F8::ZERO, F8::ZERO); 3];
    let mut interpolated = 0u8;
    let mut live = mask;
    while live != 0 {
        let i = live.trailing_zeros() as usize;
        live &= live - 1;
        let slot = h.slot[i] as usize;
        let info = &scene.slots[slot];
        let tri = &scene.accel.tris[slot];
        for k in 0..3 {
            w[k].set(i, Vec3::from(tri[k]));
        }
        out.ng.set(i, info.ng);
        match scene.flat.get(info.flat as usize) {
            Some(f) => {
                out.frame.t.set(i, f.frame.t);
                out.frame.b.set(i, f.frame.b);
                out.frame.n.set(i, f.frame.n);
                if UV {
                    put_uv(&mut uv, i, f.uv);
                }
            }
            None => interpolated |= 1 << i,
        }
    }
    if interpolated != 0 {
        interpolated_frames::<UV>(scene, h, interpolated, b0, b1, b2, &mut uv, out);
    }

    // The position, or `o + d t` where it is not finite (`x · 0 == 0` holds exactly for
    // finite `x`: one multiply and compare per lane instead of a classification). Lanes
    // outside the mask are finite unless the packet holds non-finite barycentrics there.
    let p = lerp8(&w, b0, b1, b2);
    let finite = (p.x * 0.0 + p.y * 0.0 + p.z * 0.0).eq(F8::ZERO);
    out.p = if all(finite) {
        p
    } else {
        finite.select3(p, *o + *d * t)
    };
    out.uv = if UV {
        (
            uv[0].0 * b0 + uv[1].0 * b1 + uv[2].0 * b2,
            uv[0].1 * b0 + uv[1].1 * b1 + uv[2].1 * b2,
        )
    } else {
        (F8::ZERO, F8::ZERO)
    };
    out.wo = -*d;
    out.t = t;
}

/// `Scene::interpolated_shading` (without `dP/dV`) and `shading_normal` for the lanes in
/// `lanes`: their frames go to `out.frame`, their vertex UVs to `uv` (when `UV`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn interpolated_frames<const UV: bool>(
    scene: &Scene,
    h: &HitPacket8,
    lanes: u8,
    b0: F8,
    b1: F8,
    b2: F8,
    uv: &mut [(F8, F8); 3],
    out: &mut Hit8,
) {
    let mut dpdu = [V3x8::ZERO; 3];
    let mut nrm = [V3x8::ZERO; 3];
    // Lanes with normals; lanes with a transform.
    let (mut normals, mut transformed) = (M8::NONE, M8::NONE);
    let mut instance = [0u32; LANES];
    let mut live = lanes;
    while live != 0 {
        let i = live.trailing_zeros() as usize;
        live &= live - 1;
        let info = &scene.slots[h.slot[i] as usize];
        let inst = &scene.instances[info.instance as usize];
        let mesh = &scene.meshes[inst.mesh as usize];
        let idx = info.idx.map(|k| k as usize);
        // One bounds check per array: every index is at most the largest.
        let top = idx[0].max(idx[1]).max(idx[2]);
        let dp = &mesh.dpdu[..=top];
        for k in 0..3 {
            dpdu[k].set(i, dp[idx[k]]);
        }
        if let Some(ns) = mesh.normals.as_deref() {
            normals.0[i] = u32::MAX;
            let ns = &ns[..=top];
            for k in 0..3 {
                nrm[k].set(i, ns[idx[k]]);
            }
        }
        if !inst.identity {
            transformed.0[i] = u32::MAX;
            instance[i] = info.instance;
        }
        if UV {
            let uvs = match &mesh.uvs {
                Some(uvs) => {
                    let uvs = &uvs[..=top];
                    idx.map(|k| uvs[k])
                }
                None => triangle_uvs(mesh, info.prim, info.idx),
            };
            put_uv(uv, i, uvs);
        }
    }
    let mut tangent = lerp8(&dpdu, b0, b1, b2);
    let mut n = lerp8(&nrm, b0, b1, b2);
    if !none(transformed) {
        // The transforms, gathered only when some lane has one.
        let mut to_world = [V3x8::ZERO; 3];
        let mut normal_matrix = [V3x8::ZERO; 3];
        for (i, &ii) in instance.iter().enumerate() {
            if transformed.get(i) {
                let inst = &scene.instances[ii as usize];
                let m = &inst.to_world.matrix3;
                to_world[0].set(i, Vec3::from(m.x_axis));
                to_world[1].set(i, Vec3::from(m.y_axis));
                to_world[2].set(i, Vec3::from(m.z_axis));
                let nm = &inst.normal_matrix;
                normal_matrix[0].set(i, nm.x_axis);
                normal_matrix[1].set(i, nm.y_axis);
                normal_matrix[2].set(i, nm.z_axis);
            }
        }
        tangent = transformed.select3(mat_vec8(&to_world, tangent), tangent);
        n = transformed.select3(mat_vec8(&normal_matrix, n), n);
    }
    // `shading_normal`: `try_normalize` (times the reciprocal length where that is finite
    // and positive) else `ng`; `ng` without normals; then kept on `ng`'s side.
    let ng = out.ng;
    let rcp = 1.0 / n.length();
    let ok = rcp.gt(F8::ZERO) & rcp.lt(F8::splat(f32::INFINITY)) & normals;
    let ns = ok.select3(n * rcp, ng);
    let ns = ns.dot(ng).lt(F8::ZERO).select3(-ns, ns);
    let built = from_normal_tangent8(ns, tangent);
    if lanes == 0xff {
        out.frame = built;
    } else {
        let m = M8::from_bits(lanes);
        out.frame.t = m.select3(built.t, out.frame.t);
        out.frame.b = m.select3(built.b, out.frame.b);
        out.frame.n = m.select3(built.n, out.frame.n);
    }
}

/// Number of lanes (for the tests' loops).
const _: () = assert!(LANES == 8);

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // lanes compared index by index
mod tests {
    use super::super::frame8::tests::direction;
    use super::super::math8::tests::{Rng, same};
    use super::*;
    use crate::accel::RayPacket8;
    use crate::camera::{Camera, LookAt};
    use crate::material::Material;
    use crate::mesh::Mesh;
    use crate::scene::{NOT_FLAT, SceneBuilder};
    use glam::{Affine3A, Quat};
    use woven_core::Frame;

    fn same3(a: Vec3, b: Vec3) -> bool {
        same(a.x, b.x) && same(a.y, b.y) && same(a.z, b.z)
    }

    /// `mesh` with its normals replaced (`None`: removed) and its UVs kept or removed.
    fn variant(mesh: &Mesh, normals: Option<Vec<Vec3>>, uvs: bool) -> Mesh {
        Mesh::new(
            mesh.positions.clone(),
            normals,
            uvs.then(|| mesh.uvs.clone()).flatten(),
            mesh.indices.clone(),
        )
        .unwrap()
    }

    /// Everything reconstruction distinguishes, each as its own instance (index in brackets):
    /// a rotated box [0] and a mirrored, scaled, rotated quad [1] (flat: build-time shading);
    /// an untransformed smooth sphere [2]; a non-uniformly scaled, rotated sphere [3]; a
    /// mirrored (negative determinant) cylinder [4]; a sphere without normals [5]; a sphere
    /// without UVs [6]; a sphere with inward normals (always flipped to the front) [7]; a
    /// sphere with scrambled normals (random lengths and signs, some zero: `try_normalize`
    /// fails where they cancel) under a shear [8].
    fn scene() -> Scene {
        let mut b = SceneBuilder::new();
        let m = b.add_material(Material::Diffuse {
            reflectance: Vec3::splat(0.5),
            texture: None,
        });
        let sphere = Mesh::sphere(0.45, 20, 10).unwrap();
        let n0 = sphere.normals.clone().unwrap();
        let inward: Vec<Vec3> = n0.iter().map(|n| -*n).collect();
        let mut rng = Rng(0x005e_ed0f_4a11_b0b5);
        // Latitude rows 3 and 4 (21 vertices each) zero or tiny: `try_normalize` fails on
        // the band between them.
        let scrambled: Vec<Vec3> = n0
            .iter()
            .enumerate()
            .map(|(k, n)| match rng.bits() % 6 {
                _ if (63..105).contains(&k) && k % 2 == 0 => Vec3::ZERO,
                _ if (63..105).contains(&k) => *n * 1e-30,
                0 => Vec3::ZERO,
                1 => -*n * rng.range(0.1, 3.0),
                2 => direction(&mut rng),
                _ => *n * rng.range(0.1, 3.0),
            })
            .collect();
        let meshes = [
            Mesh::cuboid(Vec3::new(1.0, 0.6, 0.4)).unwrap(),
            Mesh::rectangle(2.0, 1.5, 3, 2).unwrap(),
            sphere.clone(),
            sphere.clone(),
            Mesh::cylinder(0.4, 0.9, 17).unwrap(),
            variant(&sphere, None, true),
            variant(&sphere, Some(n0.clone()), false),
            variant(&sphere, Some(inward), true),
            variant(&sphere, Some(scrambled), true),
        ];
        let shear = Affine3A::from_cols_array(&[
            1.0, 0.3, 0.0, 0.0, 1.0, 0.0, -0.4, 0.2, 1.0, 1.1, 1.1, 0.5,
        ]);
        let transforms = [
            Affine3A::from_rotation_translation(
                Quat::from_rotation_z(0.4),
                Vec3::new(0.0, 0.0, 0.5),
            ),
            Affine3A::from_scale_rotation_translation(
                Vec3::new(-1.5, 0.7, 1.0),
                Quat::from_rotation_x(0.3),
                Vec3::new(0.2, -0.1, -0.4),
            ),
            Affine3A::from_translation(Vec3::new(1.2, 0.8, 0.3)),
            Affine3A::from_scale_rotation_translation(
                Vec3::new(1.6, 0.7, 1.1),
                Quat::from_euler(glam::EulerRot::XYZ, 0.3, -0.7, 1.1),
                Vec3::new(-1.3, 0.9, 0.2),
            ),
            Affine3A::from_scale_rotation_translation(
                Vec3::new(1.0, -1.0, 1.3),
                Quat::from_rotation_y(0.5),
                Vec3::new(-1.0, -1.0, -0.5),
            ),
            Affine3A::from_translation(Vec3::new(1.3, -1.1, 0.6)),
            Affine3A::from_rotation_translation(
                Quat::from_rotation_x(1.0),
                Vec3::new(0.0, 1.4, -0.8),
            ),
            Affine3A::from_translation(Vec3::new(-0.3, -1.5, 1.3)),
            shear,
        ];
        for (mesh, tr) in meshes.into_iter().zip(transforms) {
            let id = b.add_mesh(mesh);
            b.add_instance(id, m, tr);
        }
        b.set_camera(Camera::Perspective {
            look_at: LookAt {
                eye: Vec3::new(0.0, -4.0, 2.0),
                target: Vec3::ZERO,
                up: Vec3::Z,
            },
            fov_y_degrees: 40.0,
        });
        b.build().unwrap()
    }

    /// Every field of every lane in `mask` against `Scene::reconstruct`, by bits (any NaN
    /// equal to any NaN).
    fn check(scene: &Scene, hp: &HitPacket8, o: &V3x8, d: &V3x8, mask: u8, w: &Hit8) {
        for i in 0..LANES {
            if mask >> i & 1 == 0 {
                continue;
            }
            let s = scene.reconstruct(hp.slot[i], hp.t[i], hp.b1[i], hp.b2[i], o.get(i), d.get(i));
            let c = &s.ctx;
            let f = w.frame.lane(i);
            let lane = format!(
                "lane {i}: slot {} b1 {} b2 {}",
                hp.slot[i], hp.b1[i], hp.b2[i]
            );
            assert!(same3(w.p.get(i), c.position), "position {lane}");
            assert!(same3(w.ng.get(i), c.geometric_normal), "ng {lane}");
            assert!(same3(w.wo.get(i), c.wo), "wo {lane}");
            assert!(
                same3(f.t, c.frame.t) && same3(f.b, c.frame.b) && same3(f.n, c.frame.n),
                "frame {lane}: {f:?} vs {:?}",
                c.frame
            );
            assert!(
                same(w.uv.0.0[i], c.uv.x) && same(w.uv.1.0[i], c.uv.y),
                "uv {lane}"
            );
            assert!(same(w.t.0[i], c.t), "t {lane}");
        }
    }

    #[inline(always)]
    fn check_plain(scene: &Scene, hp: &HitPacket8, o: &V3x8, d: &V3x8, mask: u8) {
        let w = reconstruct8::<true>(scene, hp, o, d, mask);
        check(scene, hp, o, d, mask, &w);
        check_no_uv(
            scene,
            hp,
            o,
            d,
            mask,
            &w,
            &reconstruct8::<false>(scene, hp, o, d, mask),
        );
    }

    /// [`check_plain`] with the kernels compiled for AVX2 (inlined here).
    #[target_feature(enable = "avx2")]
    fn check_avx2(scene: &Scene, hp: &HitPacket8, o: &V3x8, d: &V3x8, mask: u8) {
        check_plain(scene, hp, o, d, mask);
    }

    /// `reconstruct8::<false>` gives `reconstruct8::<true>`'s fields, `uv` zero.
    fn check_no_uv(_: &Scene, _: &HitPacket8, _: &V3x8, _: &V3x8, mask: u8, w: &Hit8, n: &Hit8) {
        for i in (0..LANES).filter(|i| mask >> i & 1 != 0) {
            let (a, b) = (w.frame.lane(i), n.frame.lane(i));
            assert!(same3(w.p.get(i), n.p.get(i)) && same3(w.ng.get(i), n.ng.get(i)));
            assert!(same3(w.wo.get(i), n.wo.get(i)) && same(w.t.0[i], n.t.0[i]));
            assert!(same3(a.t, b.t) && same3(a.b, b.b) && same3(a.n, b.n));
            assert!(n.uv.0.0[i] == 0.0 && n.uv.1.0[i] == 0.0);
        }
    }

    fn check_both(scene: &Scene, hp: &HitPacket8, o: &V3x8, d: &V3x8, mask: u8) {
        check_plain(scene, hp, o, d, mask);
        if is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked above).
            unsafe { check_avx2(scene, hp, o, d, mask) };
        }
    }

    /// A random ray: from outside the scene towards a point of it, or from inside it.
    fn ray(rng: &mut Rng) -> (Vec3, Vec3) {
        let target = Vec3::new(
            rng.range(-2.0, 2.0),
            rng.range(-2.0, 2.0),
            rng.range(-1.2, 1.8),
        );
        let o = if rng.bits().is_multiple_of(4) {
            Vec3::new(
                rng.range(-1.5, 1.5),
                rng.range(-1.5, 1.5),
                rng.range(-1.0, 1.5),
            )
        } else {
            direction(rng).normalize_or(Vec3::Z) * rng.range(4.0, 7.0)
        };
        (o, (target - o).normalize_or(Vec3::X))
    }

    /// 4,096 packets of random rays (some lanes inactive), traced by `closest8` and, lane by
    /// lane, by `closest`; every hit lane's fields equal `Scene::reconstruct`'s bits, in the
    /// plain and the AVX2 build; every instance (flat, untransformed, transformed, mirrored,
    /// without normals or UVs, flipped and failing shading normals) is hit many times.
    #[test]
    fn reconstruct8_matches_scalar_on_traced_hits() {
        let scene = scene();
        assert!(
            scene
                .slots
                .iter()
                .all(|s| (s.flat != NOT_FLAT) == (s.instance < 2))
        );
        let mut rng = Rng(0x7a3b_91c2_d4e5_f607);
        let mut per_instance = [0usize; 9];
        let (mut flipped, mut failed) = (0usize, 0usize);
        for n in 0..4096 {
            let active = (rng.bits() as u8) | if n % 2 == 0 { 0xff } else { 0 };
            let mut r = RayPacket8 {
                o: [[0.0; LANES]; 3],
                d: [[0.0; LANES]; 3],
                tmin: [0.0; LANES],
                tmax: [f32::INFINITY; LANES],
                skip: [u32::MAX; LANES],
            };
            for i in 0..LANES {
                let (o, d) = ray(&mut rng);
                r.set(i, o, d, 0.0, f32::INFINITY, u32::MAX);
            }
            let hp = if n % 3 == 0 {
                // Lane by lane through the single-ray query.
                let mut hp = scene.accel.closest8(&r, 0);
                for i in 0..LANES {
                    if active >> i & 1 != 0
                        && let Some((slot, t, b1, b2)) =
                            scene
                                .accel
                                .closest(r.origin(i), r.dir(i), 0.0, f32::INFINITY, u32::MAX)
                    {
                        (hp.slot[i], hp.t[i], hp.b1[i], hp.b2[i]) = (slot, t, b1, b2);
                    }
                }
                hp
            } else {
                scene.accel.closest8(&r, active)
            };
            let o = V3x8::from_fn(|i| r.origin(i));
            let d = V3x8::from_fn(|i| r.dir(i));
            let mut mask = 0u8;
            for i in 0..LANES {
                if active >> i & 1 != 0 && hp.slot[i] != u32::MAX {
                    mask |= 1 << i;
                    let info = &scene.slots[hp.slot[i] as usize];
                    per_instance[info.instance as usize] += 1;
                    let s = scene.reconstruct(
                        hp.slot[i],
                        hp.t[i],
                        hp.b1[i],
                        hp.b2[i],
                        o.get(i),
                        d.get(i),
                    );
                    if info.instance == 7 {
                        flipped += 1;
                    }
                    if info.instance == 8 && s.ctx.frame.n == info.ng {
                        failed += 1;
                    }
                }
            }
            check_both(&scene, &hp, &o, &d, mask);
        }
        println!("W4 hits per instance {per_instance:?}, flipped {flipped}, failed {failed}");
        assert!(per_instance.iter().all(|&k| k > 300), "{per_instance:?}");
        assert!(flipped > 300 && failed > 30, "{flipped} {failed}");
    }

    /// Synthetic hits on random slots with awkward barycentrics (outside the triangle, huge,
    /// NaN, infinite: the position falls back to `o + d t`) and awkward rays: bits equal.
    #[test]
    fn reconstruct8_matches_scalar_on_awkward_inputs() {
        let scene = scene();
        let n_slots = scene.slots.len() as u64;
        let mut rng = Rng(0x0123_4567_89ab_cdef);
        let mut fallback = 0usize;
        for _ in 0..4096 {
            let mut hp = HitPacket8::NONE;
            let mask = rng.bits() as u8;
            for i in 0..LANES {
                if mask >> i & 1 != 0 {
                    hp.slot[i] = (rng.bits() % n_slots) as u32;
                }
                let k = rng.bits() % 4;
                let (b1, b2) = if k == 0 {
                    (rng.awkward(1e30), rng.awkward(2.0))
                } else {
                    let (x, y) = (rng.unit(), rng.unit());
                    if k == 1 {
                        (x, y)
                    } else {
                        (x * (1.0 - y), y * x)
                    }
                };
                (hp.t[i], hp.b1[i], hp.b2[i]) = (rng.awkward(10.0).abs(), b1, b2);
            }
            let os: [Vec3; LANES] = core::array::from_fn(|_| {
                Vec3::new(rng.awkward(5.0), rng.range(-5.0, 5.0), rng.range(-5.0, 5.0))
            });
            let ds: [Vec3; LANES] = core::array::from_fn(|_| direction(&mut rng));
            let (o, d) = (V3x8::from_fn(|i| os[i]), V3x8::from_fn(|i| ds[i]));
            for i in 0..LANES {
                if mask >> i & 1 != 0 {
                    let w = &scene.accel.tris[hp.slot[i] as usize];
                    let b0 = 1.0 - hp.b1[i] - hp.b2[i];
                    if !(w[0] * b0 + w[1] * hp.b1[i] + w[2] * hp.b2[i]).is_finite() {
                        fallback += 1;
                    }
                }
            }
            check_both(&scene, &hp, &o, &d, mask);
        }
        assert!(fallback > 100, "{fallback}");
    }

    /// `from_normal_tangent8` against `Frame::from_normal_tangent` on 16,384 random and awkward
    /// (axis, parallel, zero, huge, NaN) tangents, plain and AVX2.
    #[test]
    fn from_normal_tangent8_matches_scalar_bits() {
        fn run(ns: &[Vec3; LANES], ts: &[Vec3; LANES]) {
            let f = from_normal_tangent8(V3x8::from_fn(|i| ns[i]), V3x8::from_fn(|i| ts[i]));
            for i in 0..LANES {
                let (a, b) = (f.lane(i), Frame::from_normal_tangent(ns[i], ts[i]));
                assert!(
                    same3(a.t, b.t) && same3(a.b, b.b) && same3(a.n, b.n),
                    "{} {}: {a:?} vs {b:?}",
                    ns[i],
                    ts[i]
                );
            }
        }
        #[target_feature(enable = "avx2")]
        fn run_avx2(ns: &[Vec3; LANES], ts: &[Vec3; LANES]) {
            run(ns, ts)
        }
        let mut rng = Rng(0xfeed_beef_0000_1111);
        let avx2 = is_x86_feature_detected!("avx2");
        let mut fallbacks = 0;
        for _ in 0..2048 {
            let ns: [Vec3; LANES] = core::array::from_fn(|_| direction(&mut rng));
            let ts: [Vec3; LANES] = core::array::from_fn(|i| match rng.bits() % 8 {
                0 => ns[i] * rng.range(-3.0, 3.0),
                1 => Vec3::ZERO,
                2 => (ns[i] + direction(&mut rng) * 1e-7) * 0.5,
                3 => direction(&mut rng) * 1e20,
                _ => direction(&mut rng) * rng.range(0.01, 5.0),
            });
            for i in 0..LANES {
                let tp = ts[i] - ns[i] * ns[i].dot(ts[i]);
                let l2 = tp.length_squared();
                fallbacks += usize::from(!(l2 > 1e-12 && l2 < f32::INFINITY));
            }
            run(&ns, &ts);
            if avx2 {
                // SAFETY: the CPU has AVX2 (checked above).
                unsafe { run_avx2(&ns, &ts) };
            }
        }
        assert!(fallbacks > 1000, "{fallbacks}");
    }

    /// What `path.rs` does per lane today (the flat shortcut, `Scene::reconstruct` otherwise,
    /// stores into the lanes): the scalar side of the cost comparison.
    #[inline(always)]
    fn scalar8(scene: &Scene, h: &HitPacket8, o: &V3x8, d: &V3x8, mask: u8, at: &mut Hit8) {
        let mut m = mask;
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            let (slot, t, b1, b2) = (h.slot[i], h.t[i], h.b1[i], h.b2[i]);
            let (o, d) = (o.get(i), d.get(i));
            let info = &scene.slots[slot as usize];
            let (position, frame, uv) = match scene.flat.get(info.flat as usize) {
                Some(f) => {
                    let b0 = 1.0 - b1 - b2;
                    let w = &scene.accel.tris[slot as usize];
                    let p = Vec3::from(w[0] * b0 + w[1] * b1 + w[2] * b2);
                    let p = if p.is_finite() { p } else { o + d * t };
                    (p, f.frame, f.uv[0] * b0 + f.uv[1] * b1 + f.uv[2] * b2)
                }
                None => {
                    let h = scene.reconstruct(slot, t, b1, b2, o, d);
                    (h.ctx.position, h.ctx.frame, h.ctx.uv)
                }
            };
            at.p.set(i, position);
            at.ng.set(i, info.ng);
            at.wo.set(i, -d);
            at.frame.t.set(i, frame.t);
            at.frame.b.set(i, frame.b);
            at.frame.n.set(i, frame.n);
            at.uv.0.0[i] = uv.x;
            at.uv.1.0[i] = uv.y;
            at.t.0[i] = t;
        }
    }

    type Batch = (HitPacket8, V3x8, V3x8, u8);

    /// The wide side of the cost comparison (callgrind `--toggle-collect='*wide_batch*'`).
    #[inline(never)]
    #[target_feature(enable = "avx2")]
    fn wide_batch(scene: &Scene, batch: &[Batch], out: &mut [Hit8]) {
        for ((hp, o, d, m), r) in batch.iter().zip(out) {
            reconstruct8_into::<true>(scene, hp, o, d, *m, r);
        }
    }

    /// [`wide_batch`] without texture coordinates (`--toggle-collect='*nouv_batch*'`).
    #[inline(never)]
    #[target_feature(enable = "avx2")]
    fn nouv_batch(scene: &Scene, batch: &[Batch], out: &mut [Hit8]) {
        for ((hp, o, d, m), r) in batch.iter().zip(out) {
            reconstruct8_into::<false>(scene, hp, o, d, *m, r);
        }
    }

    /// The scalar side (callgrind `--toggle-collect='*scalar_batch*'`).
    #[inline(never)]
    #[target_feature(enable = "avx2")]
    fn scalar_batch(scene: &Scene, batch: &[Batch], out: &mut [Hit8]) {
        for ((hp, o, d, m), r) in batch.iter().zip(out) {
            scalar8(scene, hp, o, d, *m, r);
        }
    }

    /// Camera-like packets (eight rays through neighbouring points) on the cross-check's
    /// `rough_conductor` geometry (a smooth 64 × 32 sphere on a flat floor): the wide and the
    /// per-lane scalar reconstruction agree lane by lane. Also the callgrind driver for their
    /// cost (`/work/scratch/w4/cg.sh`).
    #[test]
    fn reconstruct8_batches_match_per_lane_path() {
        if !is_x86_feature_detected!("avx2") {
            return;
        }
        let mut b = SceneBuilder::new();
        let m = b.add_material(Material::Diffuse {
            reflectance: Vec3::splat(0.5),
            texture: None,
        });
        let ball = b.add_mesh(Mesh::sphere(1.0, 64, 32).unwrap());
        let floor = b.add_mesh(Mesh::rectangle(8.0, 8.0, 1, 1).unwrap());
        b.add_instance(ball, m, Affine3A::IDENTITY);
        b.add_instance(
            floor,
            m,
            Affine3A::from_translation(Vec3::new(0.0, 0.0, -1.0)),
        );
        b.set_camera(Camera::Perspective {
            look_at: LookAt {
                eye: Vec3::new(0.0, -5.0, 2.5),
                target: Vec3::new(0.0, 0.0, 0.6),
                up: Vec3::Z,
            },
            fov_y_degrees: 40.0,
        });
        let scene = b.build().unwrap();
        let mode = std::env::var("W4_BATCH").unwrap_or_default();
        let eye = Vec3::new(0.0, -5.0, 2.5);
        let mut rng = Rng(0x0dd_ba11_cafe_f00d);
        let mut batch: Vec<Batch> = Vec::new();
        let (mut flat, mut curved) = (0usize, 0usize);
        while batch.len() < 2048 {
            let c = Vec2::new(rng.range(-1.3, 1.3), rng.range(-1.3, 1.3));
            let mut r = RayPacket8 {
                o: [[0.0; LANES]; 3],
                d: [[0.0; LANES]; 3],
                tmin: [0.0; LANES],
                tmax: [f32::INFINITY; LANES],
                skip: [u32::MAX; LANES],
            };
            for i in 0..LANES {
                let target = Vec3::new(
                    c.x + 0.02 * (i % 4) as f32,
                    0.0,
                    0.6 + c.y + 0.02 * (i / 4) as f32,
                );
                r.set(
                    i,
                    eye,
                    (target - eye).normalize(),
                    0.0,
                    f32::INFINITY,
                    u32::MAX,
                );
            }
            let hp = scene.accel.closest8(&r, 0xff);
            let mut mask = 0u8;
            for i in 0..LANES {
                let s = hp.slot[i];
                if s == u32::MAX {
                    continue;
                }
                let is_flat = scene.slots[s as usize].flat != NOT_FLAT;
                // `W4_BATCH=curved` / `flat`: only the sphere's / the floor's lanes.
                if (mode == "curved" && is_flat) || (mode == "flat" && !is_flat) {
                    continue;
                }
                mask |= 1 << i;
                if is_flat {
                    flat += 1;
                } else {
                    curved += 1;
                }
            }
            if mask != 0 {
                let o = V3x8::from_fn(|i| r.origin(i));
                let d = V3x8::from_fn(|i| r.dir(i));
                batch.push((hp, o, d, mask));
            }
        }
        let mut wide = vec![Hit8::default(); batch.len()];
        let mut scalar = vec![Hit8::default(); batch.len()];
        // SAFETY: the CPU has AVX2 (checked above).
        unsafe {
            wide_batch(&scene, &batch, &mut wide);
            if std::env::var("W4_NOUV").is_ok() {
                // The cost without texture coordinates (callgrind comparison only).
                let mut no_uv = vec![Hit8::default(); batch.len()];
                nouv_batch(&scene, &batch, &mut no_uv);
                for (w, n) in wide.iter().zip(&no_uv) {
                    assert!(same3(w.frame.n.get(0), n.frame.n.get(0)));
                }
            }
            scalar_batch(&scene, &batch, &mut scalar);
        }
        for ((hp, o, d, m), w) in batch.iter().zip(&wide) {
            check(&scene, hp, o, d, *m, w);
        }
        for (((_, _, _, m), w), s) in batch.iter().zip(&wide).zip(&scalar) {
            for i in (0..LANES).filter(|i| m >> i & 1 != 0) {
                let (a, b) = (w.frame.lane(i), s.frame.lane(i));
                assert!(same3(w.p.get(i), s.p.get(i)) && same3(a.n, b.n) && same3(a.t, b.t));
                assert!(same(w.uv.0.0[i], s.uv.0.0[i]) && same(w.uv.1.0[i], s.uv.1.0[i]));
            }
        }
        if mode.is_empty() {
            assert!(flat > 1000 && curved > 1000, "{flat} {curved}");
        }
        println!(
            "W4 batch: {} packets, {flat} flat and {curved} curved lanes",
            batch.len()
        );
    }
}
