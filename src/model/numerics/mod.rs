//! The numerical building blocks, free of physics: symmetric banded matrices and their LDLᵀ
//! ([`banded`]), the small pivoted banded LU of the per-step axle system ([`banded_lu`]), and
//! Newmark's average-acceleration scheme in increment form ([`newmark`]).

pub mod avx;
pub mod banded;
pub mod banded_lu;
pub mod newmark;
