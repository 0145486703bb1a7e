//! Artwork in: drawings imported from SVG, `include`d files, paths kept inside the scene's folder
//! (`--allow-path` to widen it), and `inbetween new`. Diagnostics of each error class are snapshots in
//! `tests/bad/` (artwork_*, include_*) and `tests/warn/artwork_lossy.dope`.

use inbetween::{Checked, FileLoader, model::Drawing};
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_inbetween"))
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, text).unwrap();
    path
}

fn check(path: &Path) -> Checked {
    inbetween::check_file(&FileLoader, path).unwrap()
}

fn rendered(c: &Checked) -> String {
    c.sources.render(&c.diagnostics, false)
}

fn drawing<'a>(c: &'a Checked, cel: &str, key: usize) -> &'a Drawing {
    let sheet = c.sheet.as_ref().unwrap_or_else(|| panic!("{}", rendered(c)));
    &sheet.cels.iter().find(|x| x.name == cel).unwrap().keys[key]
        .pose
        .drawing
}

const HEADER: &str = "film \"t\" {\n  size 200 x 100\n  frames 4\n}\n";

/// One layer, labelled in Inkscape, with a circle (a filled and stroked curve), a polyline and a
/// group transform under a viewBox that doubles every coordinate.
const SVG: &str = r##"<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"
     width="200" height="100" viewBox="0 0 100 50">
  <g id="layer1" inkscape:label="pose_a" inkscape:groupmode="layer">
    <circle id="head" cx="20" cy="20" r="10" fill="#ff0000" fill-opacity="0.5" stroke="#0000ff" stroke-width="2"/>
    <g transform="translate(10 5)">
      <polyline id="arm" points="0,0 10,0 10,10" fill="none" stroke="#000" stroke-linejoin="round" stroke-linecap="round"/>
    </g>
  </g>
</svg>
"##;

#[test]
fn an_svg_layer_becomes_a_drawing_in_document_order_in_scene_pixels() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "art/a.svg", SVG);
    let scene = write(
        dir.path(),
        "s.dope",
        &format!("{HEADER}drawing a from \"art/a.svg#pose_a\"\ncel c {{\n  key 0 a\n}}\n"),
    );
    let c = check(&scene);
    assert!(c.diagnostics.is_empty(), "{}", rendered(&c));
    let d = drawing(&c, "c", 0);
    // Filled and stroked circle: a fill, then its stroke; the polyline: an open stroke.
    assert_eq!(d.fills.len(), 1);
    assert_eq!(d.strokes.len(), 2);
    assert!(d.strokes[0].closed && !d.strokes[1].closed);
    let fill = &d.fills[0];
    assert!((fill.color.a - 0.5).abs() < 1e-6 && fill.color.r == 1.0);
    // The viewBox doubles: the circle is centred at (40, 40) with radius 20, within the tolerance.
    for p in &fill.points {
        let r = (*p - glam::DVec2::new(40.0, 40.0)).length();
        assert!((r - 20.0).abs() <= 0.25 + 1e-9, "{p} is {r} from the centre");
    }
    // Stroke width doubles with the viewBox.
    assert!((d.strokes[0].width - 4.0).abs() < 1e-9);
    // The group's translate (10, 5) then the viewBox: the polyline's points.
    let arm: Vec<(f64, f64)> = d.strokes[1].points.iter().map(|p| (p.x, p.y)).collect();
    assert_eq!(arm, vec![(20.0, 10.0), (40.0, 10.0), (40.0, 30.0)]);
    // The files read are what `watch` watches: the scene and its SVG.
    assert_eq!(c.files.len(), 2, "{:?}", c.files);
    assert!(c.files[1].ends_with("art/a.svg"));
}

