//! Shading of the explicit-yarn reference: the tessellated tubes as real geometry, with an entry
//! and an exit vertex per yarn crossing, the BYSDF lobes at each and Beer–Lambert attenuation
//! inside (docs/model.md §5.11, §5.5 explicit version, §6; paper §5.2 Eq. 3; KZP*24 code).
//!
//! Renderer-independent: [`ExplicitYarnShading`] is built once per yarn family from the same
//! [`YarnAppearance`] as the surface model, and [`ExplicitYarnShading::at`] gives, per tube hit,
//! an [`ExplicitYarnBsdf`] implementing [`Bsdf`] in the tube's local shading frame
//! ([`tube_frame`]: `z` = outward tube normal, `y` along the tube, `x` around it — the fibre
//! frame of A's lobes, so `spec_roughness = (across, along)` keeps its meaning).
//!
//! ## The two vertices
//!
//! The side of `wo` (towards the camera) decides, per call: `wo_z > 0` is an **entry** hit (the
//! ray arrives from outside), `wo_z < 0` an **exit** hit (the ray travelled inside the tube).
//!
//! * **Entry** (`wo_z > 0`), the backward lobes plus the refraction into the tube:
//!
//!   ```text
//!   f = β k_Sx f_R(α_x) + (1 − β) m_r f_x^B + w_T f_T(α_x, η),    w_T = β + (1 − β)(1 − m_r)
//!   ```
//!
//!   `f_R`, `f_T` are the reflection and transmission halves of one GGX rough dielectric
//!   (Walter et al. 2007) with `f_x^S`'s anisotropic roughness (the code refracts with the
//!   `f_x^S` microfacet set, docs/model.md §5.5) and the fibre index `η` — `β k_Sx f_R` *is* A's
//!   `f_x^S`; `f_x^B` is A's body reflection. The light that the surface model sends forward
//!   (`β` specular, `(1 − β)(1 − m_r)` body) enters here, colourless.
//! * **Exit** (`wo_z < 0`), with `d` the distance travelled since the previous vertex:
//!
//!   ```text
//!   f = b_S e^{−σ_S d} k_Sy [f_R + f_T](α_y, 1/η) + (1 − b_S) e^{−σ_B d} f_y^B,   b_S = β / w_T
//!   ```
//!
//!   the forward lobes: `f_y^S` as a rough dielectric seen from inside (its transmission half
//!   refracts out, docs/model.md §5.5 explicit version; its reflection half is internal reflection,
//!   including total internal reflection beyond the critical angle, and keeps the path inside)
//!   and `f_y^B = ρ_y/π` out (A's body transmission). `b_S` splits the light that entered back
//!   into the surface model's `β : (1 − β)(1 − m_r)`, so a straight entry → exit path carries
//!   `β f_T f_y^S + (1 − β)(1 − m_r) f_T f_y^B`, the surface model's forward lobes with the
//!   interior made explicit. (`w_T = 0`: nothing enters; `b_S = 1` by convention.)
//!
//! **Which σ.** As in the KZP*24 code (docs/model.md §5.11), the extinction is chosen by the *exit
//! lobe*, not by a flag carried along the path: the specular lobe (both halves) is attenuated by
//! `exp(−σ_S d)`, the body lobe by `exp(−σ_B d)`, with the same `d`. So the renderer needs no
//! path state, only the length of the segment that ends at the hit. After an internal
//! reflection the next wall hit is again an exit with its own segment length, so the total
//! attenuation of a specular interior path is `exp(−σ_S Σ d)`. `σ = σR / R` from the appearance's
//! dimensionless `sigma_spec_r`, `sigma_body_r` and the family's tube radius; the code's per-ply
//! exponent `n_ply` is 1 here (implicit plies).
//!
//! **Transport form of the refraction.** `f_T` is written with `η_i²` (the index on the `wi`
//! side) in the numerator — the form §5.5 calls "importance transport" — instead of the radiance
//! form's `η_o²`. Its directional albedo is `E_{m ~ D_wo}[(1 − F) G1(w_t)] ≤ 1 − F` from either
//! side, so every vertex passes a white furnace. The radiance form would give the entry
//! `≈ (1 − F)/η²` and the exit `≈ (1 − F) η²`; along any path that enters a tube and leaves it
//! again the two factors cancel, so with **camera and lights outside the yarns** (a
//! unidirectional path tracer, next-event estimation included) both forms give the same image.
//! A bidirectional renderer, or one with a camera or light inside a yarn, must use the radiance
//! form instead.
//!
//! **Reciprocity.** The reflection lobes are reciprocal (entry: `f_R`, `f_x^B`; exit: internal
//! reflection). Refraction is not, in either form: this `f_T` satisfies
//! `f(wo, wi)/η_i² = f(wi, wo)/η_o²` when the same dielectric is seen from both sides (the radiance
//! form satisfies it with `η_o`, `η_i` swapped), and in general the entry and exit refractions
//! are different lobes (`α_x` vs `α_y`, `w_T` vs `b_S k_Sy e^{−σ_S d}`) — deliberately, as in the
//! code; `reference/tests/shading.rs` checks the relation where the two coincide.
//!
//! ## Ply and fibre detail (the faithful reference)
//!
//! Built with [`ExplicitYarnShading::with_fibre_detail`], the tubes carry the surface model's
//! ply and fibre detail, as KZP*24's yarns carry the same 1D cross-section textures: at each
//! tube hit the exact angle `ψ` around the centreline and the arc length `l` along it
//! ([`super::TubePoint`], recomputed from the hit point) form the yarn hit that the surface
//! model's mapping builds at the same `(family, id, s, l)`, and the *same* lookup
//! (`FibreDetail::lookup`, one implementation) gives the fibre frame and the ply and fibre AO
//! ([`ExplicitYarnShading::fibre_at`]). The two models then differ only in geometry (implicit vs
//! explicit yarns) and light transport (one vertex with the double-layer attenuation vs real
//! refraction, absorption and inter-reflection).
//!
//! * **Frame.** The lobes are evaluated in the fibre frame (`z` = the perturbed fibre normal,
//!   `y` along the fibre), as the surface model's are. The side of the interface stays the
//!   tube's: the renderer decides entry or exit by the geometric normal and uses the fibre
//!   frame only when `wo` lies on the same side of both normals (else the unperturbed frame at
//!   this vertex); a direction that a lobe sends to the wrong side of the wall (a reflection
//!   of the fibre frame pointing into the tube, a refraction staying outside) is mirrored
//!   across the wall's plane, which keeps the solid angle. So each lobe keeps its meaning
//!   (reflections leave, refractions enter), the vertex's albedo is the fibre-frame BSDF's
//!   (white furnace ≤ 1, nothing discarded) and `sample`, `pdf` and `eval` fold the same way
//!   (chi-square exact); `woven-render`'s `ExplicitYarnHit` does this.
//! * **AO.** As in the surface model, where `S = S_p S_f` multiplies the two body lobes
//!   (`(1 − β) m_r S f_x^B` and `(1 − β)(1 − m_r) S τ_B f_y^B`) and no specular lobe, `S`
//!   multiplies exactly the body lobe of each vertex, with the AO of that vertex's own point:
//!   at an entry the body reflection `(1 − β) m_r f_x^B`, at an exit the body transmission
//!   `(1 − b_S) e^{−σ_B d} f_y^B` ([`ExplicitYarnBsdf::with_ao`]). The specular reflection
//!   `β k_Sx f_R`, the refraction into the tube `w_T f_T` and the exit's dielectric are not
//!   multiplied. A straight entry → exit path therefore carries
//!   `β f_T f_y^S + (1 − β)(1 − m_r) S_exit f_T f_y^B`: the surface model's forward lobes, with
//!   `S` read where the light leaves the yarn instead of at the single surface vertex.
//!
//! ## Sampling
//!
//! One lobe per sample with probabilities that depend on `wo` only (docs/model.md §5.9): the
//! dielectric `∝ lum(a_R) F(|wo_z|) + lum(a_T)(1 − F(|wo_z|))`, the body lobe `∝ lum` of its
//! weight. In the dielectric a visible normal `m ~ D_wo` (Heitz 2018, from the side of `wo`),
//! then reflection with probability `P_R(m) = lum(a_R) F / (lum(a_R) F + lum(a_T)(1 − F))`, else
//! refraction; body lobes cosine-weighted. `pdf` is the mixture, `weight = eval/pdf`, and the
//! three share the same probabilities.
//!
//! ## Plugging it into a renderer
//!
//! Tessellate the tubes (`TubeSet::tessellate`; vertex normals and tangents are
//! stored) and put the triangles in the same BVH as the rest of the scene, with one
//! [`ExplicitYarnShading`] per family (`TubeMesh::yarn` gives the family per triangle). At a hit
//! on a tube triangle with outward normal `n` (interpolated, or the triangle's geometric normal),
//! tangent `T` and ray segment length `t_hit` (the distance from the previous path vertex):
//!
//! 1. `let frame = tube_frame(n, T);` and `wo = frame.to_local(−ray.dir)`;
//! 2. `let bsdf = shading.at(t_hit);` — `wo_z > 0` (`wo·n > 0`) makes it an entry vertex (the
//!    distance is then ignored), `wo_z < 0` an exit vertex (attenuated over `t_hit`);
//! 3. use `bsdf` as any [`Bsdf`]: `eval`/`pdf` for next-event estimation (light outside the tube
//!    is only reachable with `wi_z > 0`; a shadow ray towards `wi_z < 0` starts inside the tube
//!    and is blocked by its wall), `sample` to continue. A sampled `wi_z < 0` continues *inside*
//!    the tube (refraction at the entry, internal reflection at the exit): offset the next ray
//!    origin to the inside (`−n`); `wi_z > 0` continues outside (offset `+n`). The path leaves
//!    the yarn at the exit vertex whose sample goes out; nothing else needs to be tracked.
//!
//! Caveats: with smooth (interpolated) normals, decide the side from the same normal as the
//! frame so that `wo_z` and the ray agree; where tubes interpenetrate (crossings of touching
//! yarns) a ray inside one tube can meet another tube's wall from outside and is then treated as
//! entering it (no nested-medium tracking) — a limitation of the reference.

