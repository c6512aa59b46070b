//! `[material.<name>]` of kind `woven` as written, with its yarn families
//! (`warp = { ... }`, `weft = { ... }`).

use toml::Spanned;

use super::{Opt, PatternDesc, descs};

descs! {
    /// `kind = "woven"`.
    pub struct WovenDesc {
        /// Start from a preset.
        pub preset: Opt<String>,
        /// The pattern.
        pub pattern: Option<Spanned<PatternDesc>>,
        /// Pattern tiles per UV unit `[u, v]`.
        pub repeat: Opt<[f32; 2]>,
        /// Warp radius (fraction of the spacing).
        pub radius_warp: Opt<f32>,
        /// Weft radius.
        pub radius_weft: Opt<f32>,
        /// Mesh height above the mid-plane (fraction).
        pub h0: Opt<f32>,
        /// `bracketed`, `fixed_point`, `paper_two_step`, `off`.
        pub parallax: Opt<String>,
        /// Parallax iterations.
        pub parallax_iters: Opt<u32>,
        /// Yarn-top model.
        pub yarn_top: Opt<String>,
        /// Inter-yarn shadowing.
        pub shadowing: Opt<bool>,
        /// Double-layer attenuation.
        pub double_layer: Opt<bool>,
        /// Ply and fibre detail.
        pub fibre_detail: Opt<bool>,
        /// `normalized`, `additive`.
        pub combine: Opt<String>,
        /// Shadow tolerance.
        pub shadow_eps: Opt<f32>,
        /// Warp family.
        pub warp: Option<Spanned<FamilyDesc>>,
        /// Weft family.
        pub weft: Option<Spanned<FamilyDesc>>,
    }

    /// One yarn family of a woven material (`warp = { ... }`, `weft = { ... }`).
    pub struct FamilyDesc {
        /// Shorthand: body reflection and transmission albedo.
        pub colour: Opt<[f32; 3]>,
        /// `η`.
        pub eta: Opt<f32>,
        /// `k_Sx`.
        pub spec_colour: Opt<[f32; 3]>,
        /// `(α_xu, α_xv)`.
        pub spec_roughness: Opt<[f32; 2]>,
        /// `k_Sy`.
        pub trans_colour: Opt<[f32; 3]>,
        /// `α_y`.
        pub trans_roughness: Opt<f32>,
        /// `ρ_x`.
        pub body_reflection: Opt<[f32; 3]>,
        /// `ρ_y`.
        pub body_transmission: Opt<[f32; 3]>,
        /// `m_r`.
        pub m_r: Opt<f32>,
        /// `β`.
        pub beta: Opt<f32>,
        /// `σ_S R`.
        pub sigma_spec_r: Opt<f32>,
        /// `σ_B R`.
        pub sigma_body_r: Opt<f32>,
        /// `thr_p`.
        pub ao_floor_ply: Opt<f32>,
        /// `thr_f`.
        pub ao_floor_fibre: Opt<f32>,
        /// Plies per yarn.
        pub plies: Opt<u32>,
        /// Fibres per ply.
        pub fibres: Opt<u32>,
        /// `k_p R`.
        pub ply_twist_r: Opt<f32>,
        /// `k_f R`.
        pub fibre_twist_r: Opt<f32>,
        /// Cross-section AO: `code` (KZP*24, default) or `geometric`.
        pub ao_model: Opt<String>,
        /// Fibre texture storage: `quantised` (default) or `f32`.
        pub texture_precision: Opt<String>,
    }
}
