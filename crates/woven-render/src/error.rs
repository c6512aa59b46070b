//! Typed errors of the renderer.

use std::fmt;

/// A mesh could not be built.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum MeshError {
    /// The mesh has no triangle.
    Empty,
    /// More vertices than a `u32` index can address.
    TooLarge,
    /// A vertex attribute is NaN or infinite.
    NonFinite {
        /// Which attribute (`position`, `normal`, `uv`).
        attribute: &'static str,
        /// The vertex index.
        index: usize,
    },
    /// An attribute array does not have one entry per position.
    LengthMismatch {
        /// Which array.
        attribute: &'static str,
        /// Its length.
        len: usize,
        /// The number of positions.
        expected: usize,
    },
    /// A triangle refers to a vertex that does not exist.
    IndexOutOfRange {
        /// The triangle.
        triangle: usize,
        /// The offending index.
        index: u32,
        /// The number of vertices.
        vertex_count: usize,
    },
    /// A size parameter of a built-in shape is not finite and positive.
    BadParameter {
        /// Which parameter.
        what: &'static str,
        /// Its value.
        value: f32,
    },
    /// A segment count of a built-in shape is out of range.
    BadSegments {
        /// Which parameter.
        what: &'static str,
        /// Its value.
        value: u32,
        /// Smallest accepted value.
        min: u32,
        /// Largest accepted value.
        max: u32,
    },
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MeshError::Empty => write!(f, "mesh has no triangles"),
            MeshError::TooLarge => write!(f, "mesh has more vertices than u32 indices can address"),
            MeshError::NonFinite { attribute, index } => {
                write!(f, "{attribute} of vertex {index} is not finite")
            }
            MeshError::LengthMismatch {
                attribute,
                len,
                expected,
            } => write!(
                f,
                "{attribute} has {len} entries, expected {expected} (one per position)"
            ),
            MeshError::IndexOutOfRange {
                triangle,
                index,
                vertex_count,
            } => write!(
                f,
                "triangle {triangle} uses vertex {index}, but the mesh has {vertex_count} vertices"
            ),
            MeshError::BadParameter { what, value } => {
                write!(f, "{what} = {value} must be finite and > 0")
            }
            MeshError::BadSegments {
                what,
                value,
                min,
                max,
            } => write!(f, "{what} = {value} must be in [{min}, {max}]"),
        }
    }
}

impl std::error::Error for MeshError {}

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
    /// A material refers to a texture id that was not added.
    UnknownTexture {
        /// The material.
        material: usize,
        /// The texture id.
        texture: u32,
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
    /// More triangles than 32-bit ids can address.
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
            SceneError::UnknownTexture { material, texture } => {
                write!(f, "material {material} refers to unknown texture {texture}")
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
            SceneError::TooLarge => write!(f, "the scene has more triangles than u32 ids address"),
        }
    }
}

impl std::error::Error for SceneError {}

/// A render could not start ([`crate::render()`]).
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum RenderError {
    /// Width, height or spp is zero, or the image is too large.
    BadSettings {
        /// Which setting.
        what: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// The local thread pool could not be created.
    ThreadPool(String),
}

impl fmt::Display for RenderError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RenderError::BadSettings { what, reason } => {
                write!(f, "render setting {what}: {reason}")
            }
            RenderError::ThreadPool(e) => write!(f, "could not create the thread pool: {e}"),
        }
    }
}

impl std::error::Error for RenderError {}
