//! Incremental renders, timed: the reference film (`scenes/reference.dope`, 240 frames) rendered cold,
//! rendered again unchanged (every frame's key computed and its file hashed, nothing drawn), and its
//! keys alone; a 1,000-frame film with one key edited (the frames in-between it redrawn, 99 of 1,000);
//! and `scenes/on_twos.dope` against the same film on ones (its `steps(n)` made `linear`).
//!
//! `cargo bench --bench incremental` — throughput lines read "items/s" = frames/s of the film.

use divan::counter::ItemsCount;
use divan::{Bencher, black_box};
use inbetween::export::{FramePattern, Output, PngCompression, Settings};
use inbetween::model::Sheet;
use inbetween::paint::Pass;
use inbetween::{batch, export, frame};
use std::path::Path;

fn main() {
    divan::main();
}

fn sheet(name: &str, text: &str) -> Sheet {
    let checked = inbetween::check(name, text);
    checked
        .sheet
        .unwrap_or_else(|| panic!("{name}: {:?}", checked.diagnostics))
}

fn scene_text(name: &str) -> String {
    let path = format!("{}/scenes/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(path).expect("the scene is readable")
}

fn reference() -> Sheet {
    sheet("scenes/reference.dope", &scene_text("reference.dope"))
}

/// Renders the whole film into `dir` with a manifest, as `inbetween render` does; returns what it did.
fn render_into(sheet: &Sheet, dir: &Path) -> batch::Stats {
    let pattern = FramePattern::parse(&format!("{}/f_####.png", dir.display())).expect("pattern");
    let job = batch::Job {
        sheet,
        frames: (0..sheet.film.frames).into(),
        pattern: &pattern,
        compression: PngCompression::Fast,
        threads: None,
        look: Default::default(),
        farm: batch::Farm {
            manifest: true,
            ..Default::default()
        },
    };
    batch::render(&job, &|_| {}).expect("render")
}

/// The reference film into an empty folder each sample: the cold render the others compare with.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn reference_cold(bencher: Bencher) {
    let sheet = reference();
    bencher
        .counter(ItemsCount::new(sheet.film.frames))
        .with_inputs(|| tempfile::tempdir().expect("temporary folder"))
        .bench_local_values(|dir| {
            let stats = render_into(&sheet, dir.path());
            assert_eq!(stats.skipped, 0);
            dir
        });
}

/// The reference film rendered again over its own unchanged frames: keys, manifest, file hashes.
#[divan::bench(sample_count = 10, sample_size = 1)]
fn reference_unchanged(bencher: Bencher) {
    let sheet = reference();
    let dir = tempfile::tempdir().expect("temporary folder");
    render_into(&sheet, dir.path());
    bencher.counter(ItemsCount::new(sheet.film.frames)).bench_local(|| {
        let stats = render_into(&sheet, dir.path());
        assert_eq!((stats.drawn, stats.skipped), (0, sheet.film.frames), "nothing drawn");
    });
}

/// Every frame's key alone, one thread: what computing keys adds to a cold render (which runs them
/// on every core).
#[divan::bench(sample_count = 10, sample_size = 1)]
fn reference_keys_one_thread(bencher: Bencher) {
    let sheet = reference();
    let output = Output::File {
        format: export::Format::Png,
        pass: Pass::Composite,
        settings: Settings::default(),
    };
    bencher.counter(ItemsCount::new(sheet.film.frames)).bench_local(|| {
        for n in 0..sheet.film.frames {
            black_box(export::frame_key(&sheet, &frame::frame(&sheet, n), output.clone()));
        }
    });
}

/// A 1,000-frame film (48 x 32), a dot moved by a key every 50 frames; `shift` moves the key of frame
/// 500 (tests/keys.rs checks the same film frame by frame).
fn long_film(shift: f64) -> Sheet {
    let mut text = String::from("film \"long\" {\n  size 480 x 320\n  frames 1000\n  background #ffffff\n}\n");
    for i in 0..20 {
        let x = 40.0 + (i % 10) as f64 * 40.0 + if i == 10 { shift } else { 0.0 };
        text.push_str(&format!(
            "drawing m{i} {{\n  stroke ({x}, 100) ({}, 200) width 12 color #203040\n}}\n",
            x + 20.0
        ));
    }
    text.push_str("drawing ground {\n  fill (0, 240) (480, 240) (480, 320) (0, 320) color #88aa66\n}\n");
    text.push_str("cel floor {\n  key 0 ground\n}\ncel dot level 1 {\n");
    for i in 0..20 {
        text.push_str(&format!("  key {} m{i}\n", i * 50));
    }
    text.push_str("}\n");
    sheet("long.dope", &text)
}

/// The 1,000-frame film rendered cold, for the edit below to compare with.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn long_film_cold(bencher: Bencher) {
    cold(bencher, long_film(0.0));
}

/// One key of the 1,000-frame film moved, rendered over the film before the edit: 99 frames drawn.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn long_film_one_key_edited(bencher: Bencher) {
    let (before, after) = (long_film(0.0), long_film(30.0));
    bencher
        .counter(ItemsCount::new(after.film.frames))
        .with_inputs(|| {
            let dir = tempfile::tempdir().expect("temporary folder");
            render_into(&before, dir.path());
            dir
        })
        .bench_local_values(|dir| {
            let stats = render_into(&after, dir.path());
            assert_eq!((stats.drawn, stats.skipped), (99, 901));
            dir
        });
}

fn on_ones_text() -> String {
    scene_text("on_twos.dope")
        .lines()
        .map(|l| match l.find("steps(") {
            Some(at) => format!("{}linear{}", &l[..at], &l[at + 8..]),
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The film rendered into an empty folder each sample.
fn cold(bencher: Bencher, film: Sheet) {
    bencher
        .counter(ItemsCount::new(film.film.frames))
        .with_inputs(|| tempfile::tempdir().expect("temporary folder"))
        .bench_local_values(|dir| {
            render_into(&film, dir.path());
            dir
        });
}

/// `scenes/on_twos.dope` cold: 83 frames, 42 drawn.
#[divan::bench(sample_count = 20, sample_size = 1)]
fn on_twos(bencher: Bencher) {
    cold(bencher, sheet("scenes/on_twos.dope", &scene_text("on_twos.dope")));
}

/// The same film on ones cold: 83 frames, 83 drawn.
#[divan::bench(sample_count = 20, sample_size = 1)]
fn on_ones(bencher: Bencher) {
    cold(bencher, sheet("on_ones.dope", &on_ones_text()));
}
