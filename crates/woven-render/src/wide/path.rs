//! The wide path tracer: the pixel samples of a tile run eight at a time, one per lane, each
//! lane refilled with the tile's next sample as soon as its path ends (so the lanes stay busy
//! whatever the path lengths). Every lane computes what [`crate::integrator::li`] computes for
//! its sample, to the bit: rays are traced eight at a time, diffuse surfaces are shaded eight
//! at a time, and every other event (escapes, other materials, emitters, null surfaces) runs
//! the scalar path's [`step`] on its lane. The samples' radiance is summed per pixel in sample
//! order, as the scalar tile loop does, so the image is bit-identical to the scalar path's.
//!
//! Two choices keep the lanes full where scenes would split them:
//! - Diffuse lanes and the lanes of one rough conductor share one eight-lane vertex
//!   ([`Mixed8`]: both BSDFs run on every lane, each lane keeps its own), so a scene of a
//!   diffuse floor and a metal sphere runs one light sampling, one shadow packet and one
//!   roulette per round instead of two half-empty ones.
//! - On the 8-wide BVH, camera rays are made and traced eight at a time ([`CameraBatch`]:
//!   consecutive samples of one or two pixels, a coherent packet) and idle lanes take them with
//!   their hits; a camera ray traced with the other lanes' bounce rays would make the packet
//!   incoherent, and it would run as eight single-ray queries.

use glam::{Vec2, Vec3};

use crate::accel::{HitPacket8, RayPacket8};
use crate::bsdf::ConductorBsdf;
use crate::camera::RayGenerator;
use crate::film::Aov;
use crate::integrator::{
    Counters, PathOptions, PathState, Primary, add_escaped, path_constants, sample_light, step,
    transmittance,
};
use crate::material::{Material, diffuse_albedo};
use crate::render::{RenderSettings, Tile, TileResult, aov_value};
use crate::sampler::Sampler;
use crate::scene::Scene;
use crate::wide::camera8::{Pinhole8, filter_sample8};
use crate::wide::conductor8::Conductor8;
use crate::wide::hit8::{Hit8, reconstruct8_into};
use crate::wide::lambert8;
use crate::wide::lanes::{F8, LANES, M8, V3x8};
use crate::wide::light8::{Escape8, Lights8};
use crate::wide::ray8::offset8;
use crate::wide::sampler8::Sampler8;
use crate::wide::sampling8::power_heuristic8;

/// The eight paths in flight, in structure-of-arrays form (the fields of
/// [`PathState`], lane by lane), with their random streams and work items.
struct Lanes {
    o: V3x8,
    d: V3x8,
    beta: V3x8,
    l: V3x8,
    prev_p: V3x8,
    prev_pdf: F8,
    travelled: F8,
    skip: [u32; LANES],
    bounces: [u32; LANES],
    nulls: [u32; LANES],
    /// Bit `i`: lane `i`'s last BSDF sample was a delta one.
    prev_delta: u8,
    /// Bit `i`: lane `i`'s camera ray reached a surface (the alpha channel), without AOVs.
    primary_hit: u8,
    /// With AOVs: each lane's primary-hit record (the scalar path's, filled the same way).
    primary: [Primary; LANES],
    /// Bit `i`: lane `i` holds a path.
    alive: u8,
    /// Bit `i`: lane `i`'s path ended this round; [`Out::finish`] stores it at the round's end.
    done: u8,
    sampler: Sampler8,
    /// Index of each lane's sample in the tile's work list.
    item: [u32; LANES],
}

impl Lanes {
    /// No path in any lane.
    fn new() -> Lanes {
        Lanes {
            o: V3x8::ZERO,
            d: V3x8::ZERO,
            beta: V3x8::ZERO,
            l: V3x8::ZERO,
            prev_p: V3x8::ZERO,
            prev_pdf: F8::ZERO,
            travelled: F8::ZERO,
            skip: [0; LANES],
            bounces: [0; LANES],
            nulls: [0; LANES],
            prev_delta: 0,
            primary_hit: 0,
            primary: [Primary::default(); LANES],
            alive: 0,
            done: 0,
            sampler: Sampler8::default(),
            item: [0; LANES],
        }
    }

    /// Lane `i`'s path as the scalar path's state.
    #[inline(always)]
    fn get(&self, i: usize) -> PathState {
        PathState {
            l: self.l.get_a(i),
            beta: self.beta.get_a(i),
            o: self.o.get(i),
            d: self.d.get(i),
            skip: self.skip[i],
            prev_pdf: self.prev_pdf.0[i],
            prev_delta: self.prev_delta >> i & 1 != 0,
            prev_p: self.prev_p.get(i),
            bounces: self.bounces[i],
            nulls: self.nulls[i],
            travelled: self.travelled.0[i],
        }
    }

    /// Stores the scalar state `st` in lane `i`.
    #[inline(always)]
    fn put(&mut self, i: usize, st: &PathState) {
        self.l.set(i, Vec3::from(st.l));
        self.beta.set(i, Vec3::from(st.beta));
        self.o.set(i, st.o);
        self.d.set(i, st.d);
        self.skip[i] = st.skip;
        self.prev_pdf.0[i] = st.prev_pdf;
        set_bit(&mut self.prev_delta, i, st.prev_delta);
        self.prev_p.set(i, st.prev_p);
        self.bounces[i] = st.bounces;
        self.nulls[i] = st.nulls;
        self.travelled.0[i] = st.travelled;
    }

    /// Ends the paths of the lanes in `bits` (stored at the round's end).
    #[inline(always)]
    fn end(&mut self, bits: u8) {
        self.alive &= !bits;
        self.done |= bits;
    }
}

