//! The woven model's parameters as a scene writes them: the weave geometry and toggles at the
//! material level ([`WovenParamsDesc`]) and per yarn family ([`FamilyDesc`]). Each key maps to
//! one field of woven-core's `WovenParams` (docs/model.md §2), in `convert/woven_params.rs`.
//! Ranges and defaults are in docs/scene-format.md.

use toml::Spanned;

use super::{Opt, descs};

descs! {
    /// The model parameters of `kind = "woven"` (beside [`super::WovenDesc`] in one table).
    pub struct WovenParamsDesc {
        /// Warp radius `R_w` as a fraction of the warp spacing (0.5 = touching).
        pub radius_warp: Opt<f32>,
        /// Weft radius `R_f` as a fraction of the weft spacing.
        pub radius_weft: Opt<f32>,
        /// Mesh height `H0` above the yarn mid-plane, as a fraction of the half-thickness.
        pub h0: Opt<f32>,
        /// Parallax solver: `bracketed_newton`, `bracketed`, `fixed_point`, `paper_two_step`,
        /// `paper_two_step_a`, `off` (docs/model.md §7.3; paper §5.3, §6.2).
        pub parallax: Opt<String>,
        /// Parallax refinement iterations.
        pub parallax_iters: Opt<u32>,
        /// Yarn-top model: `envelope1`, `centreline`, `corrected`, `exact` (docs/model.md §7.2).
        pub yarn_top: Opt<String>,
        /// Inter-yarn shadowing (docs/model.md §8; paper §5.3, §6.3).
        pub shadowing: Opt<bool>,
        /// Double-layer attenuation (docs/model.md §6; paper §5.2).
        pub double_layer: Opt<bool>,
        /// Ply and fibre detail (docs/model.md §4; paper §4.2).
        pub fibre_detail: Opt<bool>,
        /// Lobe combination: `normalized`, `additive` (docs/model.md §5.8).
        pub combine: Opt<String>,
        /// Shadow tolerance `ε_sh` as a fraction of the smaller radius (docs/model.md §8).
        pub shadow_eps: Opt<f32>,
        /// The warp family.
        pub warp: Option<Spanned<FamilyDesc>>,
        /// The weft family.
        pub weft: Option<Spanned<FamilyDesc>>,
    }

    /// One yarn family (`warp = { ... }`, `weft = { ... }`): the four lobes' parameters
    /// (docs/model.md §5; paper §5.1) and the ply and fibre detail (docs/model.md §4; paper §4.2).
    pub struct FamilyDesc {
        /// Shorthand: sets both `body_reflection` and `body_transmission`.
        pub colour: Opt<[f32; 3]>,
        /// `η`, fibre refractive index.
        pub eta: Opt<f32>,
        /// `k_Sx`, specular reflection colour.
        pub spec_colour: Opt<[f32; 3]>,
        /// `(α_xu, α_xv)`, GGX roughness of the specular reflection across and along the fibre.
        pub spec_roughness: Opt<[f32; 2]>,
        /// `k_Sy`, specular transmission colour.
        pub trans_colour: Opt<[f32; 3]>,
        /// `α_y`, GGX roughness of the specular transmission.
        pub trans_roughness: Opt<f32>,
        /// `ρ_x`, body reflection albedo.
        pub body_reflection: Opt<[f32; 3]>,
        /// `ρ_y`, body transmission albedo.
        pub body_transmission: Opt<[f32; 3]>,
        /// `m_r`, body reflection : transmission split.
        pub m_r: Opt<f32>,
        /// `β`, specular : body split.
        pub beta: Opt<f32>,
        /// `σ_S R`, specular forward extinction times the yarn radius.
        pub sigma_spec_r: Opt<f32>,
        /// `σ_B R`, body forward extinction times the yarn radius.
        pub sigma_body_r: Opt<f32>,
        /// `thr_p`, ply AO floor.
        pub ao_floor_ply: Opt<f32>,
        /// `thr_f`, fibre AO floor.
        pub ao_floor_fibre: Opt<f32>,
        /// Plies per yarn (a ring of touching plies).
        pub plies: Opt<u32>,
        /// Fibres per ply (a ring).
        pub fibres: Opt<u32>,
        /// `k_p R`, ply twist rate times the yarn radius.
        pub ply_twist_r: Opt<f32>,
        /// `k_f R`, fibre twist rate times the yarn radius.
        pub fibre_twist_r: Opt<f32>,
        /// Cross-section AO: `geometric` (default) or `code` (the KZP*24 code's rescaled AO).
        pub ao_model: Opt<String>,
        /// Fibre texture storage: `quantised` (default) or `f32`.
        pub texture_precision: Opt<String>,
    }
}
