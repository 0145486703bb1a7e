//! SVG output: the lines pass written as SVG has its hidden lines removed geometrically, and, drawn
//! again with resvg, matches the raster lines pass; composite SVG keeps plane order.

use std::path::Path;
use std::process::Command;

fn render(dir: &Path, scene: &str, args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .current_dir(dir)
        .arg("render")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(scene))
        .args(["-q"])
        .args(args)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Rasterises an SVG file with resvg to straight RGBA.
fn rasterise(svg: &Path) -> image::RgbaImage {
    let text = std::fs::read_to_string(svg).unwrap();
    let tree = resvg::usvg::Tree::from_str(&text, &resvg::usvg::Options::default()).expect("valid SVG");
    let size = tree.size().to_int_size();
    let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height()).unwrap();
    resvg::render(&tree, resvg::tiny_skia::Transform::identity(), &mut pixmap.as_mut());
    let mut img = image::RgbaImage::new(size.width(), size.height());
    for (dst, src) in img.pixels_mut().zip(pixmap.pixels()) {
        let c = src.demultiply();
        *dst = image::Rgba([c.red(), c.green(), c.blue(), c.alpha()]);
    }
    img
}

/// Pixels whose channels differ by more than `tolerance`, as a fraction of the frame.
fn differing(a: &image::RgbaImage, b: &image::RgbaImage, tolerance: u8) -> f64 {
    let n = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.0.iter().zip(q.0).any(|(x, y)| x.abs_diff(y) > tolerance))
        .count();
    n as f64 / f64::from(a.width() * a.height())
}

#[test]
fn the_svg_lines_pass_matches_the_raster_lines_pass() {
    let dir = tempfile::tempdir().unwrap();
    // two_cels: a card sliding over a house hides its lines; frame 9 has the card over the roof.
    for frame in ["9", "22"] {
        render(
            dir.path(),
            "two_cels.dope",
            &["--pass", "lines", "--frames", frame, "-o", "lines.svg"],
        );
        render(
            dir.path(),
            "two_cels.dope",
            &["--pass", "lines", "--frames", frame, "-o", "lines.png"],
        );
        let vector = rasterise(&dir.path().join("lines.svg"));
        let raster = image::open(dir.path().join("lines.png")).unwrap().to_rgba8();
        // Clipping a line geometrically and erasing it with anti-aliased paint differ only along the
        // edges of the hiding surfaces; everywhere else the two are the same picture.
        let share = differing(&vector, &raster, 24);
        println!(
            "frame {frame}: {:.3}% of pixels differ by more than 24 levels",
            share * 100.0
        );
        assert!(share < 0.004, "frame {frame}: {:.3}% of pixels differ", share * 100.0);
        let svg = std::fs::read_to_string(dir.path().join("lines.svg")).unwrap();
        assert!(!svg.contains("fill-rule"), "the lines pass has no surfaces");
    }
}

#[test]
fn hidden_segments_are_absent_from_the_svg() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("h.dope"),
        r#"film "h" { size 100 x 40 }
        drawing line { stroke (0,20) (100,20) width 2 color #000 }
        drawing card { fill (40,0) (60,0) (60,40) (40,40) color #f00 }
        cel below { key 0 line }
        cel above { key 0 card }"#,
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .current_dir(dir.path())
        .args(["render", "h.dope", "-q", "--pass", "lines", "-o", "h.svg"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(dir.path().join("h.svg")).unwrap();
    assert!(svg.contains("d=\"M0 20 L40 20\""), "{svg}");
    assert!(svg.contains("d=\"M60 20 L100 20\""), "{svg}");
    assert_eq!(svg.matches("<path").count(), 2, "{svg}");
}

#[test]
fn composite_svg_sequences_keep_plane_order() {
    let dir = tempfile::tempdir().unwrap();
    render(dir.path(), "two_cels.dope", &["--frames", "8..10", "-o", "c_####.svg"]);
    let svg = std::fs::read_to_string(dir.path().join("c_0009.svg")).unwrap();
    assert!(dir.path().join("c_0008.svg").exists());
    let house = svg.find("<g id=\"cel-house\"").expect("house group");
    let card = svg.find("<g id=\"cel-card\"").expect("card group");
    assert!(house < card, "the house (level 1) is drawn before the card (level 3)");
    let composite = rasterise(&dir.path().join("c_0009.svg"));
    render(dir.path(), "two_cels.dope", &["--frames", "9", "-o", "c.png"]);
    let png = image::open(dir.path().join("c.png")).unwrap().to_rgba8();
    assert!(
        differing(&composite, &png, 24) < 0.004,
        "the SVG composite draws the PNG's picture"
    );
}
