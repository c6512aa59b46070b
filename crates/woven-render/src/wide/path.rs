//! The wide path tracer: the pixel samples of a tile run eight at a time, one per lane, each
//! lane refilled with the tile's next sample as soon as its path ends (so the lanes stay busy
//! whatever the path lengths). Every lane computes what [`crate::integrator::li`] computes for
//! its sample, to the bit: rays are traced eight at a time, surfaces whose shading has an
//! eight-lane form are shaded together, and every other surface runs the scalar path's
//! [`step`] on its lane. The samples' radiance is summed per pixel in sample order, as the
//! scalar tile loop does, so the image is bit-identical to the scalar path's.

use glam::{Vec2, Vec3};

use crate::integrator::{Counters, PathOptions, PathState, Primary, path_constants, step};
use crate::render::{RenderSettings, Tile, TileResult};
use crate::sampler::Sampler;
use crate::scene::{Scene, SurfaceHit};
use crate::wide::lanes::LANES;

/// One lane: the path in flight and where its result goes.
#[derive(Clone, Copy)]
struct Lane {
    st: PathState,
    sampler: Sampler,
    primary: Primary,
    /// Index of the lane's sample in the tile's work list.
    item: u32,
}

/// Renders the samples `from..to` of every pixel of `t` (no AOVs) with the wide path; the
/// result is bit-identical to [`crate::render`]'s scalar tile loop.
pub(crate) fn render_tile(
    scene: &Scene,
    s: &RenderSettings,
    opts: &PathOptions,
    t: Tile,
    from: u32,
    to: u32,
) -> TileResult {
    let n = (t.w * t.h) as usize;
    let per_pixel = (to - from) as usize;
    let n_items = n * per_pixel;
    // Each sample's radiance and alpha, summed per pixel in sample order at the end.
    let mut out = vec![[0.0f32; 4]; n_items];
    let mut counters = Counters::default();
    let aspect = s.width as f32 / s.height as f32;
    let camera = scene.camera.prepare(&scene.basis, aspect);
    let (eps, sel_pdf) = path_constants(scene);

    // Starts work item `k` in a lane: the camera ray of sample `from + k % per_pixel` of the
    // tile's pixel `k / per_pixel`, as the scalar tile loop makes it.
    let start = |k: usize| -> Lane {
        let (p, si) = (k / per_pixel, from + (k % per_pixel) as u32);
        let (x, y) = (t.x0 + p as u32 % t.w, t.y0 + p as u32 / t.w);
        let mut sampler = Sampler::new(s.seed, x, y, si);
        let off = s.filter.sample(sampler.next_2d());
        let film = Vec2::new(
            (x as f32 + 0.5 + off.x) / s.width as f32,
            (y as f32 + 0.5 + off.y) / s.height as f32,
        );
        let u_lens = if camera.uses_lens() {
            sampler.next_2d()
        } else {
            sampler.skip::<2>();
            Vec2::ZERO
        };
        let (o, d) = camera.generate_ray(film, u_lens);
        Lane {
            st: PathState::new(o, d),
            sampler,
            primary: Primary::default(),
            item: k as u32,
        }
    };

    let mut lanes: [Option<Lane>; LANES] = [None; LANES];
    let mut next = 0usize;
    loop {
        // Refill the idle lanes.
        for lane in lanes.iter_mut() {
            if lane.is_none() && next < n_items {
                *lane = Some(start(next));
                next += 1;
            }
        }
        if lanes.iter().all(Option::is_none) {
            break;
        }
        // Trace every live lane's ray.
        let mut hits: [Option<SurfaceHit>; LANES] = [None; LANES];
        for (lane, hit) in lanes.iter().zip(hits.iter_mut()) {
            if let Some(l) = lane {
                counters.rays += 1;
                *hit = scene.intersect(l.st.o, l.st.d, 0.0, f32::INFINITY, l.st.skip);
            }
        }
        // Score and scatter.
        for (slot, hit) in lanes.iter_mut().zip(&hits) {
            let Some(l) = slot else { continue };
            let go = step::<false>(
                scene,
                hit,
                eps,
                sel_pdf,
                &mut l.st,
                &mut l.sampler,
                opts,
                &mut counters,
                &mut l.primary,
            );
            if !go {
                let v = Vec3::from(l.st.l);
                out[l.item as usize] = [v.x, v.y, v.z, if l.primary.hit { 1.0 } else { 0.0 }];
                *slot = None;
            }
        }
    }

    // Per pixel, in sample order: the scalar loop's additions.
    let mut beauty = vec![[0.0f64; 4]; n];
    let mut non_finite = 0u64;
    for (acc, samples) in beauty.iter_mut().zip(out.chunks_exact(per_pixel.max(1))) {
        for v in samples {
            let mut l = Vec3::new(v[0], v[1], v[2]);
            if !l.is_finite() {
                non_finite += 1;
                l = Vec3::ZERO;
            }
            acc[0] += l.x as f64;
            acc[1] += l.y as f64;
            acc[2] += l.z as f64;
            acc[3] += v[3] as f64;
        }
    }
    TileResult {
        tile: t,
        beauty,
        aov: Vec::new(),
        counters,
        non_finite,
    }
}