#[test]
fn tolerance_scale_and_translate_place_the_artwork() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "a.svg", SVG);
    let points = |opts: &str| {
        let scene = write(
            dir.path(),
            "s.dope",
            &format!("{HEADER}drawing a from \"a.svg#layer1\" {opts}\ncel c {{\n  key 0 a\n}}\n"),
        );
        let c = check(&scene);
        drawing(&c, "c", 0).clone()
    };
    let default = points("");
    let fine = points("tolerance 0.01");
    let coarse = points("tolerance 2");
    let (n, nf, nc) = (
        default.fills[0].points.len(),
        fine.fills[0].points.len(),
        coarse.fills[0].points.len(),
    );
    assert!(
        nf > n && n > nc,
        "points at tolerance 0.01 / 0.25 / 2: {nf} / {n} / {nc}"
    );
    let moved = points("scale 0.5 translate (100, 0)");
    for (p, q) in default.strokes[1].points.iter().zip(&moved.strokes[1].points) {
        assert!((*p * 0.5 + glam::DVec2::new(100.0, 0.0) - *q).length() < 1e-9);
    }
    assert!((moved.strokes[0].width - default.strokes[0].width * 0.5).abs() < 1e-9);
}

#[test]
fn included_files_define_names_for_the_scene_and_are_watched() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "shared/art/a.svg", SVG);
    write(
        dir.path(),
        "shared/character.dope",
        "# a character\ndrawing pose from \"art/a.svg\"\ninclude \"props.dope\"\n",
    );
    write(
        dir.path(),
        "shared/props.dope",
        "drawing stick {\n  stroke (0, 0) (10, 10)\n}\n",
    );
    let scene = write(
        dir.path(),
        "shot.dope",
        &format!(
            "{HEADER}include \"shared/character.dope\"\ncel c {{\n  key 0 pose\n}}\ncel d {{\n  key 0 stick\n}}\n"
        ),
    );
    let c = check(&scene);
    assert!(c.diagnostics.is_empty(), "{}", rendered(&c));
    assert_eq!(drawing(&c, "c", 0).strokes.len(), 2);
    let names: Vec<String> = c
        .files
        .iter()
        .map(|f| f.strip_prefix(dir.path()).unwrap().display().to_string())
        .collect();
    assert_eq!(
        names,
        [
            "shot.dope",
            "shared/character.dope",
            "shared/props.dope",
            "shared/art/a.svg"
        ]
    );
}