#[inline(always)]
fn set_bit(bits: &mut u8, i: usize, on: bool) {
    *bits = (*bits & !(1 << i)) | (u8::from(on) << i);
}

/// Where finished samples go until their block is summed: radiance and alpha, and the AOV
/// channels, per work item of the block.
struct Out<'a> {
    rgba: Vec<[f32; 4]>,
    aov: Vec<f32>,
    aovs: &'a [Aov],
    /// AOV channels per sample.
    ch: usize,
}

impl Out<'_> {
    /// Stores lane `i`'s ended path: its radiance, alpha and (with `AOV`) AOV values go to
    /// its work item.
    #[inline(always)]
    fn finish<const AOV: bool>(&mut self, lanes: &Lanes, i: usize) {
        let v = lanes.l.get(i);
        let hit = if AOV {
            lanes.primary[i].hit
        } else {
            lanes.primary_hit >> i & 1 != 0
        };
        let k = lanes.item[i] as usize;
        self.rgba[k] = [v.x, v.y, v.z, if hit { 1.0 } else { 0.0 }];
        if AOV {
            let mut c = k * self.ch;
            for a in self.aovs {
                let v = aov_value(*a, &lanes.primary[i]);
                for &vv in v.iter().take(a.channels()) {
                    self.aov[c] = vv;
                    c += 1;
                }
            }
        }
    }
}

/// The next (up to) eight work items of a tile, ready to start: their random streams past the
/// camera's numbers, their camera rays and, where packets pay ([`crate::accel::Accel::packets_pay`]),
/// those rays' closest hits, traced as one packet (the items are consecutive samples of one
/// or two pixels, so their rays stay together through the hierarchy). Lanes take them in order.
struct CameraBatch {
    sampler: Sampler8,
    item: [u32; LANES],
    o: V3x8,
    d: V3x8,
    hit: HitPacket8,
    /// Items prepared.
    len: usize,
    /// Items handed out.
    pos: usize,
}

impl CameraBatch {
    fn new() -> CameraBatch {
        CameraBatch {
            sampler: Sampler8::default(),
            item: [0; LANES],
            o: V3x8::ZERO,
            d: V3x8::ZERO,
            hit: HitPacket8::NONE,
            len: 0,
            pos: 0,
        }
    }

    /// Prepares the next (at most eight) work items of `items` and traces their camera rays.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn prepare(
        &mut self,
        scene: &Scene,
        s: &RenderSettings,
        camera_rays: &CameraRays<'_>,
        t: Tile,
        from: u32,
        items: &mut Items,
        counters: &mut Counters,
    ) {
        let (mut fx, mut fy) = (F8::ZERO, F8::ZERO);
        let mut k = 0;
        while k < LANES {
            let Some((sampler, x, y, item)) = items.pop(s, t, from) else {
                break;
            };
            self.sampler.set_lane(k, sampler);
            (fx.0[k], fy.0[k], self.item[k]) = (x, y, item);
            k += 1;
        }
        let bits = ((1u32 << k) - 1) as u8;
        (self.o, self.d) = camera_rays.rays(s, M8::from_bits(bits), fx, fy, &mut self.sampler);
        let rays = RayPacket8 {
            o: [self.o.x.0, self.o.y.0, self.o.z.0],
            d: [self.d.x.0, self.d.y.0, self.d.z.0],
            tmin: [0.0; LANES],
            tmax: [f32::INFINITY; LANES],
            skip: [u32::MAX; LANES],
        };
        counters.rays += k as u64;
        self.hit = scene.accel.closest8(&rays, bits);
        (self.len, self.pos) = (k, 0);
    }
}

/// The work items of a tile block in order: sample `from + k % per_pixel` of the tile's pixel
/// `k / per_pixel`, for `k` from `first`.
struct Items {
    /// The next item.
    next: usize,
    /// The block's first item.
    first: usize,
    /// One past the block's last item.
    end: usize,
    /// The next item's pixel (in the tile) and sample (from `from`).
    cursor: (u32, u32),
    per_pixel: u32,
    /// The cursor pixel's image coordinates and [`Sampler::pixel_hash`] (set at its sample 0,
    /// where every pixel's items start).
    xy: (u32, u32),
    hash: u64,
}

impl Items {
    /// The items from `first` (sample 0 of the tile's pixel `first / per_pixel`) to `end`.
    fn new(first: usize, end: usize, per_pixel: usize) -> Items {
        Items {
            next: first,
            first,
            end,
            cursor: ((first / per_pixel.max(1)) as u32, 0),
            per_pixel: per_pixel as u32,
            xy: (0, 0),
            hash: 0,
        }
    }

    /// The next item's random stream, pixel coordinates and index in the block (`None` when
    /// the block is done).
    #[inline(always)]
    fn pop(&mut self, s: &RenderSettings, t: Tile, from: u32) -> Option<(Sampler, f32, f32, u32)> {
        if self.next >= self.end {
            return None;
        }
        let c = self.cursor;
        if c.1 == 0 {
            // A new pixel: its coordinates and hash, once for all its samples.
            let (x, y) = (t.x0 + c.0 % t.w, t.y0 + c.0 / t.w);
            (self.xy, self.hash) = ((x, y), Sampler::pixel_hash(s.seed, x, y));
        }
        let (x, y) = self.xy;
        let item = (self.next - self.first) as u32;
        self.next += 1;
        self.cursor = if c.1 + 1 == self.per_pixel {
            (c.0 + 1, 0)
        } else {
            (c.0, c.1 + 1)
        };
        Some((
            Sampler::of_pixel(self.hash, from + c.1),
            x as f32,
            y as f32,
            item,
        ))
    }
}

/// The camera rays of fresh samples, eight at a time for the pinhole camera.
struct CameraRays<'a> {
    camera: &'a RayGenerator,
    pinhole: Option<Pinhole8>,
}