use super::tube_point::TubePoint;
use super::tubes::TubeSet;
use crate::bsdf::{Bsdf, BsdfSample};
use crate::bysdf::family::lum;
use crate::bysdf::fresnel::fresnel_dielectric;
use crate::bysdf::ggx::{Ggx, reflect};
use crate::bysdf::lobe::BodyReflection;
use crate::bysdf::lobe::BodyTransmission;
use crate::bysdf::params::YarnAppearance;
use crate::error::ParamError;
use crate::fibre::detail::{FibreDetail, FibreParams, yarn_frame};
use crate::frame::Frame;
use crate::math::{exp, safe_sqrt};
use crate::weave::hit::{YarnFamily, YarnHit};
use glam::{Vec2, Vec3};

/// The local shading frame of a tube hit: `z` = the outward normal `n`, `y` along the tube
/// (`∓tangent`, the sign is irrelevant to the lobes), `x = y × z` around it; falls back to an
/// arbitrary tangent when `tangent` is parallel to `n`.
#[inline]
pub fn tube_frame(n: Vec3, tangent: Vec3) -> Frame {
    Frame::from_normal_tangent(n, n.cross(tangent))
}

/// Smallest fibre index accepted by [`ExplicitYarnShading::new`]: as `η → 1` the refraction
/// lobes collapse to a pass-through delta (`wi = −wo`), which this BSDF does not represent
/// (the surface model's `η = 1` is fine; the explicit reference needs a real interface).
pub const MIN_ETA: f32 = 1.05;

