//! `pattern = { ... }` of a woven material, as written.

use super::{Opt, descs};

descs! {
    /// The pattern of a woven material (`pattern = { ... }`).
    pub struct PatternDesc {
        /// A named weave (`twill2/2`, `satin8`, ...).
        pub name: Opt<String>,
        /// Preset generator: `plain`, `basket`, `twill`, `satin`.
        pub preset: Opt<String>,
        /// Basket size / satin harnesses.
        pub n: Opt<u32>,
        /// Twill up count.
        pub up: Opt<u32>,
        /// Twill down count.
        pub down: Opt<u32>,
        /// Twill / satin move.
        #[serde(rename = "move")]
        pub shift: Opt<u32>,
        /// `warp` or `weft` face.
        pub face: Opt<String>,
        /// Inline rows.
        pub rows: Opt<Vec<String>>,
        /// Text pattern file.
        pub file: Opt<String>,
        /// WIF file.
        pub wif: Opt<String>,
        /// Picture file.
        pub image: Opt<String>,
        /// Picture: class weaves, darkest first.
        pub fill: Opt<Vec<String>>,
        /// Picture: float cap.
        pub max_float: Opt<u32>,
        /// Picture: pattern size `[rows, cols]`.
        pub size: Opt<[u32; 2]>,
        /// Picture: row 0 becomes the last warp.
        pub upright: Opt<bool>,
        /// Swap rows and columns.
        pub transpose: Opt<bool>,
        /// Invert every cell.
        pub invert: Opt<bool>,
        /// Use the WIF colour tables for the yarn colours.
        pub wif_colours: Opt<bool>,
    }
}