#[cfg(unix)]
#[test]
fn a_symbolic_link_out_of_the_folder_is_refused_unless_allowed() {
    let outside = tempfile::tempdir().unwrap();
    write(outside.path(), "secret.svg", SVG);
    let dir = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(outside.path(), dir.path().join("linked")).unwrap();
    let scene = write(
        dir.path(),
        "s.dope",
        &format!("{HEADER}drawing a from \"linked/secret.svg\"\ncel c {{\n  key 0 a\n}}\n"),
    );
    let out = bin().arg("check").arg(&scene).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("leads out of the scene's folder"), "{err}");
    assert!(err.contains("--allow-path"), "{err}");
    let out = bin()
        .arg("check")
        .arg(&scene)
        .arg("--allow-path")
        .arg(outside.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // `..` above the folder is refused too, and allowed by naming the folder it reaches.
    let scene = write(
        dir.path(),
        "s2.dope",
        &format!(
            "{HEADER}drawing a from \"../{}/secret.svg\"\ncel c {{\n  key 0 a\n}}\n",
            outside.path().file_name().unwrap().to_string_lossy()
        ),
    );
    let out = bin().arg("check").arg(&scene).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("leaves the scene's folder"));
    let out = bin()
        .args(["render", "--allow-path"])
        .arg(outside.path())
        .arg(&scene)
        .arg("-o")
        .arg(dir.path().join("out/f_#.png"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let frames = std::fs::read_dir(dir.path().join("out"))
        .unwrap()
        .filter(|e| !e.as_ref().unwrap().file_name().to_string_lossy().starts_with('.'))
        .count();
    assert_eq!(frames, 4, "four frames beside the hidden manifest");
}

#[test]
fn an_invalid_scene_with_artwork_writes_no_frames() {
    let dir = tempfile::tempdir().unwrap();
    let scene = write(
        dir.path(),
        "s.dope",
        &format!("{HEADER}drawing a from \"missing.svg\"\ncel c {{\n  key 0 a\n}}\n"),
    );
    let out = bin()
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(dir.path().join("out/f_#.png"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.svg"));
    assert!(!dir.path().join("out").exists());
}

#[test]
fn new_writes_a_starter_scene_that_renders_and_never_replaces_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin().current_dir(dir.path()).args(["new", "first"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let scene = dir.path().join("first.dope");
    let c = check(&scene);
    assert!(c.diagnostics.is_empty(), "{}", rendered(&c));
    let sheet = c.sheet.as_ref().unwrap();
    assert_eq!(sheet.cels.len(), 1);
    assert!(
        sheet.cels[0].control.is_some(),
        "the starter's cel is driven by a control sequence"
    );
    assert!(sheet.cels[0].keys.len() >= 2);
    let out = bin()
        .current_dir(dir.path())
        .args(["render", "first.dope", "-o", "out/f_####.png", "--frames", "0,24"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // The starter is kept formatted.
    let out = bin()
        .current_dir(dir.path())
        .args(["fmt", "--check", "first.dope"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stdout));
    let before = std::fs::read(&scene).unwrap();
    let out = bin()
        .current_dir(dir.path())
        .args(["new", "first.dope"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read(&scene).unwrap(), before);
}

/// Not a timing assertion: prints how long 2,000 paths take to import and points per stroke, for the
/// issue's note (`cargo test --release --test artwork -- --nocapture import_of_2000`).
#[test]
fn import_of_2000_paths() {
    let dir = tempfile::tempdir().unwrap();
    let mut svg = String::from(r#"<svg xmlns="http://www.w3.org/2000/svg" width="1000" height="1000"><g id="k">"#);
    for i in 0..2000 {
        let (x, y) = (f64::from(i % 50) * 20.0, f64::from(i / 50) * 25.0);
        svg.push_str(&format!(
            r##"<path id="p{i}" d="M {x} {y} C {} {} {} {} {} {} S {} {} {} {}" fill="none" stroke="#000" stroke-width="1.5" stroke-linecap="round"/>"##,
            x + 4.0, y - 6.0, x + 9.0, y + 8.0, x + 12.0, y + 3.0, x + 18.0, y + 12.0, x + 19.0, y + 20.0
        ));
    }
    svg.push_str("</g></svg>");
    write(dir.path(), "many.svg", &svg);
    let scene = write(
        dir.path(),
        "s.dope",
        &format!("{HEADER}drawing a from \"many.svg#k\"\ncel c {{\n  key 0 a\n}}\n"),
    );
    let start = std::time::Instant::now();
    let c = check(&scene);
    let took = start.elapsed();
    let d = drawing(&c, "c", 0);
    assert_eq!(d.strokes.len(), 2000);
    let points: usize = d.strokes.iter().map(|s| s.points.len()).sum();
    eprintln!(
        "2000 paths (two cubics each) imported and checked in {:.1} ms; {:.1} points per stroke at tolerance 0.25",
        took.as_secs_f64() * 1e3,
        points as f64 / 2000.0
    );
}

/// Inkscape hides the poses an animator is not drawing (`style="display:none"` on the layer): a hidden
/// layer is imported like any other, by `drawings from` and by `#id` or `#label`.
#[test]
fn hidden_layers_are_drawings_like_any_other() {
    let svg = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/warn/art/poses.svg")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "art/poses.svg", &svg);
    let scene = write(
        dir.path(),
        "s.dope",
        &format!(
            "{HEADER}drawings from \"art/poses.svg\"\ndrawing third from \"art/poses.svg#layer3\"\n\
             drawing b from \"art/poses.svg#pose_b\"\n\
             cel c {{\n  key 0 pose_a\n  key 1 pose_b\n  key 2 third\n  key 3 layer4\n}}\n\
             cel d {{\n  key 0 b\n  key 2 pose_c\n}}\n"
        ),
    );
    let c = check(&scene);
    // The empty hidden layer `layer5` (labelled `spare`) is a warning, as an empty shown one is; nothing
    // else is said. A layer's drawing is named by its label when that is a name (`layer4` has none).
    let text = rendered(&c);
    assert_eq!(c.diagnostics.len(), 2, "{text}");
    assert!(text.contains("`art/poses.svg#layer5` has nothing to draw"), "{text}");
    assert!(text.contains("`spare` is never used"), "{text}");
    let ends: Vec<(f64, f64)> = (0..4)
        .map(|k| {
            let p = drawing(&c, "c", k).strokes[0].points[1];
            (p.x, p.y)
        })
        .collect();
    assert_eq!(ends, [(50.0, 10.0), (50.0, 30.0), (50.0, 50.0), (30.0, 50.0)]);
    assert_eq!(drawing(&c, "d", 0).strokes[0].points[1].y, 30.0);
}

/// The messages of a scene of `tests/warn/`, checked from the repository.
fn messages_of(scene: &str) -> Vec<String> {
    let c = check(&Path::new(env!("CARGO_MANIFEST_DIR")).join(scene));
    assert!(c.sheet.is_some(), "{}", rendered(&c));
    c.diagnostics.iter().map(|d| d.message.clone()).collect()
}

/// usvg wraps a shape with a filter in a group without an id: the warning names the shape and the filter.
#[test]
fn a_filter_on_a_shape_names_the_shape_and_the_filter() {
    let messages = messages_of("tests/warn/artwork_shape_filter.dope");
    assert_eq!(
        messages,
        [
            "`art/shadow.svg#ball`: `shadow`: the filter `blur`, ignored",
            "`art/shadow.svg#ball`: `body`: a clip path, ignored (drawn unclipped)",
        ]
    );
}

/// Holes: only subpaths whose filling together differs from filling each on its own warn.
#[test]
fn only_subpaths_that_cut_a_hole_warn_that_holes_are_not_cut() {
    let messages = messages_of("tests/warn/artwork_subpaths.dope");
    assert_eq!(
        messages,
        ["`art/ears.svg#head`: `donut`: a fill of 2 subpaths, each filled on its own (holes are not cut)"]
    );
}

/// Paint under ink: a later shape's fill over an earlier shape's stroke is said, naming both; a dot
/// inside an outline it does not reach, and layers on cels of their own, are not.
#[test]
fn a_fill_over_an_earlier_stroke_warns_naming_both() {
    let messages = messages_of("tests/warn/artwork_paint_under_ink.dope");
    assert_eq!(
        messages,
        [
            "`art/circles.svg#overlapping`: `front`: its fill lies over the stroke of `back` in the SVG, under it here",
            "`art/circles.svg#overlapping`: `card`: its fill lies over the stroke of an unnamed path (the 4th element drawn) in the SVG, under it here",
        ]
    );
}

/// XML that does not parse is reported at its file, line and column, as compilers write them.
#[test]
fn an_svg_that_does_not_parse_says_where() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "art/broken.svg",
        "<svg xmlns=\"http://www.w3.org/2000/svg\">\n<g>\n</svg>\n",
    );
    let scene = write(
        dir.path(),
        "s.dope",
        &format!("{HEADER}drawing a from \"art/broken.svg\"\ncel c {{\n  key 0 a\n}}\n"),
    );
    let c = check(&scene);
    assert_eq!(c.diagnostics.len(), 1, "{}", rendered(&c));
    let d = &c.diagnostics[0];
    assert!(
        d.message.ends_with("art/broken.svg:3:1`: it is not valid SVG"),
        "{}",
        d.message
    );
    assert_eq!(d.label, "expected 'g' tag, not 'svg'");
}