impl CameraRays<'_> {
    /// The camera rays of the lanes in `m` (pixel `(fx, fy)`), their numbers drawn from the
    /// lanes' streams as the scalar tile loop draws them (the filter offset, then the lens).
    #[inline(always)]
    fn rays(
        &self,
        s: &RenderSettings,
        m: M8,
        fx: F8,
        fy: F8,
        sampler: &mut Sampler8,
    ) -> (V3x8, V3x8) {
        let off = filter_sample8(&s.filter, sampler.next_2d_where(m));
        let film = (
            (fx + 0.5 + off.0) / s.width as f32,
            (fy + 0.5 + off.1) / s.height as f32,
        );
        match &self.pinhole {
            // The pinhole reads no lens sample: skip its two numbers.
            Some(cam) => {
                sampler.skip_where::<2>(m);
                cam.generate_ray8(film)
            }
            None => {
                let (mut o, mut d) = (V3x8::ZERO, V3x8::ZERO);
                let mut f = m.bits();
                while f != 0 {
                    let i = f.trailing_zeros() as usize;
                    f &= f - 1;
                    let mut sm = sampler.lane(i);
                    let u_lens = if self.camera.uses_lens() {
                        sm.next_2d()
                    } else {
                        sm.skip::<2>();
                        Vec2::ZERO
                    };
                    sampler.set_lane(i, sm);
                    let (oi, di) = self
                        .camera
                        .generate_ray(Vec2::new(film.0.0[i], film.1.0[i]), u_lens);
                    o.set(i, oi);
                    d.set(i, di);
                }
                (o, d)
            }
        }
    }
}

/// Most samples a tile keeps before summing them into its pixels (the buffer is 16 bytes
/// per sample).
const BLOCK_ITEMS: usize = 4096;

/// Renders the samples `from..to` of every pixel of `t` with the wide path (`AOV`: whether
/// any AOV is recorded); the result is bit-identical to the scalar tile loop ([`crate::render::render_tile`]).
pub(crate) fn render_tile<const AOV: bool>(
    scene: &Scene,
    s: &RenderSettings,
    opts: &PathOptions,
    t: Tile,
    from: u32,
    to: u32,
) -> TileResult {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2.
        return unsafe { render_tile_avx2::<AOV>(scene, s, opts, t, from, to) };
    }
    render_tile_impl::<AOV>(scene, s, opts, t, from, to)
}

/// [`render_tile_impl`] compiled for AVX2 (the lane loops become 256-bit instructions).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn render_tile_avx2<const AOV: bool>(
    scene: &Scene,
    s: &RenderSettings,
    opts: &PathOptions,
    t: Tile,
    from: u32,
    to: u32,
) -> TileResult {
    render_tile_impl::<AOV>(scene, s, opts, t, from, to)
}

