//! Scene description and construction: meshes, materials, instances, lights, environment and
//! camera go into a [`SceneBuilder`]; [`SceneBuilder::build`] validates everything, flattens
//! the instances into world space and builds the BVH. A [`Scene`] is valid once it exists.
//!
//! Instances are flattened (one BVH over all world-space triangles) rather than a two-level
//! TLAS/BLAS: simplest and correct; memory grows with instance count.

use glam::{Affine3A, Mat3, Vec2, Vec3, Vec3A};
use woven_core::Frame;

use crate::accel::{Accel, BvhKind};
use crate::camera::{Camera, CameraBasis};
use crate::distribution::Distribution1D;
use crate::error::SceneError;
use crate::light::{AreaLight, EnvLight, Environment, Light, SceneLight};
use crate::material::{HitContext, Material};
use crate::mesh::Mesh;

/// An object-to-world placement.
pub type Transform = Affine3A;

/// Index of a mesh in the builder.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MeshId(pub u32);

/// Index of a material in the builder.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MaterialId(pub u32);

/// Index of an instance in the builder (also [`HitContext::instance`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct InstanceId(pub u32);

/// One placement of a mesh with a material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Instance {
    /// The mesh.
    pub mesh: MeshId,
    /// The material.
    pub material: MaterialId,
    /// Object → world.
    pub transform: Transform,
}

/// Collects a scene; see the module docs.
#[derive(Clone, Debug, Default)]
pub struct SceneBuilder {
    meshes: Vec<Mesh>,
    materials: Vec<Material>,
    instances: Vec<Instance>,
    lights: Vec<Light>,
    environment: Option<Environment>,
    camera: Option<Camera>,
    bvh: BvhKind,
}

impl SceneBuilder {
    /// An empty builder.
    pub fn new() -> SceneBuilder {
        SceneBuilder::default()
    }

    /// Adds a mesh (object space).
    pub fn add_mesh(&mut self, mesh: Mesh) -> MeshId {
        self.meshes.push(mesh);
        MeshId(self.meshes.len() as u32 - 1)
    }

    /// Adds a material.
    pub fn add_material(&mut self, material: Material) -> MaterialId {
        self.materials.push(material);
        MaterialId(self.materials.len() as u32 - 1)
    }

    /// Places `mesh` with `material` by `transform`. An instance with an
    /// [`Material::Emission`] material is an area light.
    pub fn add_instance(
        &mut self,
        mesh: MeshId,
        material: MaterialId,
        transform: Transform,
    ) -> InstanceId {
        self.instances.push(Instance {
            mesh,
            material,
            transform,
        });
        InstanceId(self.instances.len() as u32 - 1)
    }

    /// Adds a point, spot or directional light.
    pub fn add_light(&mut self, light: Light) -> &mut Self {
        self.lights.push(light);
        self
    }

    /// Sets the environment (default: none, black).
    pub fn set_environment(&mut self, env: Environment) -> &mut Self {
        self.environment = Some(env);
        self
    }

    /// Sets the camera (required).
    pub fn set_camera(&mut self, camera: Camera) -> &mut Self {
        self.camera = Some(camera);
        self
    }

    /// Chooses the BVH layout (default [`BvhKind::Bvh8`]: 8-wide on AVX2 CPUs, else 4-wide).
    pub fn set_bvh(&mut self, kind: BvhKind) -> &mut Self {
        self.bvh = kind;
        self
    }

