//! Tests of the whole material: validation and toggles, scene-form overrides, the BYSDF at
//! resolved points, the white furnace, the known-albedo reference, fibre detail, per-yarn tints,
//! the multiple-scattering lobe, the per-vertex view terms, the per-hit contract and sampling on the closed unit square.

mod albedo_reference;
mod closed_square;
mod colour;
mod contract;
mod fibre_detail;
mod material;
mod multiple_scattering;
mod overrides;
mod resolved_bsdf;
mod tints;
mod view_terms;
mod white_furnace;
