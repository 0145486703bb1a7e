//! The pipeline a fuzz input goes through, shared by the cargo-fuzz targets (`fuzz/`) and the
//! regression test that replays what they found (`tests/robustness.rs`, `tests/fuzz/`): so a crash
//! kept as a regression scene runs exactly the code that crashed.

use std::path::Path;

/// The largest canvas an input may ask for here: the raster's cost is the canvas's, not the scene's,
/// and a fuzzer must spend its time on the scene.
const MAX_SIDE: u32 = 48;

/// Parses bytes as a scene (syntax only): diagnostics must render.
#[allow(dead_code)] // each fuzz target uses one of the two
pub fn parse(bytes: &[u8]) {
    let Ok(text) = std::str::from_utf8(bytes) else {
        return;
    };
    let mut sources = inbetween::diag::Sources::new();
    let file = sources.add("fuzz.dope", text);
    let (_, diagnostics) = inbetween::syntax::parse_partial(file, text);
    let _ = sources.render(&diagnostics, false);
    let _ = inbetween::syntax::format(file, text);
}

/// Checks bytes as a scene file end to end; with a sheet, composes its first, middle and last frames
/// and rasterises each with both backends on a canvas clamped to [`MAX_SIDE`], and draws its
/// hidden-line vectors.
#[allow(dead_code)] // each fuzz target uses one of the two
pub fn render(bytes: &[u8]) {
    let mut loader = inbetween::MemoryLoader::default();
    loader.files.insert("fuzz.dope".into(), bytes.to_vec());
    let checked = inbetween::check_file(&loader, Path::new("fuzz.dope")).expect("the memory loader holds the file");
    let _ = checked.sources.render(&checked.diagnostics, false);
    let Some(mut sheet) = checked.sheet else {
        return;
    };
    sheet.film.width = sheet.film.width.min(MAX_SIDE);
    sheet.film.height = sheet.film.height.min(MAX_SIDE);
    let last = sheet.film.frames.saturating_sub(1);
    for n in [0, last / 2, last] {
        let frame = inbetween::frame::frame(&sheet, n);
        for backend in [inbetween::paint::Raster::TinySkia, inbetween::paint::Raster::Vello] {
            let _ = inbetween::paint::raster_with(&frame, inbetween::paint::Pass::Composite, backend);
        }
        let _ = inbetween::paint::vector::visible_lines(&frame);
    }
}
