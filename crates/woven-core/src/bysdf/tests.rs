//! Tests of the BYSDF: each lobe alone and the combination through the BSDF harness, the
//! energy of the specular pair, and properties over random parameters.

mod lobes;
mod pair_energy;
mod properties;
