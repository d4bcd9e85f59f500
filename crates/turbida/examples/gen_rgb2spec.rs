//! Fit the Jakob–Hanika sRGB coefficient table and write `crates/turbida/data/rgb2spec_srgb.bin`.
//!
//! `cargo run -p turbida --example gen_rgb2spec --profile test [-- RES]` (default 64).

use std::time::Instant;
use turbida::spectrum::rgb2spec_fit::fit_srgb_table;

fn main() {
    let res: usize = std::env::args()
        .nth(1)
        .map_or(64, |s| s.parse().expect("RES: an integer"));
    let t0 = Instant::now();
    let table = fit_srgb_table(res);
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/rgb2spec_srgb.bin");
    std::fs::write(path, table.to_bytes()).expect("write table");
    println!(
        "fitted res {res} in {:.1} s -> {path}",
        t0.elapsed().as_secs_f64()
    );
}