    /// Validates, flattens instances and builds the BVH.
    pub fn build(self) -> Result<Scene, SceneError> {
        let camera = self.camera.ok_or(SceneError::NoCamera)?;
        camera
            .validate()
            .map_err(|reason| SceneError::BadParameter {
                what: "camera".into(),
                reason,
            })?;
        let basis = camera.look_at().basis().ok_or(SceneError::NoCamera)?;
        for (i, m) in self.materials.iter().enumerate() {
            m.validate().map_err(|reason| SceneError::BadParameter {
                what: format!("material {i}"),
                reason,
            })?;
        }
        for (i, l) in self.lights.iter().enumerate() {
            l.validate().map_err(|reason| SceneError::BadParameter {
                what: format!("light {i}"),
                reason,
            })?;
        }
        if let Some(env) = &self.environment {
            match env {
                Environment::Constant(c) => {
                    if !(c.is_finite() && c.min_element() >= 0.0) {
                        return Err(SceneError::BadParameter {
                            what: "environment".into(),
                            reason: "radiance must be finite and >= 0",
                        });
                    }
                }
                Environment::Map {
                    map,
                    scale,
                    rotation,
                } => {
                    if !map.is_valid() {
                        return Err(SceneError::BadImage {
                            what: "environment".into(),
                            expected: map.width as usize * map.height as usize,
                            got: map.texels.len(),
                        });
                    }
                    if map
                        .texels
                        .iter()
                        .any(|t| !(t.is_finite() && t.min_element() >= 0.0))
                    {
                        return Err(SceneError::BadParameter {
                            what: "environment".into(),
                            reason: "texels must be finite and >= 0",
                        });
                    }
                    if !(scale.is_finite() && *scale >= 0.0) {
                        return Err(SceneError::BadParameter {
                            what: "environment".into(),
                            reason: "scale must be finite and >= 0",
                        });
                    }
                    let rtr = *rotation * rotation.transpose();
                    if !rotation.is_finite() || !rtr.abs_diff_eq(Mat3::IDENTITY, 1e-3) {
                        return Err(SceneError::BadParameter {
                            what: "environment".into(),
                            reason: "rotation must be a rotation matrix",
                        });
                    }
                }
            }
        }

        let mut instances = Vec::with_capacity(self.instances.len());
        let mut tri_ref: Vec<(u32, u32)> = Vec::new();
        let mut world_tris: Vec<[Vec3A; 3]> = Vec::new();
        let mut lights: Vec<SceneLight> = self.lights.iter().map(SceneLight::from_light).collect();
        let mut any_transmit = false;
        for (i, inst) in self.instances.iter().enumerate() {
            let mesh = self
                .meshes
                .get(inst.mesh.0 as usize)
                .ok_or(SceneError::UnknownMesh {
                    instance: i,
                    mesh: inst.mesh.0,
                })?;
            let material = self.materials.get(inst.material.0 as usize).ok_or(
                SceneError::UnknownMaterial {
                    instance: i,
                    material: inst.material.0,
                },
            )?;
            let m3 = Mat3::from(inst.transform.matrix3);
            let det = m3.determinant();
            if !inst.transform.is_finite() || !(det.abs() > 1e-20) || !det.is_finite() {
                return Err(SceneError::BadTransform { instance: i });
            }
            let normal_matrix = m3.inverse().transpose();
            if tri_ref.len() + mesh.triangle_count() > u32::MAX as usize - 1 {
                return Err(SceneError::TooLarge);
            }
            any_transmit |= material.may_transmit_shadow();
            let mut light_tris = Vec::new();
            for (t, idx) in mesh.indices.iter().enumerate() {
                let p = idx.map(|k| inst.transform.transform_point3(mesh.positions[k as usize]));
                world_tris.push(p.map(Vec3A::from));
                tri_ref.push((i as u32, t as u32));
                if material.is_emissive() {
                    // Light triangles keep the object-space winding (front = emitting side).
                    light_tris.push(if det < 0.0 { [p[0], p[2], p[1]] } else { p });
                }
            }
            let mut light = None;
            if let Material::Emission {
                radiance,
                two_sided,
            } = material
                && material.is_emissive()
            {
                let areas: Vec<f32> = light_tris
                    .iter()
                    .map(|p| 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length())
                    .collect();
                let area: f32 = areas.iter().map(|&a| a as f64).sum::<f64>() as f32;
                if area > 0.0 {
                    light = Some(lights.len() as u32);
                    lights.push(SceneLight::Area(AreaLight {
                        radiance: *radiance,
                        two_sided: *two_sided,
                        tris: light_tris,
                        select: Distribution1D::new(&areas),
                        area,
                    }));
                }
            }
            instances.push(InstanceData {
                mesh: inst.mesh.0,
                material: inst.material.0,
                to_world: inst.transform,
                normal_matrix,
                flip: det < 0.0,
                light,
                planar: is_planar(&self.meshes[inst.mesh.0 as usize]),
                identity: inst.transform == Affine3A::IDENTITY,
            });
        }
        let mut env_light = None;
        if let Some(env) = &self.environment {
            env_light = Some(lights.len() as u32);
            lights.push(SceneLight::Environment(EnvLight::new(env)));
        }
        let distant_cones = lights
            .iter()
            .enumerate()
            .filter(|(_, l)| matches!(l, SceneLight::Directional { delta: false, .. }))
            .map(|(i, _)| i as u32)
            .collect();
        let accel = Accel::build(&world_tris, self.bvh);
        let mut flat = Vec::new();
        let slots = accel
            .slot_to_tri
            .iter()
            .zip(&accel.tris)
            .map(|(&gid, w)| {
                let (ii, prim) = tri_ref[gid as usize];
                let inst = &instances[ii as usize];
                let mesh = &self.meshes[inst.mesh as usize];
                let (p0, p1, p2) = (Vec3::from(w[0]), Vec3::from(w[1]), Vec3::from(w[2]));
                // The front face is the mesh's winding side in object space: a mirroring
                // transform (negative determinant) reverses the world-space winding.
                let ng = (p1 - p0).cross(p2 - p0).normalize_or(Vec3::Z);
                let ng = if inst.flip { -ng } else { ng };
                let idx = mesh.indices[prim as usize];
                let flat_index = match FlatShading::of_triangle(mesh, inst, prim, idx, ng) {
                    Some(f) if flat.len() < u32::MAX as usize => {
                        flat.push(f);
                        flat.len() as u32 - 1
                    }
                    _ => NOT_FLAT,
                };
                SlotInfo {
                    ng,
                    instance: ii,
                    prim,
                    material: inst.material,
                    idx,
                    flat: flat_index,
                }
            })
            .collect();
        // Scene bounds for ray offsets.
        let extent = world_tris
            .iter()
            .flat_map(|t| t.iter())
            .fold(0.0f32, |m, p| m.max(p.abs().max_element()));
        Ok(Scene {
            meshes: self.meshes,
            materials: self.materials,
            instances,
            tri_ref,
            accel,
            slots,
            flat,
            lights,
            env_light,
            distant_cones,
            camera,
            basis,
            shadow_walk: any_transmit,
            extent,
        })
    }
}

