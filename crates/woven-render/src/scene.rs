//! The built scene: world-space triangles in a BVH, per-slot hit data, lights and camera, and
//! the reconstruction of a hit's shading context from a BVH hit.

use glam::{Affine3A, Mat3, Vec2, Vec3, Vec3A};
use woven_core::Frame;

use crate::accel::Accel;
use crate::camera::{Camera, CameraBasis};
use crate::hit::{HitContext, SurfaceHit, offset_scale};
use crate::light::SceneLight;
use crate::material::Material;
use crate::mesh::Mesh;

/// Index of a mesh in the builder.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MeshId(pub u32);

/// Index of a material in the builder.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MaterialId(pub u32);

/// Index of an instance in the builder (also [`HitContext::instance`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct InstanceId(pub u32);

#[derive(Clone, Debug)]
pub(crate) struct InstanceData {
    pub mesh: u32,
    pub material: u32,
    pub to_world: Affine3A,
    pub normal_matrix: Mat3,
    pub flip: bool,
    pub light: Option<u32>,
    /// The mesh is planar (one plane, one shading normal): the woven shadow test's flat
    /// approximation is exact there; curved meshes trace its second lookup (docs/model.md §8, paper §6.3).
    pub planar: bool,
    /// The transform is the identity: hit reconstruction skips the vector transforms.
    pub identity: bool,
}

/// Per BVH slot: everything a hit needs before touching the mesh (one load instead of the
/// slot → triangle → instance chain, and the normalised geometric normal precomputed).
#[derive(Clone, Copy, Debug)]
pub(crate) struct SlotInfo {
    /// Unit geometric normal, front face = the object-space winding side.
    pub ng: Vec3,
    pub instance: u32,
    pub prim: u32,
    pub material: u32,
    /// The triangle's vertex indices in its mesh.
    pub idx: [u32; 3],
    /// Index in [`Scene::flat`] when the triangle's shading is constant, else [`NOT_FLAT`].
    pub flat: u32,
}

/// [`SlotInfo::flat`] of a triangle whose shading varies over it.
pub(crate) const NOT_FLAT: u32 = u32::MAX;

/// The world-space shading of a triangle whose three vertices carry the same `dP/dU`, `dP/dV`
/// and shading normal (every triangle of a flat quad or a box face): the barycentric
/// interpolation of [`Scene::reconstruct`] gives the same vectors (to rounding) at every point,
/// so they and the shading frame are computed once at build time instead of per hit.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FlatShading {
    pub frame: Frame,
    pub dpdu: Vec3,
    pub dpdv: Vec3,
    /// The triangle's three texture coordinates (copied here so that a flat hit needs neither
    /// its instance nor its mesh).
    pub uv: [Vec2; 3],
}

impl FlatShading {
    /// The constant shading of triangle `idx` of `mesh` placed by `inst` (unit geometric
    /// normal `ng`), or `None` when its vertices differ. Same operations as the per-hit path.
    pub(crate) fn of_triangle(
        mesh: &Mesh,
        inst: &InstanceData,
        prim: u32,
        idx: [u32; 3],
        ng: Vec3,
    ) -> Option<FlatShading> {
        let [i0, i1, i2] = idx.map(|i| i as usize);
        let same = |a: &[Vec3]| a[i0] == a[i1] && a[i0] == a[i2];
        if !same(&mesh.dpdu)
            || !same(&mesh.dpdv)
            || mesh.normals.as_deref().is_some_and(|n| !same(n))
        {
            return None;
        }
        let (mut dpdu, mut dpdv) = (mesh.dpdu[i0], mesh.dpdv[i0]);
        if !inst.identity {
            dpdu = inst.to_world.transform_vector3(dpdu);
            dpdv = inst.to_world.transform_vector3(dpdv);
        }
        let frame = Frame::from_normal_tangent(
            shading_normal(mesh.normals.as_deref().map(|n| n[i0]), inst, ng),
            dpdu,
        );
        Some(FlatShading {
            frame,
            dpdu,
            dpdv,
            uv: triangle_uvs(mesh, prim, idx),
        })
    }
}

/// The texture coordinates of triangle `prim` (vertex indices `idx`) of `mesh`.
#[inline(always)]
pub(crate) fn triangle_uvs(mesh: &Mesh, prim: u32, idx: [u32; 3]) -> [Vec2; 3] {
    match &mesh.uvs {
        Some(uv) => idx.map(|i| uv[i as usize]),
        None => mesh.triangle_uvs(prim as usize),
    }
}

/// The world shading normal from an interpolated object-space one (`None`: the mesh has no
/// normals), kept on the geometric normal's side.
#[inline(always)]
fn shading_normal(n: Option<Vec3>, inst: &InstanceData, ng: Vec3) -> Vec3 {
    let ns = match n {
        Some(n) => {
            let n = if inst.identity {
                n
            } else {
                inst.normal_matrix * n
            };
            n.try_normalize().unwrap_or(ng)
        }
        None => ng,
    };
    if ns.dot(ng) < 0.0 { -ns } else { ns }
}

