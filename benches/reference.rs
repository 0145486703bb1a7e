//! Benchmarks on the reference film (`scenes/reference.dope`, 1920 x 1080, 240 frames), reported as
//! frames per second: the whole film to PNG files (with and without skeleton control, with each
//! rasteriser: vello, the default, and tiny-skia), and each stage alone on one thread: raster per
//! backend on the sparse reference frames (27 strokes) and on a dense frame (the reference geometry
//! repeated 75 times: 2,025 strokes), EXR encoding per compression; a frame's evaluation and the
//! skeleton's pose alone with the tube's control sequence by `positions` and by `joints`.
//!
//! `cargo bench` — throughput lines read "items/s" = frames/s.

use divan::counter::ItemsCount;
use divan::{Bencher, black_box};
use inbetween::export::{FramePattern, PngCompression};
use inbetween::model::Sheet;

use inbetween::paint::Raster;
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

/// Renders the whole film into an empty folder each sample, as a fresh render does (made before and
/// removed after the timed part): writing over the frames of an earlier render also pays for the
/// file system freeing the old files, about a quarter of the PNG film's time on this machine's ext4.
fn render_as(bencher: Bencher, sheet: Sheet, extension: &str, look: batch::Look) {
    let frames = sheet.film.frames;
    bencher
        .counter(ItemsCount::new(frames))
        .with_inputs(|| tempfile::tempdir().expect("temporary folder"))
        .bench_local_values(|dir| {
            let pattern =
                FramePattern::parse(&format!("{}/ref_####.{extension}", dir.path().display())).expect("pattern");
            let job = batch::Job {
                sheet: &sheet,
                frames: (0..frames).into(),
                pattern: &pattern,
                compression: PngCompression::Fast,
                threads: None,
                look: look.clone(),
                farm: Default::default(),
            };
            batch::render(&job, &|_| {}).expect("render");
            dir
        });
}

/// The whole film to OpenEXR (half floats, ZIP), all cores.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn film_to_exr_files(bencher: Bencher) {
    render_as(bencher, reference(), "exr", Default::default());
}

/// The whole film to OpenEXR with `--layers` (the composite, the lines and surfaces passes and one
/// layer per cel), all cores: what the layers cost over `film_to_exr_files`.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn film_to_exr_files_with_layers(bencher: Bencher) {
    let look = batch::Look {
        layers: export::Layers::all(&reference()),
        ..Default::default()
    };
    render_as(bencher, reference(), "exr", look);
}

/// The whole film to OpenEXR with `--layers lines` (the lines pass alone, which holds 93 % of the
/// composite's runs), all cores: a layer costs about what its runs cost, so this is about
/// `film_to_exr_files`, and `--layers` all six images' runs.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn film_to_exr_files_lines_layer_only(bencher: Bencher) {
    let look = batch::Look {
        layers: export::Layers::parse("lines", &reference()).expect("a layer"),
        ..Default::default()
    };
    render_as(bencher, reference(), "exr", look);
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

/// The whole film, every stage, written to PNG files with all cores (what `inbetween render` does,
/// with vello, the default rasteriser).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn film_to_png_files(bencher: Bencher) {
    render_all(bencher, reference());
}

/// The whole film to PNG files with all cores, rasterised by tiny-skia (`--raster tiny-skia`).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn film_to_png_files_tiny_skia(bencher: Bencher) {
    let look = batch::Look {
        raster: Raster::TinySkia,
        ..Default::default()
    };
    render_as(bencher, reference(), "png", look);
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

/// The reference film with its tube's control sequence in-betweened by `word` (`positions`, the
/// film's own, or `joints`).
fn reference_by(word: &str) -> Sheet {
    let text = reference_text().replace("\ncontrol tube_motion {", &format!("\ncontrol tube_motion {word} {{"));
    assert!(
        text.contains(&format!("control tube_motion {word}")),
        "the word was written"
    );
    inbetween::check("scenes/reference.dope", &text)
        .sheet
        .expect("the film is valid either way")
}