/// One GGX rough dielectric (Walter et al. 2007, separable Smith `G2 = G1 G1`), outside = `+z`,
/// with separate colour weights for its reflection and transmission halves.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Dielectric {
    ggx: Ggx,
    /// Index inside / outside (`η ≥ 1`).
    eta: f32,
    /// Weight of the reflection half.
    a_r: Vec3,
    /// Weight of the transmission half.
    a_t: Vec3,
    /// `lum(a_r)`, `lum(a_t)`.
    l_r: f32,
    l_t: f32,
}

impl Dielectric {
    fn new(ggx: Ggx, eta: f32, a_r: Vec3, a_t: Vec3) -> Dielectric {
        Dielectric {
            ggx,
            eta,
            a_r,
            a_t,
            l_r: lum(a_r),
            l_t: lum(a_t),
        }
    }

    /// Relative index for a direction on the side of `w` (`η` outside, `1/η` inside).
    #[inline]
    fn eta_rel(&self, w: Vec3) -> f32 {
        if w.z > 0.0 { self.eta } else { 1.0 / self.eta }
    }

    /// Absolute index on the side of `w`.
    #[inline]
    fn eta_side(&self, w: Vec3) -> f32 {
        if w.z > 0.0 { 1.0 } else { self.eta }
    }

    /// Probability of reflection given the Fresnel factor at the microfacet.
    #[inline]
    fn p_reflect(&self, f: f32) -> f32 {
        let r = self.l_r * f;
        let den = r + self.l_t * (1.0 - f);
        if den > 0.0 { r / den } else { f }
    }

