//! The names a renderer needs for the woven material, in one `use woven_core::prelude::*;`.

pub use crate::bsdf::{Bsdf, BsdfSample};
pub use crate::error::ParamError;
pub use crate::weave::hit::MeshPoint;
pub use crate::weave::pattern::{PatternError, WeavePattern};
pub use crate::woven::material::WovenMaterial;
pub use crate::woven::params::WovenParams;
pub use crate::woven::preset::Preset;
pub use crate::woven::yarn_point::{Resolved, YarnPoint};
