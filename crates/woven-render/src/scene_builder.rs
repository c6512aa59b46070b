//! Building a scene: meshes, materials, instances, lights, environment and camera go into a
//! [`SceneBuilder`]; [`SceneBuilder::build`] validates everything, flattens the instances into
//! world space and builds the BVH. A [`Scene`] is valid once it exists.
//!
//! Instances are flattened (one BVH over all world-space triangles) rather than a two-level
//! TLAS/BLAS: simplest and correct; memory grows with instance count.

use std::fmt;

use glam::{Affine3A, Mat3, Vec3, Vec3A};

use crate::accel::Accel;
use crate::camera::Camera;
use crate::distribution::Distribution1D;
use crate::light::{AreaLight, EnvLight, Environment, Light, SceneLight};
use crate::material::Material;
use crate::mesh::Mesh;
use crate::scene::{
    FlatShading, InstanceData, InstanceId, MaterialId, MeshId, NOT_FLAT, Scene, SlotInfo,
};

/// An object-to-world placement.
pub type Transform = Affine3A;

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
            if tri_ref.len() + mesh.triangle_count() > Accel::MAX_TRIANGLES {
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
        let accel = Accel::build(&world_tris);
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

/// A scene could not be built ([`crate::SceneBuilder::build`]).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum SceneError {
    /// An instance refers to a mesh id that was not added.
    UnknownMesh {
        /// The instance.
        instance: usize,
        /// The mesh id.
        mesh: u32,
    },
    /// An instance refers to a material id that was not added.
    UnknownMaterial {
        /// The instance.
        instance: usize,
        /// The material id.
        material: u32,
    },
    /// An instance transform is not finite or not invertible.
    BadTransform {
        /// The instance.
        instance: usize,
    },
    /// A parameter is out of its valid range.
    BadParameter {
        /// Where: e.g. `light 3: intensity`, `material 2: roughness`.
        what: String,
        /// Why.
        reason: &'static str,
    },
    /// The texel array of a texture or environment map does not match its size.
    BadImage {
        /// Which image (`texture 1`, `environment`).
        what: String,
        /// Width × height.
        expected: usize,
        /// The texel count given.
        got: usize,
    },
    /// No camera was set.
    NoCamera,
    /// More triangles than the BVH addresses (2^29).
    TooLarge,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SceneError::UnknownMesh { instance, mesh } => {
                write!(f, "instance {instance} refers to unknown mesh {mesh}")
            }
            SceneError::UnknownMaterial { instance, material } => {
                write!(
                    f,
                    "instance {instance} refers to unknown material {material}"
                )
            }
            SceneError::BadTransform { instance } => {
                write!(
                    f,
                    "transform of instance {instance} is not finite or not invertible"
                )
            }
            SceneError::BadParameter { what, reason } => write!(f, "{what}: {reason}"),
            SceneError::BadImage {
                what,
                expected,
                got,
            } => write!(
                f,
                "{what}: expected {expected} texels (width × height), got {got}"
            ),
            SceneError::NoCamera => write!(f, "the scene has no camera"),
            SceneError::TooLarge => {
                write!(
                    f,
                    "the scene has more than {} triangles",
                    Accel::MAX_TRIANGLES
                )
            }
        }
    }
}

impl std::error::Error for SceneError {}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::LookAt;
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
