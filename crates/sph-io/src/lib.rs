//! The files of a run, shared by the `sph` command, the Python module and the studies: HDF5
//! snapshots ([`snapshot`]) and what a solver state puts in them ([`contents`]), the XDMF index
//! that ParaView opens ([`xdmf`]), the restart folder ([`restart`]) and `history.csv`
//! ([`history`]), and the CSV tables of the studies ([`table`]). It defines each layout once, so
//! that every writer and reader agrees on it.
#![deny(missing_docs)]

pub mod contents;
mod global_heap;
pub mod history;
pub mod inputs;
pub mod mirror;
pub mod restart;
pub mod snapshot;
pub mod table;
pub mod xdmf;
