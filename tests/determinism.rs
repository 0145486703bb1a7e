//! The same scene gives byte-identical files for any thread count and on every run.

use inbetween::batch;
use inbetween::export::{FramePattern, PngCompression};
use inbetween::paint::Raster;
use std::path::Path;

fn render_to(dir: &Path, threads: usize, raster: Raster) -> Vec<(String, Vec<u8>)> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/reference.dope");
    let text = std::fs::read_to_string(path).expect("reference scene");
    let sheet = inbetween::check("scenes/reference.dope", &text)
        .sheet
        .expect("valid reference scene");
    let pattern = FramePattern::parse(&format!("{}/f_####.png", dir.display())).expect("pattern");
    let job = batch::Job {
        sheet: &sheet,
        // Around the middle key: in-betweens under a moving, rotating, zooming camera.
        frames: (110..126).into(),
        pattern: &pattern,
        compression: PngCompression::Fast,
        threads: Some(threads),
        look: batch::Look {
            raster,
            ..Default::default()
        },
        farm: Default::default(),
    };
    let stats = batch::render(&job, &|_| {}).expect("render");
    assert_eq!(stats.frames, 16);
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .expect("output folder")
        .map(|e| {
            let p = e.expect("entry").path();
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).expect("read frame"),
            )
        })
        .collect();
    files.sort();
    files
}

#[test]
fn one_and_four_threads_write_the_same_bytes() {
    same_bytes_for_any_thread_count(Raster::TinySkia);
}

#[test]
fn one_and_four_threads_write_the_same_bytes_with_vello() {
    same_bytes_for_any_thread_count(Raster::Vello);
}

fn same_bytes_for_any_thread_count(raster: Raster) {
    let (a, b, c) = (
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
    );
    let one = render_to(a.path(), 1, raster);
    let four = render_to(b.path(), 4, raster);
    let again = render_to(c.path(), 4, raster);
    assert_eq!(one.len(), 16);
    assert!(
        one.iter()
            .all(|(name, _)| name.starts_with("f_0") && name.ends_with(".png")),
        "no stray .part files"
    );
    assert!(one == four, "1 and 4 threads differ");
    assert!(four == again, "two runs differ");
}

#[test]
fn passes_and_subsets_are_deterministic_too() {
    for raster in [Raster::TinySkia, Raster::Vello] {
        passes_and_subsets_deterministic(raster);
    }
}

fn passes_and_subsets_deterministic(raster: Raster) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/two_cels.dope");
    let text = std::fs::read_to_string(path).expect("two_cels scene");
    let sheet = inbetween::check("scenes/two_cels.dope", &text)
        .sheet
        .expect("valid scene");
    let render = |threads: usize| {
        let dir = tempfile::tempdir().unwrap();
        let pattern = FramePattern::parse(&format!("{}/f_####.png", dir.path().display())).expect("pattern");
        let job = batch::Job {
            sheet: &sheet,
            frames: (0..sheet.film.frames).into(),
            pattern: &pattern,
            compression: PngCompression::Fast,
            threads: Some(threads),
            look: batch::Look {
                pass: inbetween::paint::Pass::Lines,
                cels: Some(vec![0]),
                transparent: true,
                raster,
                ..Default::default()
            },
            farm: Default::default(),
        };
        batch::render(&job, &|_| {}).expect("render");
        let files: Vec<Vec<u8>> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .map(|p| std::fs::read(p).unwrap())
            .collect();
        files
    };
    let (one, four) = (render(1), render(4));
    assert_eq!(one.len(), sheet.film.frames as usize);
    assert!(
        one == four,
        "{raster:?}: lines pass of a subset differs between 1 and 4 threads"
    );
}
