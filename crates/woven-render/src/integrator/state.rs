//! What a path carries from vertex to vertex, what it reads at every vertex, the options it runs
//! with and its ray counters.

use glam::{Vec3, Vec3A};

use crate::scene::Scene;

/// Per-path options (copied from the render settings).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PathOptions {
    pub max_depth: u32,
    pub max_null_events: u32,
    pub rr_depth: u32,
    pub bsdf_only: bool,
}

/// What every vertex of a path reads: the scene, the options and two constants of the scene.
#[derive(Clone, Copy)]
pub(super) struct PathContext<'s> {
    pub scene: &'s Scene,
    pub opts: &'s PathOptions,
    /// The probability of choosing a given light for next-event estimation (uniform over the
    /// scene's lights; 0 without lights).
    pub light_pdf: f32,
}

impl<'s> PathContext<'s> {
    #[inline(always)]
    pub fn new(scene: &'s Scene, opts: &'s PathOptions) -> PathContext<'s> {
        let n_lights = scene.lights.len();
        PathContext {
            scene,
            opts,
            light_pdf: if n_lights > 0 {
                1.0 / n_lights as f32
            } else {
                0.0
            },
        }
    }
}

/// Ray counters of one thread / tile.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Counters {
    pub rays: u64,
    pub shadow_rays: u64,
}

const NO_SLOT: u32 = u32::MAX;

/// The path state carried from vertex to vertex.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PathState {
    /// Radiance gathered so far (`Vec3A`: one SIMD operation per product, the same
    /// per-channel arithmetic as `Vec3`).
    pub(crate) l: Vec3A,
    /// Path throughput.
    pub(crate) beta: Vec3A,
    /// Next ray origin and direction.
    pub(crate) o: Vec3,
    pub(crate) d: Vec3,
    /// Slot the next ray skips (the surface it leaves).
    pub(crate) skip: u32,
    /// Solid-angle pdf and delta flag of the last BSDF sample (MIS of emitters it hits).
    pub(crate) prev_pdf: f32,
    pub(crate) prev_delta: bool,
    /// Position of the last scattering vertex.
    pub(crate) prev_p: Vec3,
    /// Scattering vertices so far.
    pub(crate) bounces: u32,
    /// Null events so far.
    pub(crate) nulls: u32,
    /// Distance along the path from the camera (the depth AOV).
    pub(crate) travelled: f32,
}

impl PathState {
    /// The state of a path starting with the camera ray `(o, d)`.
    #[inline(always)]
    pub(crate) fn new(o: Vec3, d: Vec3) -> PathState {
        PathState {
            l: Vec3A::ZERO,
            beta: Vec3A::ONE,
            o,
            d,
            skip: NO_SLOT,
            prev_pdf: 0.0,
            prev_delta: true,
            prev_p: o,
            bounces: 0,
            nulls: 0,
            travelled: 0.0,
        }
    }
}