#[inline(always)]
fn render_tile_impl<const AOV: bool>(
    scene: &Scene,
    s: &RenderSettings,
    opts: &PathOptions,
    t: Tile,
    from: u32,
    to: u32,
) -> TileResult {
    let n = (t.w * t.h) as usize;
    let per_pixel = (to - from) as usize;
    // The tile's pixels in blocks of at most `BLOCK_ITEMS` samples (whole pixels): each
    // sample's radiance and alpha is kept until its block is done, then summed per pixel in
    // sample order.
    let block_px = (BLOCK_ITEMS / per_pixel.max(1)).clamp(1, n.max(1));
    let aov_ch: usize = s.aovs.iter().map(|a| a.channels()).sum();
    let mut out = Out {
        rgba: vec![[0.0f32; 4]; block_px * per_pixel],
        aov: vec![
            0.0f32;
            if AOV {
                block_px * per_pixel * aov_ch
            } else {
                0
            }
        ],
        aovs: &s.aovs,
        ch: aov_ch,
    };
    let mut beauty = vec![[0.0f64; 4]; n];
    let mut aov = vec![0.0f64; if AOV { n * aov_ch } else { 0 }];
    let mut non_finite = 0u64;
    let mut counters = Counters::default();
    let aspect = s.width as f32 / s.height as f32;
    let camera = scene.camera.prepare(&scene.basis, aspect);
    let (eps, sel_pdf) = path_constants(scene);

    let mut lanes = Lanes::new();
    // Camera rays traced eight at a time where packets pay, else with the other lanes' rays.
    let batched = scene.accel.packets_pay();
    let mut cam = CameraBatch::new();
    // The batch's hits of the fresh lanes, lane by lane.
    let mut pre = HitPacket8::NONE;
    // Reused from iteration to iteration: only the lanes in its mask are read.
    let mut at = Surfaces::default();
    let camera_rays = CameraRays {
        camera: &camera,
        pinhole: Pinhole8::new(&scene.camera, &scene.basis, aspect),
    };
    // The scene's lights when all have eight-lane forms.
    let light8 = Lights8::new(&scene.lights);
    // The escape terms in eight-lane form, where the scene's environment allows.
    let escape8 = Escape8::new(scene, opts);
    for p0 in (0..n).step_by(block_px) {
        let p1 = (p0 + block_px).min(n);
        let (first, n_items) = (p0 * per_pixel, p1 * per_pixel);
        let mut items = Items::new(first, n_items, per_pixel);
        loop {
            // Refill the idle lanes with the tile's next work items.
            let mut idle = !lanes.alive;
            let mut fresh = 0u8;
            // Fresh lanes whose camera ray the batch traced.
            let mut traced = 0u8;
            let (mut o, mut d) = (V3x8::ZERO, V3x8::ZERO);
            if batched {
                // From the camera batch: rays made and traced eight at a time.
                while idle != 0 {
                    if cam.pos == cam.len {
                        if items.next >= items.end {
                            break;
                        }
                        cam.prepare(scene, s, &camera_rays, t, from, &mut items, &mut counters);
                    }
                    let i = idle.trailing_zeros() as usize;
                    idle &= idle - 1;
                    let j = cam.pos;
                    cam.pos += 1;
                    lanes.sampler.set_lane(i, cam.sampler.lane(j));
                    lanes.item[i] = cam.item[j];
                    o.set(i, cam.o.get(j));
                    d.set(i, cam.d.get(j));
                    pre.slot[i] = cam.hit.slot[j];
                    pre.t[i] = cam.hit.t[j];
                    pre.b1[i] = cam.hit.b1[j];
                    pre.b2[i] = cam.hit.b2[j];
                    fresh |= 1 << i;
                }
                traced = fresh;
            } else {
                // In place: the rays are traced with the other lanes'.
                let (mut fx, mut fy) = (F8::ZERO, F8::ZERO);
                while idle != 0 {
                    let Some((sampler, x, y, item)) = items.pop(s, t, from) else {
                        break;
                    };
                    let i = idle.trailing_zeros() as usize;
                    idle &= idle - 1;
                    lanes.sampler.set_lane(i, sampler);
                    (fx.0[i], fy.0[i], lanes.item[i]) = (x, y, item);
                    fresh |= 1 << i;
                }
                if fresh != 0 {
                    (o, d) = camera_rays.rays(s, M8::from_bits(fresh), fx, fy, &mut lanes.sampler);
                }
            }
            if fresh != 0 {
                let m = M8::from_bits(fresh);
                // `PathState::new(o, d)` in the fresh lanes.
                lanes.o = m.select3(o, lanes.o);
                lanes.d = m.select3(d, lanes.d);
                lanes.prev_p = m.select3(o, lanes.prev_p);
                lanes.l = m.select3(V3x8::ZERO, lanes.l);
                lanes.beta = m.select3(V3x8::ONE, lanes.beta);
                lanes.prev_pdf = m.select(F8::ZERO, lanes.prev_pdf);
                lanes.travelled = m.select(F8::ZERO, lanes.travelled);
                let mut f = fresh;
                while f != 0 {
                    let i = f.trailing_zeros() as usize;
                    f &= f - 1;
                    (lanes.skip[i], lanes.bounces[i], lanes.nulls[i]) = (u32::MAX, 0, 0);
                }
                lanes.prev_delta |= fresh;
                lanes.primary_hit &= !fresh;
                if AOV {
                    let mut f = fresh;
                    while f != 0 {
                        let i = f.trailing_zeros() as usize;
                        f &= f - 1;
                        lanes.primary[i] = Primary::default();
                    }
                }
                lanes.alive |= fresh;
            }
            if lanes.alive == 0 {
                break;
            }
            // Trace every live lane's ray.
            let rays = RayPacket8 {
                o: [lanes.o.x.0, lanes.o.y.0, lanes.o.z.0],
                d: [lanes.d.x.0, lanes.d.y.0, lanes.d.z.0],
                tmin: [0.0; LANES],
                tmax: [f32::INFINITY; LANES],
                skip: lanes.skip,
            };
            let trace = lanes.alive & !traced;
            counters.rays += u64::from(trace.count_ones());
            let mut hp = scene.accel.closest8(&rays, trace);
            let mut m = traced;
            while m != 0 {
                let i = m.trailing_zeros() as usize;
                m &= m - 1;
                hp.slot[i] = pre.slot[i];
                hp.t[i] = pre.t[i];
                hp.b1[i] = pre.b1[i];
                hp.b2[i] = pre.b2[i];
            }
            let hit = (hp.slot, F8(hp.t), F8(hp.b1), F8(hp.b2));
            // Diffuse hits are shaded together; every other event on its lane, by the scalar path.
            (at.diffuse, at.conductor) = (0, 0);
            // Lanes whose ray left the scene.
            let mut escaped = 0u8;
            // Wide lanes at textured diffuse surfaces (their albedo needs the hit's uv).
            let mut textured = 0u8;
            // The conductor material of this round's conductor lanes (the first one met).
            let mut conductor: Option<(u32, Conductor8)> = None;
            let mut live = lanes.alive;
            while live != 0 {
                let i = live.trailing_zeros() as usize;
                live &= live - 1;
                let slot = hit.0[i];
                if slot == u32::MAX {
                    escaped |= 1 << i;
                    continue;
                }
                let found = {
                    let info = &scene.slots[slot as usize];
                    let material = &scene.materials[info.material as usize];
                    // Which eight-lane vertex shades this hit, if any: diffuse lanes (each with
                    // its albedo) and the lanes of one rough conductor material.
                    let (wide, texture) = match material {
                        Material::Diffuse { texture, .. } => {
                            (Some(&mut at.diffuse), texture.as_ref())
                        }
                        Material::Conductor { .. }
                            if conductor.as_ref().is_none_or(|(m, _)| *m == info.material) =>
                        {
                            (Some(&mut at.conductor), None)
                        }
                        _ => (None, None),
                    };
                    if let Some(bits) = wide {
                        *bits |= 1 << i;
                        // The hit itself is reconstructed for all wide lanes at once below.
                        if texture.is_some() {
                            textured |= 1 << i;
                        }
                        match material {
                            Material::Diffuse {
                                reflectance,
                                texture: None,
                            } => at.albedo.set(i, *reflectance),
                            Material::Conductor { eta, k, roughness } if conductor.is_none() => {
                                let b = ConductorBsdf {
                                    eta: *eta,
                                    k: *k,
                                    alpha: *roughness,
                                };
                                conductor = Some((info.material, Conductor8::new(&b)));
                            }
                            _ => {}
                        }
                        at.slot[i] = slot;
                        continue;
                    }
                    let (o, d) = (lanes.o.get(i), lanes.d.get(i));
                    Some(scene.reconstruct(slot, hit.1.0[i], hit.2.0[i], hit.3.0[i], o, d))
                };
                let mut st = lanes.get(i);
                let mut primary = if AOV {
                    lanes.primary[i]
                } else {
                    Primary {
                        hit: lanes.primary_hit >> i & 1 != 0,
                        ..Primary::default()
                    }
                };
                let mut sampler = lanes.sampler.lane(i);
                let go = step::<AOV>(
                    scene,
                    &found,
                    eps,
                    sel_pdf,
                    &mut st,
                    &mut sampler,
                    opts,
                    &mut counters,
                    &mut primary,
                );
                lanes.sampler.set_lane(i, sampler);
                lanes.put(i, &st);
                if AOV {
                    lanes.primary[i] = primary;
                } else {
                    set_bit(&mut lanes.primary_hit, i, primary.hit);
                }
                if !go {
                    lanes.end(1 << i);
                }
            }
            // The wide lanes' hits, eight at once (uv only when some lane or an AOV reads it).
            let wide = at.diffuse | at.conductor;
            if wide != 0 {
                let (o, d) = (&lanes.o, &lanes.d);
                if AOV || textured != 0 {
                    reconstruct8_into::<true>(scene, &hp, o, d, wide, &mut at.h);
                } else {
                    reconstruct8_into::<false>(scene, &hp, o, d, wide, &mut at.h);
                }
                let mut m = textured;
                while m != 0 {
                    let i = m.trailing_zeros() as usize;
                    m &= m - 1;
                    let info = &scene.slots[at.slot[i] as usize];
                    if let Material::Diffuse {
                        reflectance,
                        texture,
                    } = &scene.materials[info.material as usize]
                    {
                        let uv = Vec2::new(at.h.uv.0.0[i], at.h.uv.1.0[i]);
                        let a = diffuse_albedo(*reflectance, texture, uv);
                        at.albedo.set(i, a);
                    }
                }
            }
            // Escaped: the scalar step's environment and distant-cone terms.
            if escaped != 0 {
                match &escape8 {
                    Some(e) => {
                        let m = M8::from_bits(escaped);
                        let prev_delta = M8::from_bits(lanes.prev_delta);
                        let l = e.add8(lanes.l, lanes.beta, lanes.prev_pdf, prev_delta, sel_pdf);
                        lanes.l = m.select3(l, lanes.l);
                    }
                    None => {
                        let mut m = escaped;
                        while m != 0 {
                            let i = m.trailing_zeros() as usize;
                            m &= m - 1;
                            let l = add_escaped(
                                scene,
                                lanes.l.get_a(i),
                                lanes.d.get(i),
                                lanes.beta.get_a(i),
                                lanes.prev_pdf.0[i],
                                lanes.prev_delta >> i & 1 != 0,
                                sel_pdf,
                                opts,
                            );
                            lanes.l.set(i, Vec3::from(l));
                        }
                    }
                }
                lanes.end(escaped);
            }
            // Diffuse and rough conductor lanes share one vertex (the light samples, shadow
            // rays and roulette of all of them at once; each BSDF evaluated on every lane and
            // selected per lane); a smooth conductor has no light samples, so it keeps its own.
            let lambert = Lambert8 { albedo: at.albedo };
            match &conductor {
                Some((_, c)) if at.diffuse != 0 && !c.is_smooth() => {
                    let b = Mixed8 {
                        lambert,
                        conductor: c,
                        is_conductor: M8::from_bits(at.conductor),
                    };
                    vertex8::<_, AOV>(
                        scene,
                        light8,
                        &b,
                        &at,
                        at.diffuse | at.conductor,
                        &mut lanes,
                        eps,
                        sel_pdf,
                        opts,
                        &mut counters,
                    );
                }
                _ => {
                    if at.diffuse != 0 {
                        vertex8::<_, AOV>(
                            scene,
                            light8,
                            &lambert,
                            &at,
                            at.diffuse,
                            &mut lanes,
                            eps,
                            sel_pdf,
                            opts,
                            &mut counters,
                        );
                    }
                    if let Some((_, b)) = &conductor {
                        vertex8::<_, AOV>(
                            scene,
                            light8,
                            b,
                            &at,
                            at.conductor,
                            &mut lanes,
                            eps,
                            sel_pdf,
                            opts,
                            &mut counters,
                        );
                    }
                }
            }
            // The paths that ended this round go to their work items.
            let mut m = lanes.done;
            while m != 0 {
                let i = m.trailing_zeros() as usize;
                m &= m - 1;
                out.finish::<AOV>(&lanes, i);
            }
            lanes.done = 0;
        }

        // Per pixel, in sample order: the scalar loop's additions.
        if AOV {
            for (px, samples) in out.aov[..(n_items - first) * aov_ch]
                .chunks_exact(per_pixel.max(1) * aov_ch)
                .enumerate()
            {
                let acc = &mut aov[(p0 + px) * aov_ch..(p0 + px + 1) * aov_ch];
                for v in samples.chunks_exact(aov_ch) {
                    for (a, &vv) in acc.iter_mut().zip(v) {
                        *a += if vv.is_finite() { vv as f64 } else { 0.0 };
                    }
                }
            }
        }
        for (acc, samples) in beauty[p0..p1]
            .iter_mut()
            .zip(out.rgba[..n_items - first].chunks_exact(per_pixel.max(1)))
        {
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
    }
    TileResult {
        tile: t,
        beauty,
        aov,
        counters,
        non_finite,
    }
}

/// The surfaces the lanes shaded by an eight-lane vertex reached (the parts of the hit record
/// [`vertex8`] reads), lane by lane.
#[derive(Default)]
struct Surfaces {
    /// Position, normals, `wo`, frame, uv (of textured diffuse lanes, and of every lane with
    /// AOVs; zero otherwise) and distance.
    h: Hit8,
    /// The albedo of diffuse lanes.
    albedo: V3x8,
    slot: [u32; LANES],
    /// Lanes at diffuse surfaces.
    diffuse: u8,
    /// Lanes at surfaces of the round's conductor material.
    conductor: u8,
}

/// A BSDF with an eight-lane form: what [`vertex8`] calls, lane `i` returning the bits of
/// the scalar BSDF's call (through the scalar path's `VertexBsdf` choices: `uc` is not read,
/// `eval` and `pdf` come together).
trait Bsdf8 {
    /// Only delta lobes (no next-event estimation), for every lane.
    fn delta_only(&self) -> bool;
    /// `(f · |cos θi|, pdf)` per lane.
    fn eval_pdf8(&self, wo: V3x8, wi: V3x8) -> (V3x8, F8);
    /// `sample` per lane: `(wi, weight, pdf, delta, valid)`, `valid` where it is `Some`.
    fn sample8(&self, wo: V3x8, u: (F8, F8)) -> (V3x8, V3x8, F8, M8, M8);
    /// Lane `i`'s `HitBsdf::albedo` (the albedo AOV; both BSDFs have one).
    fn albedo(&self, i: usize) -> Vec3;
}

/// Lambertian lanes, each with its albedo.
struct Lambert8 {
    albedo: V3x8,
}

impl Bsdf8 for Lambert8 {
    #[inline(always)]
    fn delta_only(&self) -> bool {
        false
    }
    #[inline(always)]
    fn eval_pdf8(&self, wo: V3x8, wi: V3x8) -> (V3x8, F8) {
        (lambert8::eval8(self.albedo, wo, wi), lambert8::pdf8(wo, wi))
    }
    #[inline(always)]
    fn sample8(&self, wo: V3x8, u: (F8, F8)) -> (V3x8, V3x8, F8, M8, M8) {
        let b = lambert8::sample8(self.albedo, wo, u);
        (b.wi, b.weight, b.pdf, M8::NONE, b.valid)
    }
    #[inline(always)]
    fn albedo(&self, i: usize) -> Vec3 {
        self.albedo.get(i)
    }
}

impl Bsdf8 for Conductor8 {
    #[inline(always)]
    fn delta_only(&self) -> bool {
        self.is_smooth()
    }
    #[inline(always)]
    fn eval_pdf8(&self, wo: V3x8, wi: V3x8) -> (V3x8, F8) {
        Conductor8::eval_pdf8(self, wo, wi)
    }
    #[inline(always)]
    fn sample8(&self, wo: V3x8, u: (F8, F8)) -> (V3x8, V3x8, F8, M8, M8) {
        let b = Conductor8::sample8(self, wo, u);
        (b.wi, b.weight, b.pdf, b.delta, b.valid)
    }
    #[inline(always)]
    fn albedo(&self, _: usize) -> Vec3 {
        crate::bsdf::HitBsdf::Conductor(self.bsdf)
            .albedo()
            .unwrap_or(Vec3::ZERO)
    }
}

/// Diffuse lanes and the lanes of one rough conductor in one vertex: both BSDFs run on every
/// lane and each lane keeps its own BSDF's values (selected bit for bit, so each lane gets
/// what its own BSDF's vertex would give it).
struct Mixed8<'a> {
    lambert: Lambert8,
    conductor: &'a Conductor8,
    /// The conductor lanes.
    is_conductor: M8,
}

