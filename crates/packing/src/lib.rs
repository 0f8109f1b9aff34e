//! softdyn-packing: preparation of a dense static packing under a constant normal stress `P`
//! (`docs/model.md`, "Preparation"): random loose configuration ([`loose_configuration`]),
//! compaction by `P` alone (only the cell height moves), relaxation under the scene's real
//! parameters until static ([`prepare`]), and the packing's summary ([`summarize`]).
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod loose;
mod prepare;
mod summary;
mod tile;

pub use loose::{MIN_LOOSE_GAP, loose_configuration};
pub use prepare::{
    CHECK_EVERY, COMPACTION_CELL_TIME, COMPACTION_DAMPING, COMPACTION_DT_OVER_TM,
    COMPACTION_MAX_DT_OVER_TM, MEAN_GAP_MARGIN, Prepared, Progress, RELAXATION_MIN_TIME, Stage,
    compaction_dt_over_tm, max_mean_gap_over_h0, prepare,
};
pub use summary::{LOAD_BEARING_FRACTION, PackingSummary, summarize};
pub use tile::{MAX_COPIES, TileError, tile, without_continuation};
