//! Composite playback passes: the line image with hidden lines removed, the surface image, subsets of
//! cels with and without occlusion, and transparent output — all deterministic like the composite.

use std::process::Command;

/// A black line across the lower cel; above it a red square (paint) with a blue outline (ink).
const SCENE: &str = r#"film "p" { size 60 x 40 background #ffffff }
drawing line { stroke (0,20) (60,20) width 4 color #000000 }
drawing card { fill (20,5) (40,5) (40,35) (20,35) color #ff0000  stroke closed (20,5) (40,5) (40,35) (20,35) width 2 color #0000ff }
cel below level 0 { key 0 line }
cel above level 1 { key 0 card }
"#;

fn render(args: &[&str]) -> image::RgbaImage {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("p.dope"), SCENE).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .current_dir(dir.path())
        .args(["render", "p.dope", "-q", "-o", "f.png"])
        .args(args)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    image::open(dir.path().join("f.png")).unwrap().to_rgba8()
}

const WHITE: [u8; 4] = [255, 255, 255, 255];
const BLACK: [u8; 4] = [0, 0, 0, 255];
const RED: [u8; 4] = [255, 0, 0, 255];
const BLUE: [u8; 4] = [0, 0, 255, 255];

/// (line outside the card, line under the card, card inside off the line, card outline)
fn probe(img: &image::RgbaImage) -> [[u8; 4]; 4] {
    [
        img.get_pixel(8, 20).0,
        img.get_pixel(30, 20).0,
        img.get_pixel(30, 10).0,
        img.get_pixel(20, 12).0,
    ]
}

#[test]
fn the_composite_hides_by_plane_order() {
    assert_eq!(probe(&render(&[])), [BLACK, RED, RED, BLUE]);
}

#[test]
fn the_lines_pass_removes_hidden_lines() {
    // The card's paint still hides the line below it, but is not drawn itself.
    assert_eq!(probe(&render(&["--pass", "lines"])), [BLACK, WHITE, WHITE, BLUE]);
}

#[test]
fn the_surfaces_pass_keeps_paint_only() {
    let img = render(&["--pass", "surfaces"]);
    let [line, under, inside, outline] = probe(&img);
    assert_eq!([line, under, inside], [WHITE, RED, RED]);
    assert_ne!(outline, BLUE, "no ink");
}

#[test]
fn a_subset_of_cels_is_still_hidden_by_the_cels_above() {
    assert_eq!(probe(&render(&["--cels", "below"])), [BLACK, WHITE, WHITE, WHITE]);
    assert_eq!(
        probe(&render(&["--cels", "below", "--no-occlusion"])),
        [BLACK, BLACK, WHITE, WHITE]
    );
    assert_eq!(probe(&render(&["--cels", "above"])), [WHITE, RED, RED, BLUE]);
}

#[test]
fn transparent_renders_with_straight_alpha() {
    let img = render(&["--transparent"]);
    assert_eq!(img.get_pixel(2, 2).0[3], 0, "no background");
    assert_eq!(probe(&img)[..3], [BLACK, RED, RED]);
    let lines = render(&["--transparent", "--pass", "lines"]);
    assert_eq!(lines.get_pixel(30, 20).0[3], 0, "hidden line erased to transparent");
    assert_eq!(lines.get_pixel(8, 20).0, BLACK);
}

#[test]
fn unknown_cels_are_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("p.dope"), SCENE).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .current_dir(dir.path())
        .args(["render", "p.dope", "-o", "f.png", "--cels", "belo"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("there is no cel named `belo`; the cels are `below`, `above`"),
        "{err}"
    );
    assert!(!dir.path().join("f.png").exists());
}