impl Bsdf8 for Mixed8<'_> {
    #[inline(always)]
    fn delta_only(&self) -> bool {
        false
    }
    #[inline(always)]
    fn eval_pdf8(&self, wo: V3x8, wi: V3x8) -> (V3x8, F8) {
        let (fl, pl) = self.lambert.eval_pdf8(wo, wi);
        let (fc, pc) = self.conductor.eval_pdf8(wo, wi);
        let c = self.is_conductor;
        (c.select3(fc, fl), c.select(pc, pl))
    }
    #[inline(always)]
    fn sample8(&self, wo: V3x8, u: (F8, F8)) -> (V3x8, V3x8, F8, M8, M8) {
        let l = Bsdf8::sample8(&self.lambert, wo, u);
        let k = Bsdf8::sample8(self.conductor, wo, u);
        let c = self.is_conductor;
        (
            c.select3(k.0, l.0),
            c.select3(k.1, l.1),
            c.select(k.2, l.2),
            (c & k.3) | (!c & l.3),
            (c & k.4) | (!c & l.4),
        )
    }
    #[inline(always)]
    fn albedo(&self, i: usize) -> Vec3 {
        if self.is_conductor.get(i) {
            self.conductor.albedo(i)
        } else {
            self.lambert.albedo(i)
        }
    }
}

