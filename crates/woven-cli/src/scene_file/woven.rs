//! `[material.<name>]` of kind `woven` as written: the scene-level keys, which say where the
//! weave comes from and how it tiles the mesh (`repeat` per UV unit, or a physical `density` or
//! `spacing` fitted to each shape). The model's own parameters are
//! woven-core's `WovenOverrides`; the two share the material's table.

use toml::Spanned;

use super::{Opt, PatternDesc, descs};

descs! {
    /// `kind = "woven"`: where the weave comes from.
    pub struct WovenDesc {
        /// Named parameter set to start from (`cotton_plain`, `silk_satin`, `polyester_twill`,
        /// `denim_twill`); the model parameters given override it.
        pub preset: Opt<String>,
        /// The pattern (required unless `preset` is given).
        pub pattern: Option<Spanned<PatternDesc>>,
        /// Pattern tiles per UV unit `[u, v]`, each in `(0, 1e6]`; default `[1, 1]`.
        pub repeat: Opt<[f32; 2]>,
        /// Yarn density as a textile is specified, instead of `repeat`: warp ends and weft
        /// picks per length, fitted to each shape's UV layout.
        pub density: Option<Spanned<DensityDesc>>,
        /// Yarn spacing `[warp, weft]` in scene length units, instead of `repeat` (the centre
        /// distance of neighbouring warps, of neighbouring wefts).
        pub spacing: Opt<[f32; 2]>,
    }

    /// `density = { ends = 30, picks = 26, per = "cm" }`.
    pub struct DensityDesc {
        /// Warp ends per `per` (warps run along U, so they are counted along V).
        pub ends: Opt<f32>,
        /// Weft picks per `per` (counted along U).
        pub picks: Opt<f32>,
        /// The length the counts are per: `mm`, `cm` (default), `m`, `in`.
        pub per: Opt<String>,
    }
}
