//! Scene bytes → the parser alone (and the formatter, which walks the same tokens).
#![no_main]

#[path = "../../tests/common/fuzz_pipeline.rs"]
mod pipeline;

libfuzzer_sys::fuzz_target!(|bytes: &[u8]| pipeline::parse(bytes));
