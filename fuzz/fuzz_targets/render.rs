//! Scene bytes → parse → resolve → compose → raster (both backends) and hidden-line vectors, on a
//! canvas clamped to 48 × 48.
#![no_main]

#[path = "../../tests/common/fuzz_pipeline.rs"]
mod pipeline;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| pipeline::render(bytes));
