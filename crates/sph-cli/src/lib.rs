//! The `sph` command's library: running a case into its output directory (snapshots, XDMF
//! index, history, restart folder, all written through `sph-io`) and continuing it from there.
#![deny(missing_docs)]

#[cfg(feature = "mpi")]
pub mod distributed;
pub mod format;
pub mod log;
pub mod memory;
pub mod plot;
#[cfg(feature = "mpi")]
pub mod rank_scaling;
pub mod run;