/// Stage 1 alone (tween, skeleton, camera, compose) of every frame, one thread, the tube's control
/// sequence in-betweened by positions and by joints: what `joints` costs a frame's evaluation.
#[divan::bench(sample_count = 5, sample_size = 1, args = ["positions", "joints"])]
fn evaluate_one_thread_by(bencher: Bencher, word: &str) {
    let sheet = reference_by(word);
    let frames = sheet.film.frames;
    bencher.counter(ItemsCount::new(frames)).bench_local(|| {
        for n in 0..frames {
            black_box(frame::frame(&sheet, n));
        }
    });
}

/// The tube's skeleton alone at every frame (its control sequence's pose), by positions and by joints.
#[divan::bench(sample_count = 20, args = ["positions", "joints"])]
fn control_pose_by(bencher: Bencher, word: &str) {
    let sheet = reference_by(word);
    let control = sheet
        .controls
        .iter()
        .find(|c| c.name == "tube_motion")
        .expect("the tube's control sequence");
    let frames = sheet.film.frames;
    bencher.counter(ItemsCount::new(frames)).bench_local(|| {
        for n in 0..frames {
            black_box(control.pose_at(f64::from(n)));
        }
    });
}

/// Every fourth frame of the reference film, composed.
fn sparse_frames() -> Vec<frame::Frame> {
    let sheet = reference();
    (0..sheet.film.frames)
        .step_by(4)
        .map(|n| frame::frame(&sheet, n))
        .collect()
}

/// A dense frame: the reference film's middle key frame with its planes repeated 75 times (2,025
/// strokes), each copy shifted on a grid and staying in the frame.
fn dense_frame() -> frame::Frame {
    let mut f = frame::frame(&reference(), 120);
    let planes = std::mem::take(&mut f.planes);
    for i in 0..75 {
        let shift = glam::DVec2::new(f64::from(i % 15) * 24.0 - 168.0, f64::from(i / 15) * 30.0 - 60.0);
        for plane in &planes {
            let mut p = plane.clone();
            p.skeleton = None;
            p.strokes
                .iter_mut()
                .flat_map(|s| s.points.iter_mut())
                .for_each(|q| *q += shift);
            p.fills
                .iter_mut()
                .flat_map(|s| s.points.iter_mut())
                .for_each(|q| *q += shift);
            f.planes.push(p);
        }
    }
    let strokes: usize = f.planes.iter().map(|p| p.strokes.len()).sum();
    assert!(strokes >= 2000, "{strokes} strokes");
    f
}

fn raster_frames(bencher: Bencher, frames: &[frame::Frame], raster: Raster) {
    bencher.counter(ItemsCount::new(frames.len())).bench_local(|| {
        for f in frames {
            black_box(paint::raster_with(f, paint::Pass::Composite, raster));
        }
    });
}

/// Stage 2 alone: rasterising every fourth (pre-composed) frame, one thread, tiny-skia.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn raster_one_thread(bencher: Bencher) {
    raster_frames(bencher, &sparse_frames(), Raster::TinySkia);
}

/// The same with vello_cpu.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn raster_one_thread_vello(bencher: Bencher) {
    raster_frames(bencher, &sparse_frames(), Raster::Vello);
}

/// A dense frame (2,025 strokes), one thread, tiny-skia.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn raster_dense_frame(bencher: Bencher) {
    raster_frames(bencher, &[dense_frame()], Raster::TinySkia);
}

/// A dense frame (2,025 strokes), one thread, vello_cpu.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn raster_dense_frame_vello(bencher: Bencher) {
    raster_frames(bencher, &[dense_frame()], Raster::Vello);
}

/// Stage 3 alone: PNG encoding (fast) of rasterised frames, one thread, as RGB: what a render of the
/// opaque reference film writes.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn encode_png_one_thread(bencher: Bencher) {
    let sheet = reference();
    let pixmaps: Vec<_> = (0..sheet.film.frames)
        .step_by(24)
        .map(|n| batch::frame_pixmap(&sheet, n, Default::default()))
        .collect();
    let mut out = Vec::new();
    bencher.counter(ItemsCount::new(pixmaps.len())).bench_local(|| {
        for p in &pixmaps {
            out.clear();
            export::encode_png_rgb(p, PngCompression::Fast, &mut out).expect("encode");
            black_box(&out);
        }
    });
}

