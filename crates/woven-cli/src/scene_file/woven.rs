//! `[material.<name>]` of kind `woven` as written: the scene-level keys, which say where the
//! weave comes from and how it tiles the mesh. The model's own parameters are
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
    }
}