    /// Lobe-selection weight from `wo` only (approximate albedo).
    #[inline]
    fn albedo_hint(&self, wo: Vec3) -> f32 {
        let f = fresnel_dielectric(wo.z, self.eta_rel(wo));
        self.l_r * f + self.l_t * (1.0 - f)
    }

    /// The microfacet normal (`m_z > 0`) linking `wo` and `wi`, with the Jacobian
    /// `dω_m/dω_i` and whether the pair is a reflection; `None` when no microfacet does.
    #[inline]
    fn half(&self, wo: Vec3, wi: Vec3) -> Option<(Vec3, f32, bool)> {
        if wo.z == 0.0 || wi.z == 0.0 {
            return None;
        }
        let reflect = (wo.z > 0.0) == (wi.z > 0.0);
        let (eo, ei) = (self.eta_side(wo), self.eta_side(wi));
        let h = if reflect { wo + wi } else { wo * eo + wi * ei };
        let len2 = h.length_squared();
        if len2 <= 1e-20 || !len2.is_finite() {
            return None;
        }
        let mut m = h * (1.0 / crate::math::sqrt(len2));
        if m.z < 0.0 {
            m = -m;
        }
        let (om, im) = (wo.dot(m), wi.dot(m));
        // Both directions must see the microfacet from their own side of the interface.
        if om * wo.z <= 0.0 || im * wi.z <= 0.0 {
            return None;
        }
        let jac = if reflect {
            1.0 / (4.0 * om.abs())
        } else {
            let den = eo * om + ei * im;
            if den == 0.0 {
                return None;
            }
            ei * ei * im.abs() / (den * den)
        };
        Some((m, jac, reflect))
    }

    /// `f · |wi_z|` and the pdf of this lobe's sampler, together.
    #[inline]
    fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        let Some((m, jac, reflect)) = self.half(wo, wi) else {
            return (Vec3::ZERO, 0.0);
        };
        let om = wo.dot(m).abs();
        // Fresnel from the outside cosine for a refraction pair (the same value as from wo's
        // side, without the cancellation near the critical angle inside), so that the
        // η relation of the module docs holds to rounding.
        let f = if reflect || wo.z > 0.0 {
            fresnel_dielectric(om, self.eta_rel(wo))
        } else {
            fresnel_dielectric(wi.dot(m), self.eta)
        };
        let d = self.ggx.d(m);
        let g1o = self.ggx.g1(wo);
        // D_wo(m) = G1(wo) |wo·m| D(m) / |wo_z|: the visible-normal density from wo's side.
        let dvis = g1o * om * d / wo.z.abs();
        let pr = self.p_reflect(f);
        // f |wi_z| = D_wo(m) · (F or 1 − F) · G1(wi) · jac  (importance form, module docs).
        let base = dvis * self.ggx.g1(wi) * jac;
        if reflect {
            (self.a_r * (base * f), dvis * pr * jac)
        } else {
            (self.a_t * (base * (1.0 - f)), dvis * (1.0 - pr) * jac)
        }
    }

    #[inline]
    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<Vec3> {
        if wo.z == 0.0 {
            return None;
        }
        let s = if wo.z > 0.0 { 1.0 } else { -1.0 };
        let wv = wo * s;
        let m = self.ggx.sample_visible(wv, u);
        // The microfacet's normal on wo's side.
        let mn = m * s;
        let c = wo.dot(mn);
        if c <= 0.0 {
            return None;
        }
        let eta_rel = self.eta_rel(wo);
        let f = fresnel_dielectric(c, eta_rel);
        if uc < self.p_reflect(f) {
            let wi = reflect(wo, mn);
            if wi.z * wo.z > 0.0 { Some(wi) } else { None }
        } else {
            let sin2_t = (1.0 - c * c) / (eta_rel * eta_rel);
            if sin2_t >= 1.0 {
                return None;
            }
            let ct = safe_sqrt(1.0 - sin2_t);
            let wi = (-wo) * (1.0 / eta_rel) + mn * (c / eta_rel - ct);
            let wi = wi.normalize();
            if wi.z * wo.z < 0.0 { Some(wi) } else { None }
        }
    }
}