/// Whether all vertices lie in one plane and all shading normals (if any) are that plane's.
fn is_planar(mesh: &Mesh) -> bool {
    let Some(&[a, b, c]) = mesh
        .indices
        .first()
        .map(|t| t.map(|i| mesh.positions[i as usize]))
        .as_ref()
    else {
        return true;
    };
    let n = (b - a).cross(c - a).normalize_or_zero();
    if n == Vec3::ZERO {
        return false;
    }
    let scale = mesh
        .positions
        .iter()
        .fold(0.0f32, |m, p| m.max((*p - a).abs().max_element()))
        .max(1e-30);
    let flat = mesh
        .positions
        .iter()
        .all(|p| (*p - a).dot(n).abs() <= 1e-5 * scale);
    let normals = mesh
        .normals
        .as_ref()
        .is_none_or(|ns| ns.iter().all(|v| v.dot(n).abs() >= 1.0 - 1e-5));
    flat && normals
}

#[derive(Clone, Debug)]
pub(crate) struct InstanceData {
    pub mesh: u32,
    pub material: u32,
    pub to_world: Affine3A,
    pub normal_matrix: Mat3,
    pub flip: bool,
    pub light: Option<u32>,
    /// The mesh is planar (one plane, one shading normal): the woven shadow test's flat
    /// approximation is exact there; curved meshes trace its second lookup (model.md §8).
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
    fn of_triangle(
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
    pub(crate) extent: f32,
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

/// A closest hit: its BVH slot and the reconstructed context.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SurfaceHit {
    pub slot: u32,
    pub ctx: HitContext,
    pub material: u32,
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

    /// Ray offset scale: absolute epsilon for spawning rays off surfaces.
    #[inline]
    pub(crate) fn eps(&self) -> f32 {
        1e-5 * (1.0 + self.extent)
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
        SurfaceHit {
            slot,
            material: info.material,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::LookAt;
    use crate::material::Material;
    use glam::Quat;

    /// A box (flat faces), a mirrored, rotated, scaled rectangle and a sphere (curved: never
    /// flat), looked at from a few directions.
    fn scene() -> Scene {
        let mut b = SceneBuilder::new();
        let m = b.add_material(Material::Diffuse {
            reflectance: Vec3::splat(0.5),
            texture: None,
        });
        let cube = b.add_mesh(Mesh::cuboid(Vec3::new(1.0, 0.6, 0.4)).unwrap());
        let quad = b.add_mesh(Mesh::rectangle(2.0, 1.5, 3, 2).unwrap());
        let ball = b.add_mesh(Mesh::sphere(0.5, 24, 12).unwrap());
        b.add_instance(
            cube,
            m,
            Affine3A::from_rotation_translation(
                Quat::from_rotation_z(0.4),
                Vec3::new(0.0, 0.0, 0.5),
            ),
        );
        b.add_instance(
            quad,
            m,
            Affine3A::from_scale_rotation_translation(
                Vec3::new(-1.5, 0.7, 1.0),
                Quat::from_rotation_x(0.3),
                Vec3::new(0.2, -0.1, -0.4),
            ),
        );
        b.add_instance(
            ball,
            m,
            Affine3A::from_translation(Vec3::new(1.2, 0.8, 0.3)),
        );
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

    /// The build-time constant shading of flat triangles equals the per-hit interpolation
    /// (the general path, forced by removing the table) to rounding, on every hit of a grid
    /// of rays from several sides; and the table covers exactly the flat meshes.
    #[test]
    fn flat_shading_matches_per_hit_interpolation() {
        let with = scene();
        let mut without = scene();
        without.flat.clear();
        // The cube's and the quad's triangles are flat, the sphere's are not.
        let n_flat = with.slots.iter().filter(|s| s.flat != NOT_FLAT).count();
        let curved = with.slots.iter().filter(|s| s.instance == 2).count();
        assert_eq!(n_flat, with.slots.len() - curved);
        assert!(
            with.slots
                .iter()
                .all(|s| (s.flat == NOT_FLAT) == (s.instance == 2))
        );
        let mut hits = [0usize; 3];
        let close = |a: Vec3, b: Vec3| (a - b).abs().max_element() <= 2e-6 * (1.0 + b.length());
        for eye in [
            Vec3::new(0.0, -4.0, 2.0),
            Vec3::new(3.0, 2.0, -2.5),
            Vec3::new(-2.0, 3.0, 3.0),
        ] {
            for i in 0..40 {
                for j in 0..40 {
                    let target = Vec3::new(
                        -1.5 + 3.0 * i as f32 / 39.0,
                        0.0,
                        -1.0 + 2.0 * j as f32 / 39.0,
                    );
                    let d = (target - eye).normalize();
                    let (Some(a), Some(b)) = (
                        with.intersect(eye, d, 0.0, f32::INFINITY, u32::MAX),
                        without.intersect(eye, d, 0.0, f32::INFINITY, u32::MAX),
                    ) else {
                        continue;
                    };
                    assert_eq!(a.slot, b.slot);
                    hits[a.ctx.instance as usize] += 1;
                    let (fa, fb) = (&a.ctx.frame, &b.ctx.frame);
                    assert!(close(fa.t, fb.t) && close(fa.b, fb.b) && close(fa.n, fb.n));
                    assert!(close(a.ctx.dpdu, b.ctx.dpdu) && close(a.ctx.dpdv, b.ctx.dpdv));
                    assert_eq!(a.ctx.position, b.ctx.position);
                    assert_eq!(a.ctx.uv, b.ctx.uv);
                }
            }
        }
        assert!(hits.iter().all(|&h| h > 20), "{hits:?}");
    }
}
