//! Unidirectional path tracing with next-event estimation and multiple importance sampling
//! (power heuristic), Russian roulette, null events (capped) and shadow rays that pass null
//! surfaces.

mod path;
mod primary;
mod shadow;
mod state;
mod vertex;

pub(crate) use path::li;
pub(crate) use primary::Primary;
pub(crate) use state::{Counters, PathOptions};