/// The ply and fibre detail of one family on the tubes: the surface model's own baked
/// textures and lookup ([`FibreDetail`]) and the AO floors.
#[derive(Clone, Debug, PartialEq)]
struct TubeFibre {
    detail: FibreDetail,
    thr_p: f32,
    thr_f: f32,
}

/// The fibre frame and AO factor at a tube point ([`ExplicitYarnShading::fibre_at`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FibreShading {
    /// The fibre frame in tube coordinates: `t` across the fibre, `b` along it, `n` the
    /// (perturbed, outward) fibre normal. The smooth tube's frame without fibre detail.
    pub frame: Frame,
    /// The AO factor `S_p S_f` (1 without fibre detail).
    pub ao: f32,
}

/// The per-family part of the explicit-yarn shading, built once from a [`YarnAppearance`] and
/// the family's tube radius (module docs for the lobes and weights), optionally with the
/// family's ply and fibre detail.
#[derive(Clone, Debug, PartialEq)]
pub struct ExplicitYarnShading {
    entry_spec: Dielectric,
    entry_body: BodyReflection,
    /// `(1 − β) m_r`.
    w_body_entry: f32,
    exit_spec: Dielectric,
    exit_body: BodyTransmission,
    /// `b_S`.
    b_s: f32,
    /// `σ_S`, `σ_B` per world unit.
    sigma_s: f32,
    sigma_b: f32,
    /// The ply and fibre detail (`None`: smooth tubes).
    fibre: Option<TubeFibre>,
}

impl ExplicitYarnShading {
    /// Shading for tubes of radius `radius` (world units, `> 0`) with appearance `p`
    /// (validated, and `η ≥` [`MIN_ETA`]; `σ = σR / radius`). Uses `η`, `k_Sx`, `spec_roughness`, `k_Sy`,
    /// `trans_roughness`, `ρ_x`, `ρ_y`, `β`, `m_r`, `sigma_spec_r`, `sigma_body_r`; smooth
    /// tubes (no ply or fibre detail, the AO floors unused: [`Self::with_fibre_detail`]).
    pub fn new(p: &YarnAppearance, radius: f32) -> Result<ExplicitYarnShading, ParamError> {
        p.validate(None)?;
        if p.eta < MIN_ETA {
            return Err(ParamError::OutOfRange {
                family: None,
                field: "eta",
                value: p.eta as f64,
                min: MIN_ETA as f64,
                max: 3.0,
            });
        }
        if !(radius > 0.0 && radius.is_finite()) {
            return Err(ParamError::OutOfRange {
                family: None,
                field: "radius",
                value: radius as f64,
                min: f64::MIN_POSITIVE,
                max: f64::MAX,
            });
        }
        Ok(Self::build(p, radius))
    }

    /// [`ExplicitYarnShading::new`] with the family's ply and fibre detail: the same baked
    /// textures, twist and per-yarn offsets as the surface model's (`FibreDetail::new` of
    /// `fibre`) and the appearance's AO floors, read at each tube point by
    /// [`Self::fibre_at`].
    pub fn with_fibre_detail(
        p: &YarnAppearance,
        fibre: &FibreParams,
        radius: f32,
    ) -> Result<ExplicitYarnShading, ParamError> {
        let mut s = Self::new(p, radius)?;
        s.fibre = Some(TubeFibre {
            detail: FibreDetail::new(fibre)?,
            thr_p: p.ao_floor_ply,
            thr_f: p.ao_floor_fibre,
        });
        Ok(s)
    }

    /// Whether this shading carries the ply and fibre detail.
    pub fn has_fibre_detail(&self) -> bool {
        self.fibre.is_some()
    }

