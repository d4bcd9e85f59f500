//! Lorenz–Mie theory: our own solver for one sphere ([`solver`]) and its integration over
//! particle size distributions into bulk coefficients and tabulated phase functions
//! ([`size_distribution`]). Dev-only reference values come from miepython
//! (`miepython_reference.py`, not needed at run time).

mod complex;
pub mod size_distribution;
pub mod solver;

pub use complex::Complex64;
pub use size_distribution::{BulkMie, SizeDistribution, bulk_mie};
pub use solver::{MieEfficiencies, MieSolution, solve};
