//! The boundaries of the space the particles live in, as opposed to the bodies in it (walls of
//! boundary particles, rigid walls): periodic axes ([`periodic`]) and symmetry planes
//! ([`symmetry`]).
//!
//! A periodic axis changes the metric, not the particles: the pair loops and the neighbour search
//! see the nearest image of each neighbour, and positions are wrapped into the box after each
//! drift. Nothing is copied, so every pair term, formulation and scheme that reads pairs through
//! [`crate::pair`] works unchanged.

pub mod periodic;
pub mod symmetry;

pub use periodic::Periodic;
pub use symmetry::Mirrors;