    /// The fibre frame and AO factor at the tube point `tp` of `tubes` (tube coordinates):
    /// with fibre detail, the surface model's lookup (`FibreDetail::lookup`) of the yarn hit
    /// that the surface model's mapping would build at the same `(family, id, s, l)`, and its
    /// AO factor with this family's floors; without, the smooth tube's frame and AO 1.
    #[inline]
    pub fn fibre_at(&self, tubes: &TubeSet, tp: &TubePoint) -> FibreShading {
        self.fibre_of_hit(&tp.yarn_hit(tubes))
    }

    /// [`Self::fibre_at`] for a yarn hit already built (the surface model's hits included).
    #[inline]
    pub(crate) fn fibre_of_hit(&self, hit: &YarnHit) -> FibreShading {
        match &self.fibre {
            Some(f) => {
                let d = f.detail.lookup(hit);
                FibreShading {
                    frame: d.frame,
                    ao: d.ao_factor(f.thr_p, f.thr_f),
                }
            }
            None => FibreShading {
                frame: yarn_frame(hit),
                ao: 1.0,
            },
        }
    }

    /// [`ExplicitYarnShading::new`] with the radius of `family` in `tubes`.
    pub fn for_family(
        p: &YarnAppearance,
        tubes: &TubeSet,
        family: YarnFamily,
    ) -> Result<ExplicitYarnShading, ParamError> {
        Self::new(p, tubes.radius(family))
    }

    fn build(p: &YarnAppearance, radius: f32) -> ExplicitYarnShading {
        let w_t = p.beta + (1.0 - p.beta) * (1.0 - p.m_r);
        let b_s = if w_t > 0.0 {
            (p.beta / w_t).clamp(0.0, 1.0)
        } else {
            1.0
        };
        ExplicitYarnShading {
            entry_spec: Dielectric::new(
                Ggx {
                    alpha: p.spec_roughness,
                },
                p.eta,
                p.spec_colour * p.beta,
                Vec3::splat(w_t),
            ),
            entry_body: BodyReflection::from_albedo(p.body_reflection, p.eta),
            w_body_entry: (1.0 - p.beta) * p.m_r,
            exit_spec: Dielectric::new(
                Ggx {
                    alpha: Vec2::splat(p.trans_roughness),
                },
                p.eta,
                p.trans_colour,
                p.trans_colour,
            ),
            exit_body: BodyTransmission {
                rho: p.body_transmission,
            },
            b_s,
            sigma_s: p.sigma_spec_r / radius,
            sigma_b: p.sigma_body_r / radius,
            fibre: None,
        }
    }

    /// Extinctions `(σ_S, σ_B)` per world unit.
    pub fn sigma(&self) -> (f32, f32) {
        (self.sigma_s, self.sigma_b)
    }

    /// The BSDF at a tube hit reached after travelling `distance` (world units, `≥ 0`; the ray
    /// segment since the previous vertex) — used only when `wo` is inside (exit vertex).
    #[inline]
    pub fn at(&self, distance: f32) -> ExplicitYarnBsdf<'_> {
        // NaN or negative distances count as 0; σ = 0 never attenuates (even over +∞).
        let d = if distance > 0.0 { distance } else { 0.0 };
        let att = |sigma: f32| if sigma > 0.0 { exp(-sigma * d) } else { 1.0 };
        ExplicitYarnBsdf {
            shading: self,
            att_s: att(self.sigma_s),
            att_b: att(self.sigma_b),
            ao: 1.0,
        }
    }
}

/// The explicit-yarn BSDF at one tube hit, in the [`tube_frame`]: entry lobes for `wo_z > 0`,
/// exit lobes (with the attenuation fixed by [`ExplicitYarnShading::at`]) for `wo_z < 0`.
#[derive(Clone, Copy, Debug)]
pub struct ExplicitYarnBsdf<'a> {
    shading: &'a ExplicitYarnShading,
    /// `exp(−σ_S d)`.
    att_s: f32,
    /// `exp(−σ_B d)`.
    att_b: f32,
    /// AO factor on the body lobes (1: none).
    ao: f32,
}

/// Which vertex a `wo` makes of a hit.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Side {
    Entry,
    Exit,
}

