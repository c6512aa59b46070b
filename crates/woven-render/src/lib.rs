//! # woven-render
//!
//! A physically based unidirectional path tracer on an `obvhs` BVH, with the woven fabric
//! material of `woven-core`. Works on data in memory; file formats live in `woven-cli`.
//!
//! Build a [`Scene`] with a [`SceneBuilder`] (meshes, [`Material`]s, instances, [`Light`]s, an
//! [`Environment`], a [`Camera`]), then call [`render()`] with [`RenderSettings`] and a
//! [`RenderControl`] (cancel flag, progress callback):
//!
//! ```
//! use woven_render::*;
//! use glam::{Affine3A, Vec3};
//! let mut b = SceneBuilder::new();
//! let sphere = b.add_mesh(Mesh::sphere(1.0, 32, 16).unwrap());
//! let white = b.add_material(Material::Diffuse { reflectance: Vec3::splat(0.8), texture: None });
//! b.add_instance(sphere, white, Affine3A::IDENTITY);
//! b.set_environment(Environment::Constant(Vec3::ONE));
//! b.set_camera(Camera::Perspective {
//!     look_at: LookAt { eye: Vec3::new(0.0, 0.0, 4.0), target: Vec3::ZERO, up: Vec3::Y },
//!     fov_y_degrees: 40.0,
//! });
//! let scene = b.build().unwrap();
//! let settings = RenderSettings { width: 16, height: 16, spp: 4, ..RenderSettings::default() };
//! let out = render(&scene, &settings, &RenderControl::default()).unwrap();
//! assert_eq!(out.film.beauty.len(), 256);
//! ```

#![deny(missing_docs)]
// `!(x > 0.0)` is deliberate throughout: it is also true for NaN, which must be rejected too.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub(crate) mod accel;
pub mod bsdf;
pub mod camera;
pub(crate) mod distribution;
pub mod explicit_yarn_cloth;
pub mod film;
pub mod hit;
pub(crate) mod integrator;
pub mod light;
pub mod material;
pub mod mesh;
pub mod render;
pub mod sampler;
pub mod scene;
pub mod scene_builder;
pub mod texture;

pub use bsdf::HitBsdf;
pub use camera::{Camera, LookAt};
pub use explicit_yarn_cloth::{ClothLayout, ExplicitYarnCloth, ExplicitYarnError};
pub use film::{Aov, AovImage, ExactSum, Film, Filter};
pub use hit::HitContext;
pub use light::{Environment, Light};
pub use material::{BsdfAtHit, ExplicitYarn, Material, Metal, SurfaceEvent};
pub use mesh::{Mesh, MeshError};
pub use render::{
    Crop, Progress, RenderControl, RenderError, RenderOutput, RenderSettings, RenderStats,
    Strategy, render,
};
pub use sampler::Sampler;
pub use scene::{InstanceId, MaterialId, MeshId, Scene};
pub use scene_builder::{Instance, SceneBuilder, SceneError, Transform};
pub use texture::{EnvMap, Texture, Wrap};
