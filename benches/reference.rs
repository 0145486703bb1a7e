//! Benchmarks on the reference film (`scenes/reference.dope`, 1920 x 1080, 240 frames), reported as
//! frames per second: the whole film to PNG files (with and without skeleton control), and each stage
//! alone on one thread.
//!
//! `cargo bench` — throughput lines read "items/s" = frames/s.

use divan::counter::ItemsCount;
use divan::{Bencher, black_box};
use inbetween::export::{FramePattern, PngCompression};
use inbetween::model::Sheet;

use inbetween::{batch, export, frame, paint};

fn main() {
    divan::main();
}

fn reference_text() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/reference.dope");
    std::fs::read_to_string(path).expect("scenes/reference.dope is readable")
}

fn reference() -> Sheet {
    inbetween::check("scenes/reference.dope", &reference_text())
        .sheet
        .expect("the reference film is valid")
}

/// The same film with the tube's skeleton binding removed: a static tube.
fn reference_without_skeletons() -> Sheet {
    let text = reference_text().replace(" skeleton tube_rest control tube_motion", "");
    assert!(!text.contains("skeleton tube_rest control"), "the binding was removed");
    inbetween::check("scenes/reference.dope", &text)
        .sheet
        .expect("the film without skeletons is valid")
}

fn render_all(bencher: Bencher, sheet: Sheet) {
    render_as(bencher, sheet, "png", Default::default());
}

fn render_as(bencher: Bencher, sheet: Sheet, extension: &str, look: batch::Look) {
    let dir = tempfile::tempdir().expect("temporary folder");
    let pattern = FramePattern::parse(&format!("{}/ref_####.{extension}", dir.path().display())).expect("pattern");
    let frames = sheet.film.frames;
    bencher.counter(ItemsCount::new(frames)).bench_local(|| {
        let job = batch::Job {
            sheet: &sheet,
            frames: (0..frames).into(),
            pattern: &pattern,
            compression: PngCompression::Fast,
            threads: None,
            look: look.clone(),
            farm: Default::default(),
        };
        batch::render(&job, &|_| {}).expect("render")
    });
}

/// The whole film to OpenEXR (half floats, ZIP), all cores.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn film_to_exr_files(bencher: Bencher) {
    render_as(bencher, reference(), "exr", Default::default());
}

/// The hidden-line pass of the whole film to SVG (geometric hidden-line removal), all cores.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn film_lines_to_svg_files(bencher: Bencher) {
    let look = batch::Look {
        pass: inbetween::paint::Pass::Lines,
        ..Default::default()
    };
    render_as(bencher, reference(), "svg", look);
}

/// The whole film, every stage, written to PNG files with all cores (what `inbetween render` does).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn film_to_png_files(bencher: Bencher) {
    render_all(bencher, reference());
}

/// The same film without skeleton control (the tube static), to measure what skeletons cost.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn film_to_png_files_without_skeletons(bencher: Bencher) {
    render_all(bencher, reference_without_skeletons());
}

/// Evaluation alone (tween, skeleton, camera, compose) of every frame, one thread, without skeletons.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn evaluate_one_thread_without_skeletons(bencher: Bencher) {
    let sheet = reference_without_skeletons();
    let frames = sheet.film.frames;
    bencher.counter(ItemsCount::new(frames)).bench_local(|| {
        for n in 0..frames {
            black_box(frame::frame(&sheet, n));
        }
    });
}

/// Stage 1 alone: tween, skeleton, camera and compose of every frame, one thread.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn evaluate_one_thread(bencher: Bencher) {
    let sheet = reference();
    let frames = sheet.film.frames;
    bencher.counter(ItemsCount::new(frames)).bench_local(|| {
        for n in 0..frames {
            black_box(frame::frame(&sheet, n));
        }
    });
}

/// Stage 2 alone: rasterising every (pre-composed) frame, one thread.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn raster_one_thread(bencher: Bencher) {
    let sheet = reference();
    let frames: Vec<_> = (0..sheet.film.frames)
        .step_by(4)
        .map(|n| frame::frame(&sheet, n))
        .collect();
    bencher.counter(ItemsCount::new(frames.len())).bench_local(|| {
        for f in &frames {
            black_box(paint::raster(f));
        }
    });
}

/// Stage 3 alone: PNG encoding (fast) of rasterised frames, one thread.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn encode_png_one_thread(bencher: Bencher) {
    let sheet = reference();
    let pixmaps: Vec<_> = (0..sheet.film.frames)
        .step_by(24)
        .map(|n| batch::frame_pixmap(&sheet, n))
        .collect();
    let mut out = Vec::new();
    bencher.counter(ItemsCount::new(pixmaps.len())).bench_local(|| {
        for p in &pixmaps {
            out.clear();
            export::encode_png(p, PngCompression::Fast, &mut out).expect("encode");
            black_box(&out);
        }
    });
}