/// EXR encoding (half floats, one layer) of rasterised frames, one thread, per compression.
#[divan::bench(
    sample_count = 3,
    sample_size = 1,
    args = ["none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a"]
)]
fn encode_exr_one_thread(bencher: Bencher, compression: &str) {
    use export::ExrCompression as C;
    let compression = match compression {
        "none" => C::None,
        "rle" => C::Rle,
        "zips" => C::Zips,
        "zip" => C::Zip,
        "piz" => C::Piz,
        "pxr24" => C::Pxr24,
        "b44" => C::B44,
        _ => C::B44a,
    };
    let sheet = reference();
    let pixmaps: Vec<_> = (0..sheet.film.frames)
        .step_by(60)
        .map(|n| batch::frame_pixmap(&sheet, n, Default::default()))
        .collect();
    bencher.counter(ItemsCount::new(pixmaps.len())).bench_local(|| {
        for (n, p) in pixmaps.iter().enumerate() {
            let layers = [export::ExrLayer::of("", p)];
            black_box(export::encode_exr_with(&layers, 24.0, n as u32, false, compression).expect("encode"));
        }
    });
}

/// `check` on huge scenes must stay near-linear: 100,000 cels, 100,000 unused drawings (a warning
/// each, rendered as the CLI prints them), 300 errors on one line.
#[divan::bench_group(sample_count = 3)]
mod check_at_scale {
    use divan::black_box;

    fn header() -> String {
        "film \"t\" { size 64 x 64 frames 10 }\ndrawing a { stroke (0,0) (1,1) }\n".to_string()
    }

    /// The header and `n` cels, each keying the one drawing.
    pub fn cels(n: usize) -> String {
        let mut text = header();
        for i in 0..n {
            text.push_str(&format!("cel c{i} {{ key 0 a }}\n"));
        }
        text
    }

    #[divan::bench]
    fn cels_100k(bencher: divan::Bencher) {
        let text = cels(100_000);
        bencher.bench(|| black_box(inbetween::check("many.dope", &text).sheet.is_some()));
    }

    #[divan::bench]
    fn unused_drawings_100k_rendered(bencher: divan::Bencher) {
        let mut text = header() + "cel c { key 0 a }\n";
        for i in 0..100_000 {
            text.push_str(&format!("drawing d{i} {{ stroke (0,0) (1,1) }}\n"));
        }
        bencher.bench(|| {
            let checked = inbetween::check("many.dope", &text);
            black_box(checked.sources.render(&checked.diagnostics, false).len())
        });
    }

    #[divan::bench]
    fn errors_300_on_one_line_rendered(bencher: divan::Bencher) {
        let keys: Vec<&str> = std::iter::repeat_n("key 5 a", 301).collect();
        let text = header() + &format!("cel c {{ {} }}\n", keys.join(" "));
        bencher.bench(|| {
            let checked = inbetween::check("errors.dope", &text);
            black_box(checked.sources.render(&checked.diagnostics, false).len())
        });
    }
}

/// What the language server does on each edit of a big scene, against `check` alone: an 8,000-cel scene
/// (`check_at_scale`'s builder) checked, then indexed by `ide::Analysis::new` (definitions, uses, outline
/// and hover text). The edit (`check_and_index`) must stay under 1.2 times `check`, and grow linearly
/// (`index` on 8,000 and 16,000 cels).
#[divan::bench_group(sample_count = 5)]
mod analysis_at_scale {
    use divan::black_box;

    #[divan::bench(args = [8_000, 16_000])]
    fn check(bencher: divan::Bencher, n: usize) {
        let text = super::check_at_scale::cels(n);
        bencher.bench(|| black_box(inbetween::check("many.dope", &text).sheet.is_some()));
    }

    #[divan::bench(args = [8_000, 16_000])]
    fn index(bencher: divan::Bencher, n: usize) {
        let checked = inbetween::check("many.dope", &super::check_at_scale::cels(n));
        bencher.bench(|| black_box(inbetween::ide::Analysis::new(&checked.ast, checked.sheet.as_ref())));
    }

    #[divan::bench(args = [8_000, 16_000])]
    fn check_and_index(bencher: divan::Bencher, n: usize) {
        let text = super::check_at_scale::cels(n);
        bencher.bench(|| {
            let checked = inbetween::check("many.dope", &text);
            black_box(inbetween::ide::Analysis::new(&checked.ast, checked.sheet.as_ref()))
        });
    }
}
