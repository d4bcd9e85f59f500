//! Ray-tracing acceleration: a binned-SAH BVH over the primitives of all shapes.

mod bvh;

pub use bvh::{Aggregate, ClosestHit};
