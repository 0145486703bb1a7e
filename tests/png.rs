//! PNG effort levels on the reference film: `best` is the smallest file (never larger than `default`,
//! whose settings it also tries), and every level decodes to the same pixels; `fast` on every scene's
//! verified frames: what the png crate and zlib-rs read back, and its size against `default`'s.

use inbetween::export::{PngCompression, encode_png, encode_png_rgb, straight_rgba};
use inbetween::paint::Raster;
use inbetween::{batch, frame, paint};

#[test]
fn best_is_never_larger_than_default_on_the_reference_film() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/reference.dope")).unwrap();
    let sheet = inbetween::check("scenes/reference.dope", &text)
        .sheet
        .expect("the reference film is valid");
    let pixmap = paint::raster(&frame::frame(&sheet, 72));
    let mut straight = Vec::new();
    straight_rgba(&pixmap, &mut straight);
    let size = |c: PngCompression| {
        let mut out = Vec::new();
        encode_png(&pixmap, c, &mut out).unwrap();
        let decoded = image::load_from_memory(&out).unwrap().to_rgba8();
        assert!(decoded.as_raw() == &straight, "{c:?} decodes to the frame's pixels");
        out.len()
    };
    let (fast, default, best) = (
        size(PngCompression::Fast),
        size(PngCompression::Default),
        size(PngCompression::Best),
    );
    assert!(
        best <= default && best <= fast,
        "fast {fast}, default {default}, best {best} bytes"
    );
}

/// The zlib stream of a PNG file's IDAT chunks, inflated by zlib-rs (which checks its Adler-32).
fn inflate_idat(png: &[u8], len: usize) -> Vec<u8> {
    let (mut at, mut zlib) = (8, Vec::new());
    while at + 12 <= png.len() {
        let n = u32::from_be_bytes(png[at..at + 4].try_into().unwrap()) as usize;
        if &png[at + 4..at + 8] == b"IDAT" {
            zlib.extend_from_slice(&png[at + 8..at + 8 + n]);
        }
        at += 12 + n;
    }
    let mut out = vec![0; len + 16];
    let (got, rc) = zlib_rs::decompress_slice(&mut out, &zlib, zlib_rs::InflateConfig::default());
    assert_eq!(rc, zlib_rs::ReturnCode::Ok, "zlib-rs inflates the IDAT stream");
    got.to_vec()
}

/// The most a scene's `fast` files may weigh against its `default` files (the verified frames
/// together): issue 27's bound. `fast` codes each row with `Sub`, `Up` or `Paeth` from runs of equal
/// pixels, so a row that is the row above is a few bytes, and finds the repeats rows back that
/// `default`'s zlib 6 finds (a slanted edge's anti-aliasing, again every few rows) by matching runs
/// far back; the worst scene is about 1.06. README's Output section gives the measured figures.
const FAST_OVER_DEFAULT: f64 = 1.10;

/// Every scene's verified frames at `fast`, as `render` writes them (RGB over an opaque background):
/// the png crate decodes each to the frame's pixels, zlib-rs inflates its stream (Adler-32 checked),
/// and the scene's files weigh at most [`FAST_OVER_DEFAULT`] times `default`'s.
#[test]
fn fast_files_of_every_scene_decode_and_stay_near_defaults_size() {
    let mut scenes = 0;
    let mut report = Vec::new();
    for entry in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes"))
        .unwrap()
        .flatten()
    {
        let path = entry.path();
        if path.extension().is_none_or(|e| e != "dope") {
            continue;
        }
        let checked = inbetween::check_file(&inbetween::FileLoader, &path).expect("readable");
        let sheet = checked.sheet.expect("every scene is valid");
        let (mut fast, mut default) = (0, 0);
        for &n in &sheet.film.verify {
            let pixmap = batch::frame_pixmap(&sheet, n, Raster::Vello);
            let opaque = sheet.film.background.is_some_and(|c| c.a >= 1.0);
            let size = |c: PngCompression| {
                let mut out = Vec::new();
                if opaque {
                    encode_png_rgb(&pixmap, c, &mut out).unwrap();
                } else {
                    encode_png(&pixmap, c, &mut out).unwrap();
                }
                out
            };
            let file = size(PngCompression::Fast);
            let mut straight = Vec::new();
            straight_rgba(&pixmap, &mut straight);
            let decoded = image::load_from_memory(&file).unwrap().to_rgba8();
            assert!(
                decoded.as_raw() == &straight,
                "{} frame {n}: fast decodes",
                path.display()
            );
            let (w, h) = (pixmap.width() as usize, pixmap.height() as usize);
            let rows = inflate_idat(&file, h * (1 + w * if opaque { 3 } else { 4 }));
            assert_eq!(
                rows.len(),
                h * (1 + w * if opaque { 3 } else { 4 }),
                "{}",
                path.display()
            );
            fast += file.len();
            default += size(PngCompression::Default).len();
        }
        let ratio = fast as f64 / default as f64;
        report.push(format!(
            "{}: fast {fast}, default {default} bytes, {ratio:.3}",
            path.display()
        ));
        assert!(ratio <= FAST_OVER_DEFAULT, "{}", report.join("\n"));
        scenes += 1;
    }
    println!("{}", report.join("\n"));
    assert!(scenes >= 15, "every scene ({scenes})");
}
