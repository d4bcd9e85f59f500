//! Ray-tracing acceleration: a binned-SAH BVH over the primitives of all shapes.

mod bvh;
mod presplit;
mod segment;
mod tri4;

pub use bvh::{Aggregate, ClosestHit};
pub use segment::{SEGMENT_HITS, SegmentHits};
