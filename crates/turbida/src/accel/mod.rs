//! Ray-tracing acceleration: a binned-SAH BVH over the primitives of all shapes.

mod bvh;
mod presplit;
mod tri4;

pub use bvh::{Aggregate, ClosestHit};