/// The scattering vertices of the lanes in `mask`, all with BSDF `b`: what [`step`] does for
/// such a hit (the depth cap, next-event estimation with MIS, BSDF sampling, Russian
/// roulette), with the arithmetic in eight-lane form and the random numbers drawn per lane in
/// the scalar path's order. Lanes whose path ends are marked in `lanes.done`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn vertex8<B: Bsdf8, const AOV: bool>(
    scene: &Scene,
    light8: Option<Lights8>,
    b: &B,
    at: &Surfaces,
    mut mask: u8,
    lanes: &mut Lanes,
    eps: f32,
    sel_pdf: f32,
    opts: &PathOptions,
    counters: &mut Counters,
) {
    let n_lights = scene.lights.len();
    let nee = n_lights > 0 && !b.delta_only() && !opts.bsdf_only;
    let (p, ng, wo, frame, slot) = (at.h.p, at.h.ng, at.h.wo, &at.h.frame, &at.slot);
    // The light sample: direction, distance, radiance, pdf; bits: exists, delta.
    let (mut lwi, mut lli, mut ldist, mut lpdf) = (V3x8::ZERO, V3x8::ZERO, F8::ZERO, F8::ZERO);
    let (mut lok, mut ldelta) = (M8::NONE, M8::NONE);
    let (mut u0, mut u1) = (F8::ZERO, F8::ZERO);
    lanes.travelled = M8::from_bits(mask).select(lanes.travelled + at.h.t, lanes.travelled);
    let mut m = mask;
    while m != 0 {
        let i = m.trailing_zeros() as usize;
        m &= m - 1;
        if !AOV {
            if lanes.bounces[i] == 0 {
                lanes.primary_hit |= 1 << i;
            }
        } else if lanes.bounces[i] == 0 && !lanes.primary[i].hit {
            // `Vertex::vertex`'s record of the first scattering vertex.
            let (n, wo_i) = (frame.n.get(i), wo.get(i));
            let pr = &mut lanes.primary[i];
            *pr = Primary {
                hit: true,
                albedo: b.albedo(i),
                normal: if n.dot(wo_i) < 0.0 { -n } else { n },
                depth: lanes.travelled.0[i],
                uv: glam::Vec2::new(at.h.uv.0.0[i], at.h.uv.1.0[i]),
                woven: Default::default(),
                gap: pr.gap,
            };
        }
        if lanes.bounces[i] >= opts.max_depth {
            lanes.end(1 << i);
            mask &= !(1 << i);
        }
    }
    if mask == 0 {
        return;
    }
    // Eight-lane light sampling costs about what three lanes' scalar sampling does.
    match light8.filter(|_| nee && mask.count_ones() >= 3) {
        // Lights with eight-lane forms: the lanes draw their numbers together (each lane's
        // stream in the scalar order: light choice, light sample, `uc`, BSDF sample).
        Some(lights) => {
            let m = M8::from_bits(mask);
            let sampler = &mut lanes.sampler;
            let ls = lights.sample8(p, sampler, m);
            (lwi, lli, ldist, lpdf, lok, ldelta) =
                (ls.wi, ls.li, ls.dist, ls.pdf, ls.valid, ls.delta);
            sampler.skip_where::<1>(m);
            (u0, u1) = sampler.next_2d_where(m);
        }
        None => {
            let mut m = mask;
            while m != 0 {
                let i = m.trailing_zeros() as usize;
                m &= m - 1;
                let mut sampler = lanes.sampler.lane(i);
                if nee {
                    if let Some(ls) = sample_light(scene, &mut sampler, p.get(i)) {
                        lwi.set(i, ls.wi);
                        lli.set(i, ls.li);
                        ldist.0[i] = ls.dist;
                        lpdf.0[i] = ls.pdf;
                        lok.0[i] = u32::MAX;
                        ldelta.0[i] = if ls.delta { u32::MAX } else { 0 };
                    }
                } else {
                    sampler.skip::<3>();
                }
                // Neither BSDF reads `uc`.
                sampler.skip::<1>();
                let u = sampler.next_2d();
                lanes.sampler.set_lane(i, sampler);
                u0.0[i] = u.x;
                u1.0[i] = u.y;
            }
        }
    }
    let active = M8::from_bits(mask);
    let wo_l = frame.to_local(wo);

    // Next-event estimation.
    if nee {
        let wi_l = frame.to_local(lwi);
        let (f, pdf_b) = b.eval_pdf8(wo_l, wi_l);
        let need = active & lok & f.max_element().gt(F8::ZERO) & lpdf.gt(F8::ZERO);
        let origin = offset8(p, ng, lwi, eps);
        let tr = if scene.shadow_walk {
            let mut tr = V3x8::ZERO;
            let mut m = need.bits();
            while m != 0 {
                let i = m.trailing_zeros() as usize;
                m &= m - 1;
                tr.set(
                    i,
                    transmittance(
                        scene,
                        origin.get(i),
                        lwi.get(i),
                        ldist.0[i],
                        slot[i],
                        opts,
                        counters,
                    ),
                );
            }
            tr
        } else {
            // `transmittance` without null surfaces: one any-hit query per lane, eight at once.
            let need_bits = need.bits();
            counters.shadow_rays += u64::from(need_bits.count_ones());
            let tmax = crate::wide::ray8::shadow_tmax8(ldist);
            let rays = RayPacket8 {
                o: [origin.x.0, origin.y.0, origin.z.0],
                d: [lwi.x.0, lwi.y.0, lwi.z.0],
                tmin: [0.0; LANES],
                tmax: tmax.0,
                skip: *slot,
            };
            let blocked = M8::from_bits(scene.accel.occluded8(&rays, need_bits));
            let one = blocked.select(F8::ZERO, F8::ONE);
            V3x8 {
                x: one,
                y: one,
                z: one,
            }
        };
        let lit = need & tr.max_element().gt(F8::ZERO);
        if lit.any() {
            let pl = lpdf * sel_pdf;
            let w = ldelta.select(F8::ONE, power_heuristic8(pl, pdf_b));
            let c = lanes.beta * f * lli * tr * (w / pl);
            lanes.l = lit.select3(lanes.l + c, lanes.l);
        }
    }

    // BSDF sampling.
    let (wi_s, weight, pdf, delta, ok) = b.sample8(wo_l, (u0, u1));
    let wi = frame.to_world(wi_s).normalize_vec3();
    let beta = lanes.beta * weight;
    let o = offset8(p, ng, wi, eps);
    let go = active & ok & beta.max_element().gt(F8::ZERO);
    lanes.end(mask & !go.bits());
    lanes.beta = go.select3(beta, lanes.beta);
    lanes.prev_pdf = go.select(pdf, lanes.prev_pdf);
    lanes.prev_p = go.select3(p, lanes.prev_p);
    lanes.o = go.select3(o, lanes.o);
    lanes.d = go.select3(wi, lanes.d);
    let mut m = go.bits();
    lanes.prev_delta = (lanes.prev_delta & !m) | (delta & go).bits();
    while m != 0 {
        let i = m.trailing_zeros() as usize;
        m &= m - 1;
        lanes.skip[i] = slot[i];
        lanes.bounces[i] += 1;
    }
    // Russian roulette, on the continuing lanes past `rr_depth`: `q = min(max β, 0.95)`, the
    // path ends where `u >= q`, else `β /= q` (the scalar step's arithmetic, lane by lane).
    let rr = go & M8::from_fn(|i| lanes.bounces[i] >= opts.rr_depth);
    if rr.any() {
        let q = lanes.beta.max_element().min(F8::splat(0.95));
        let ur = lanes.sampler.next_1d_where(rr);
        let end = rr & ur.ge(q);
        lanes.beta = (rr & !end).select3(lanes.beta / q, lanes.beta);
        lanes.end(end.bits());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3A;

    /// The wide tile loop compiled without AVX2 (what CPUs without it run: the lane loops as
    /// SSE2) gives the scalar tile loop's sums, to the bit, with and without AOVs.
    #[test]
    fn the_baseline_build_matches_the_scalar_tile_loop() {
        use crate::{Camera, Environment, Light, LookAt, Material, Mesh, SceneBuilder, film::Aov};
        use glam::Affine3A;
        let mut b = SceneBuilder::new();
        let floor = b.add_mesh(Mesh::rectangle(6.0, 6.0, 1, 1).unwrap());
        let ball = b.add_mesh(Mesh::sphere(0.7, 24, 12).unwrap());
        let diffuse = b.add_material(Material::Diffuse {
            reflectance: Vec3::new(0.8, 0.5, 0.2),
            texture: None,
        });
        let gold = b.add_material(Material::Conductor {
            eta: Vec3::new(0.143, 0.374, 1.442),
            k: Vec3::new(3.983, 2.385, 1.603),
            roughness: 0.3,
        });
        b.add_instance(floor, diffuse, Affine3A::IDENTITY);
        b.add_instance(
            ball,
            gold,
            Affine3A::from_translation(Vec3::new(0.0, 0.0, 0.7)),
        );
        b.add_light(Light::Point {
            position: Vec3::new(1.5, -1.5, 3.0),
            intensity: Vec3::splat(12.0),
        });
        b.set_environment(Environment::Constant(Vec3::splat(0.3)));
        b.set_camera(Camera::Perspective {
            look_at: LookAt {
                eye: Vec3::new(0.0, -4.0, 2.0),
                target: Vec3::new(0.0, 0.0, 0.5),
                up: Vec3::Z,
            },
            fov_y_degrees: 40.0,
        });
        let scene = b.build().unwrap();
        for aovs in [vec![], vec![Aov::Albedo, Aov::Normal, Aov::Depth]] {
            let s = RenderSettings {
                width: 24,
                height: 18,
                aovs,
                ..RenderSettings::default()
            };
            let opts = PathOptions {
                max_depth: s.max_depth,
                max_null_events: s.max_null_events,
                rr_depth: s.russian_roulette_depth,
                bsdf_only: false,
            };
            let t = Tile {
                x0: 0,
                y0: 0,
                w: 24,
                h: 18,
            };
            let ch: usize = s.aovs.iter().map(|a| a.channels()).sum();
            let (wide, scalar) = if s.aovs.is_empty() {
                (
                    render_tile_impl::<false>(&scene, &s, &opts, t, 0, 6),
                    crate::render::render_tile::<false>(&scene, &s, &opts, t, 0, 6, ch),
                )
            } else {
                (
                    render_tile_impl::<true>(&scene, &s, &opts, t, 0, 6),
                    crate::render::render_tile::<true>(&scene, &s, &opts, t, 0, 6, ch),
                )
            };
            let bits = |v: &[[f64; 4]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&wide.beauty), bits(&scalar.beauty));
            let abits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(abits(&wide.aov), abits(&scalar.aov));
            assert_eq!(
                (wide.counters.rays, wide.counters.shadow_rays),
                (scalar.counters.rays, scalar.counters.shadow_rays)
            );
            let lit = wide.beauty.iter().filter(|p| p[0] > 0.0).count();
            assert!(lit > wide.beauty.len() / 2, "{lit} lit pixels");
        }
    }

    /// The lane view of the path state gives back what was stored, to the bit.
    #[test]
    fn lane_state_round_trips() {
        let mut lanes = Lanes::new();
        for i in 0..LANES {
            let f = i as f32;
            let mut st = PathState::new(Vec3::new(f, -f, 0.5), Vec3::new(0.0, 1.0, -f));
            st.l = Vec3A::new(f * 0.1, -0.0, 3.0);
            st.beta = Vec3A::new(0.25, f, 1e-20);
            st.skip = 7 * i as u32;
            st.prev_pdf = f * 0.3;
            st.prev_delta = i % 3 == 0;
            st.prev_p = Vec3::splat(-f);
            st.bounces = i as u32 + 1;
            st.nulls = 2 * i as u32;
            st.travelled = f * 9.0;
            lanes.put(i, &st);
            let back = lanes.get(i);
            assert_eq!(format!("{back:?}"), format!("{st:?}"));
        }
    }
}
