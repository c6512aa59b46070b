//! Tests of the whole material: validation and toggles, scene-form overrides, the BYSDF at
//! resolved points, the white furnace, fibre detail, per-yarn tints and the per-vertex view
//! terms.

mod fibre_detail;
mod material;
mod overrides;
mod resolved_bsdf;
mod tints;
mod view_terms;
mod white_furnace;
