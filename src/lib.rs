//! Validation package: see tests/ and benches/.
