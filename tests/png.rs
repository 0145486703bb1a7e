//! PNG effort levels on the reference film: `best` is the smallest file (never larger than `default`,
//! whose settings it also tries), and every level decodes to the same pixels.

use inbetween::export::{PngCompression, encode_png, straight_rgba};
use inbetween::{frame, paint};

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
        best <= default && default <= fast,
        "fast {fast}, default {default}, best {best} bytes"
    );
}