/// A built, valid scene ready to render (immutable, shared by all render threads).
pub struct Scene {
    pub(crate) meshes: Vec<Mesh>,
    pub(crate) materials: Vec<Material>,
    pub(crate) instances: Vec<InstanceData>,
    /// Global triangle id → (instance, triangle in mesh).
    pub(crate) tri_ref: Vec<(u32, u32)>,
    pub(crate) accel: Accel,
    /// Per BVH slot (see [`SlotInfo`]).
    pub(crate) slots: Vec<SlotInfo>,
    /// The constant shading of flat triangles ([`SlotInfo::flat`]).
    pub(crate) flat: Vec<FlatShading>,
    pub(crate) lights: Vec<SceneLight>,
    pub(crate) env_light: Option<u32>,
    pub(crate) distant_cones: Vec<u32>,
    pub(crate) camera: Camera,
    pub(crate) basis: CameraBasis,
    pub(crate) shadow_walk: bool,
}

impl std::fmt::Debug for Scene {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Scene")
            .field("triangles", &self.tri_ref.len())
            .field("instances", &self.instances.len())
            .field("lights", &self.lights.len())
            .finish()
    }
}

impl Scene {
    /// Number of triangles after flattening instances.
    pub fn triangle_count(&self) -> usize {
        self.tri_ref.len()
    }

    /// The camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The material with id `id`.
    pub fn material(&self, id: MaterialId) -> Option<&Material> {
        self.materials.get(id.0 as usize)
    }

    /// Distance to the closest surface along `o + t d` for `t` in `(0, tmax)` (`d` unit).
    pub fn hit_distance(&self, o: Vec3, d: Vec3, tmax: f32) -> Option<f32> {
        self.accel.closest(o, d, 0.0, tmax, u32::MAX).map(|h| h.1)
    }

    /// The full hit context of the closest surface along `o + t d`, `t > 0` (`d` unit).
    pub fn closest_hit(&self, o: Vec3, d: Vec3) -> Option<HitContext> {
        self.intersect(o, d, 0.0, f32::INFINITY, u32::MAX)
            .map(|h| h.ctx)
    }

    /// True when any surface (null ones included) lies along `o + t d` for `t` in `(0, tmax)`.
    pub fn occluded(&self, o: Vec3, d: Vec3, tmax: f32) -> bool {
        self.accel.occluded(o, d, 0.0, tmax, u32::MAX)
    }

    /// Closest hit along `o + t d`, `t` in `(tmin, tmax)`, skipping slot `skip`.
    #[inline]
    pub(crate) fn intersect(
        &self,
        o: Vec3,
        d: Vec3,
        tmin: f32,
        tmax: f32,
        skip: u32,
    ) -> Option<SurfaceHit> {
        let (slot, t, b1, b2) = self.accel.closest(o, d, tmin, tmax, skip)?;
        Some(self.reconstruct(slot, t, b1, b2, o, d))
    }

    /// The shading frame, `dP/dU`, `dP/dV` and texture coordinates of a hit on a triangle
    /// whose shading varies (barycentric interpolation of its vertices' attributes).
    #[inline(never)]
    fn interpolated_shading(
        &self,
        info: &SlotInfo,
        b0: f32,
        b1: f32,
        b2: f32,
    ) -> (Frame, Vec3, Vec3, Vec2) {
        let inst = &self.instances[info.instance as usize];
        let mesh = &self.meshes[inst.mesh as usize];
        let [uv0, uv1, uv2] = triangle_uvs(mesh, info.prim, info.idx);
        let uv = uv0 * b0 + uv1 * b1 + uv2 * b2;
        let [i0, i1, i2] = info.idx.map(|i| i as usize);
        // Vec3A: the same per-component arithmetic as Vec3 (no fused operations), in SIMD.
        let lerp = |a: &[Vec3]| {
            Vec3::from(Vec3A::from(a[i0]) * b0 + Vec3A::from(a[i1]) * b1 + Vec3A::from(a[i2]) * b2)
        };
        let (mut dpdu, mut dpdv) = (lerp(&mesh.dpdu), lerp(&mesh.dpdv));
        if !inst.identity {
            dpdu = inst.to_world.transform_vector3(dpdu);
            dpdv = inst.to_world.transform_vector3(dpdv);
        }
        let ns = shading_normal(mesh.normals.as_deref().map(lerp), inst, info.ng);
        (Frame::from_normal_tangent(ns, dpdu), dpdu, dpdv, uv)
    }

    /// Rebuilds the hit context from a slot and barycentrics.
    #[inline(always)]
    pub(crate) fn reconstruct(
        &self,
        slot: u32,
        t: f32,
        b1: f32,
        b2: f32,
        o: Vec3,
        d: Vec3,
    ) -> SurfaceHit {
        let info = &self.slots[slot as usize];
        let (ii, prim, ng) = (info.instance, info.prim, info.ng);
        let b0 = 1.0 - b1 - b2;
        let w = &self.accel.tris[slot as usize];
        let position = Vec3::from(w[0] * b0 + w[1] * b1 + w[2] * b2);
        let (frame, dpdu, dpdv, uv) = match self.flat.get(info.flat as usize) {
            // Flat triangles (build-time shading): no instance or mesh lookup.
            Some(f) => (
                f.frame,
                f.dpdu,
                f.dpdv,
                f.uv[0] * b0 + f.uv[1] * b1 + f.uv[2] * b2,
            ),
            None => self.interpolated_shading(info, b0, b1, b2),
        };
        let max_coord = w[0].abs().max(w[1].abs()).max(w[2].abs()).max_element();
        SurfaceHit {
            slot,
            material: info.material,
            eps: offset_scale(max_coord),
            ctx: HitContext {
                position: if position.is_finite() {
                    position
                } else {
                    o + d * t
                },
                geometric_normal: ng,
                frame,
                uv,
                dpdu,
                dpdv,
                wo: -d,
                t,
                instance: ii,
                primitive: prim,
            },
        }
    }
}