impl ExplicitYarnBsdf<'_> {
    /// Beer–Lambert factors `(exp(−σ_S d), exp(−σ_B d))` applied at an exit vertex.
    pub fn attenuation(&self) -> (f32, f32) {
        (self.att_s, self.att_b)
    }

    /// The same BSDF with the AO factor `ao` (clamped to `[0, 1]`; NaN counts as 1) on its
    /// body lobe: the entry's body reflection, the exit's body transmission (module docs).
    #[inline]
    pub fn with_ao(mut self, ao: f32) -> Self {
        self.ao = if ao.is_nan() { 1.0 } else { ao.clamp(0.0, 1.0) };
        self
    }

    /// The AO factor on the body lobe.
    pub fn ao(&self) -> f32 {
        self.ao
    }

    #[inline]
    fn side(wo: Vec3) -> Option<Side> {
        if wo.z > 0.0 {
            Some(Side::Entry)
        } else if wo.z < 0.0 {
            Some(Side::Exit)
        } else {
            None
        }
    }

    /// Weights of the dielectric and body lobes at this side.
    #[inline]
    fn weights(&self, side: Side) -> (f32, Vec3) {
        let s = self.shading;
        match side {
            Side::Entry => (1.0, Vec3::splat(s.w_body_entry * self.ao)),
            Side::Exit => (
                s.b_s * self.att_s,
                Vec3::splat((1.0 - s.b_s) * self.att_b * self.ao),
            ),
        }
    }

    #[inline]
    fn spec(&self, side: Side) -> &Dielectric {
        match side {
            Side::Entry => &self.shading.entry_spec,
            Side::Exit => &self.shading.exit_spec,
        }
    }

    /// Body lobe `f · |wi_z|` and pdf (outside hemisphere only, on both sides).
    #[inline]
    fn body_eval_pdf(&self, side: Side, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        if wi.z <= 0.0 {
            return (Vec3::ZERO, 0.0);
        }
        let s = self.shading;
        match side {
            Side::Entry => (s.entry_body.eval(wo, wi), s.entry_body.pdf(wo, wi)),
            Side::Exit => (s.exit_body.eval(wo, wi), s.exit_body.pdf(wo, wi)),
        }
    }

    /// Lobe probabilities `(p_spec, p_body)` from `wo` only.
    #[inline]
    fn probs(&self, side: Side, wo: Vec3) -> (f32, f32) {
        let s = self.shading;
        let (ws, wb) = self.weights(side);
        let body_lum = match side {
            Side::Entry => lum(s.entry_body.rd + s.entry_body.alpha_prime * 0.125),
            Side::Exit => lum(s.exit_body.rho),
        };
        let ps = ws * self.spec(side).albedo_hint(wo);
        let pb = wb.x * body_lum;
        let sum = ps + pb;
        if sum > 0.0 && sum.is_finite() {
            (ps / sum, pb / sum)
        } else {
            (0.5, 0.5)
        }
    }

    /// `eval` and `pdf` together (what a path tracer needs for MIS).
    #[inline]
    pub fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        let Some(side) = Self::side(wo) else {
            return (Vec3::ZERO, 0.0);
        };
        let (ws, wb) = self.weights(side);
        let (ps, pb) = self.probs(side, wo);
        let (fs, qs) = self.spec(side).eval_pdf(wo, wi);
        let (fb, qb) = self.body_eval_pdf(side, wo, wi);
        (fs * ws + fb * wb, ps * qs + pb * qb)
    }
}

impl Bsdf for ExplicitYarnBsdf<'_> {
    #[inline]
    fn eval(&self, wo: Vec3, wi: Vec3) -> Vec3 {
        self.eval_pdf(wo, wi).0
    }

    #[inline]
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.eval_pdf(wo, wi).1
    }

    fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        let side = Self::side(wo)?;
        let (ps, _) = self.probs(side, wo);
        let wi = if uc < ps {
            // Reuse the selection number for the reflect/refract choice.
            let uc2 = if ps > 0.0 { (uc / ps).min(1.0) } else { 0.0 };
            self.spec(side).sample(wo, uc2, u)?
        } else {
            let s = self.shading;
            let smp = match side {
                Side::Entry => s.entry_body.sample(wo, 0.0, u)?,
                Side::Exit => s.exit_body.sample(wo, 0.0, u)?,
            };
            smp.wi
        };
        let (f, pdf) = self.eval_pdf(wo, wi);
        BsdfSample::from_eval(wi, f, pdf)
    }
}
