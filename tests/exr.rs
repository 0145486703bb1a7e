//! EXR output: written files read back with the exr crate match the PNG of the same frame within the
//! precision of half floats (after re-encoding their linear, premultiplied values as 8-bit sRGB, each
//! channel within 2 levels), carry the frame rate and number, and hold named layers with `--layers`.

use exr::prelude::*;
use std::path::Path;
use std::process::Command;

const SCENE: &str = r#"film "x" { size 48 x 32 rate 23.976 frames 6 background #f6f1e7 }
drawing a { fill (4,4) (30,4) (30,28) (4,28) color #c8844080  stroke (2,30) (46,2) width 3 color #224466 }
drawing b { fill (18,4) (44,4) (44,28) (18,28) color #48c  stroke (2,2) (46,30) width 5 color #aa2222 }
cel low { key 0 a ease-in-out  key 5 b }
cel high { key 0 b }
"#;

fn render(dir: &Path, out: &str, extra: &[&str]) {
    std::fs::write(dir.join("x.dope"), SCENE).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .current_dir(dir)
        .args(["render", "x.dope", "-q", "-o", out])
        .args(extra)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
}

fn linear_to_srgb8(v: f32) -> u8 {
    let v = f64::from(v.clamp(0.0, 1.0));
    let s = if v <= 0.0031308 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0).round() as u8
}

/// The channel named `name` of the first layer, as f32 samples.
fn channel(image: &FlatImage, name: &str) -> Vec<f32> {
    let layer = &image.layer_data[0];
    let ch = layer
        .channel_data
        .list
        .iter()
        .find(|c| c.name == *name)
        .unwrap_or_else(|| panic!("channel {name}"));
    ch.sample_data.values_as_f32().collect()
}

fn compare_with_png(dir: &Path, exr_file: &str, png_file: &str, prefix: &str) {
    let image = read_all_flat_layers_from_file(dir.join(exr_file)).expect("readable EXR");
    let png = image::open(dir.join(png_file)).unwrap().to_rgba8();
    let name = |c: &str| {
        if prefix.is_empty() {
            c.to_string()
        } else {
            format!("{prefix}.{c}")
        }
    };
    let (r, g, b, a) = (
        channel(&image, &name("R")),
        channel(&image, &name("G")),
        channel(&image, &name("B")),
        channel(&image, &name("A")),
    );
    let mut worst = 0;
    for (i, px) in png.pixels().enumerate() {
        let alpha = a[i];
        assert!((alpha - f32::from(px.0[3]) / 255.0).abs() < 2.0 / 255.0, "alpha at {i}");
        if px.0[3] == 0 {
            continue;
        }
        let straight = |v: f32| linear_to_srgb8(v / alpha);
        for (got, want) in [straight(r[i]), straight(g[i]), straight(b[i])].iter().zip(&px.0[..3]) {
            worst = worst.max(got.abs_diff(*want));
        }
    }
    assert!(
        worst <= 2,
        "{exr_file} vs {png_file}: largest difference {worst} levels"
    );
}

#[test]
fn half_and_float_exr_round_trip_to_the_png() {
    let dir = tempfile::tempdir().unwrap();
    render(dir.path(), "f_#.png", &[]);
    render(dir.path(), "f_#.exr", &[]);
    render(dir.path(), "g_#.exr", &["--float"]);
    for frame in 0..6 {
        compare_with_png(dir.path(), &format!("f_{frame}.exr"), &format!("f_{frame}.png"), "");
        compare_with_png(dir.path(), &format!("g_{frame}.exr"), &format!("f_{frame}.png"), "");
    }
    let half = read_all_flat_layers_from_file(dir.path().join("f_3.exr")).unwrap();
    let layer = &half.layer_data[0];
    assert!(
        matches!(layer.channel_data.list[0].sample_data, FlatSamples::F16(_)),
        "half by default"
    );
    assert_eq!(layer.encoding.compression, Compression::ZIP16);
    assert_eq!(layer.attributes.frames_per_second, Some((24000, 1001)));
    let frame = layer.attributes.other.get(&Text::from("frameNumber"));
    assert_eq!(frame, Some(&exr::meta::attribute::AttributeValue::I32(3)));
    let float = read_all_flat_layers_from_file(dir.path().join("g_3.exr")).unwrap();
    assert!(matches!(
        float.layer_data[0].channel_data.list[0].sample_data,
        FlatSamples::F32(_)
    ));
}

#[test]
fn layers_hold_the_passes_and_each_cel() {
    let dir = tempfile::tempdir().unwrap();
    render(dir.path(), "l_#.exr", &["--layers"]);
    render(dir.path(), "lines_#.png", &["--pass", "lines"]);
    render(
        dir.path(),
        "low_#.png",
        &["--cels", "low", "--no-occlusion", "--transparent"],
    );
    let image = read_all_flat_layers_from_file(dir.path().join("l_2.exr")).unwrap();
    let names: Vec<String> = image.layer_data[0]
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    for n in ["A", "B", "G", "R", "cel_high.R", "cel_low.A", "lines.R", "surfaces.G"] {
        assert!(names.iter().any(|x| x == n), "{n} in {names:?}");
    }
    compare_with_png(dir.path(), "l_2.exr", "lines_2.png", "lines");
    compare_with_png(dir.path(), "l_2.exr", "low_2.png", "cel_low");
}

/// The channels of a file's one part, by name, with their samples.
fn channels(path: &Path) -> std::collections::BTreeMap<String, Vec<f32>> {
    let image = read_all_flat_layers_from_file(path).unwrap();
    let list = &image.layer_data[0].channel_data.list;
    list.iter()
        .map(|c| (c.name.to_string(), c.sample_data.values_as_f32().collect()))
        .collect()
}

/// `--layers` by choice: each choice's file holds exactly the layers named (in any order, each once),
/// each with the samples of the same layer in the file of every layer.
#[test]
fn chosen_layers_are_those_of_the_file_of_every_layer() {
    let dir = tempfile::tempdir().unwrap();
    render(dir.path(), "all_#.exr", &["--layers"]);
    let all = channels(&dir.path().join("all_3.exr"));
    let rgba = |prefix: &str| -> Vec<String> {
        ["A", "B", "G", "R"]
            .iter()
            .map(|c| {
                if prefix.is_empty() {
                    c.to_string()
                } else {
                    format!("{prefix}.{c}")
                }
            })
            .collect()
    };
    let cases: [(&str, &[&str]); 5] = [
        ("all", &["", "lines", "surfaces", "cel_low", "cel_high"]),
        ("cels", &["cel_low", "cel_high"]),
        ("lines,surfaces", &["lines", "surfaces"]),
        ("cel:low, composite", &["", "cel_low"]),
        ("surfaces,cel:high,surfaces,cels", &["surfaces", "cel_low", "cel_high"]),
    ];
    for (i, (names, layers)) in cases.iter().enumerate() {
        let out = format!("c{i}_#.exr");
        render(dir.path(), &out, &["--layers", names]);
        let got = channels(&dir.path().join(format!("c{i}_3.exr")));
        let mut want: Vec<String> = layers.iter().flat_map(|l| rgba(l)).collect();
        want.sort();
        assert_eq!(got.keys().cloned().collect::<Vec<_>>(), want, "--layers {names}");
        for (name, samples) in &got {
            assert!(
                samples == &all[name],
                "--layers {names}: {name} as in the file of every layer"
            );
        }
    }
    // `--layers composite` is the file without `--layers`, byte for byte.
    render(dir.path(), "one_#.exr", &[]);
    render(dir.path(), "composite_#.exr", &["--layers", "composite"]);
    for n in 0..6 {
        let read = |name: &str| std::fs::read(dir.path().join(format!("{name}_{n}.exr"))).unwrap();
        assert!(read("one") == read("composite"), "frame {n}");
    }
}

/// A name that is no layer, a cel the scene does not have, a list of no names, and a scene's path
/// taken for the value: usage errors (exit 2) that list the scene's layers, its cels by name.
#[test]
fn a_name_that_is_no_layer_is_an_error_listing_them() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("x.dope"), SCENE).unwrap();
    let mut said = Vec::new();
    for args in [
        &["x.dope", "-o", "f_#.exr", "--layers", "lines,colour"][..],
        &["x.dope", "-o", "f_#.exr", "--layers", "composite,cel:arm"],
        &["x.dope", "-o", "f_#.exr", "--layers", ","],
        &["--layers", "x.dope", "-o", "f_#.exr"],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
            .current_dir(dir.path())
            .arg("render")
            .args(args)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        said.push(format!(
            "$ inbetween render {}\n{}",
            args.join(" "),
            String::from_utf8_lossy(&o.stderr)
        ));
        assert!(std::fs::read_dir(dir.path()).unwrap().count() == 1, "nothing written");
    }
    insta::assert_snapshot!("layers_that_are_not_layers", said.join("\n"));
}

#[test]
fn exr_options_need_exr_output() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("x.dope"), SCENE).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .current_dir(dir.path())
        .args(["render", "x.dope", "-o", "f_#.png", "--layers"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--layers is for EXR output"));
}

#[test]
fn every_exr_compression_round_trips_and_opaque_pngs_are_rgb() {
    let dir = tempfile::tempdir().unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/two_cels.dope");
    for c in ["none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a"] {
        let out = dir.path().join(format!("{c}_#.exr"));
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_inbetween"))
            .args(["render", scene, "-q", "--frames", "3", "--exr-compression", c, "-o"])
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{c}: {}", String::from_utf8_lossy(&o.stderr));
        let file = dir.path().join(format!("{c}_3.exr"));
        let image = exr::prelude::read_all_flat_layers_from_file(&file).expect("readable");
        assert_eq!(image.layer_data.len(), 1, "{c}");
    }
    let png = dir.path().join("f_#.png");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_inbetween"))
        .args(["render", scene, "-q", "--frames", "3", "-o"])
        .arg(&png)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(dir.path().join("f_3.png")).unwrap(),
    ));
    let reader = decoder.read_info().unwrap();
    assert_eq!(
        reader.info().color_type,
        png::ColorType::Rgb,
        "an opaque film's frames are RGB"
    );
}

/// EXR files are byte-identical for any thread count and on any CPU: zlib-rs (f32 blocks) picks SIMD
/// code at run time for match lengths and checksums, which must not change a byte, and the half-float
/// blocks' own deflate from runs must not either. The recorded hashes catch a machine (or a zlib-rs
/// release) whose deflate writes other bytes; the thread counts are compared with each other.
#[test]
fn exr_bytes_do_not_depend_on_threads_or_the_cpu() {
    use sha2::Digest;
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/two_cels.dope");
    let dir = tempfile::tempdir().unwrap();
    let render = |name: &str, extra: &[&str]| {
        let out = dir.path().join(format!("{name}_##.exr"));
        let o = Command::new(env!("CARGO_BIN_EXE_inbetween"))
            .args(["render", scene, "-q", "--frames", "0..12", "-o"])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        (0..12)
            .map(|f| std::fs::read(dir.path().join(format!("{name}_{f:02}.exr"))).unwrap())
            .collect::<Vec<_>>()
    };
    let hex = |bytes: &[u8]| format!("{:x}", sha2::Sha256::digest(bytes));
    for (options, recorded) in [
        (
            &["--layers"][..],
            "8f78376837b205f50d0a8321591d1b88a416d39d0b567fdccf84a9f22d77b793",
        ),
        (
            &["--float"][..],
            "abccba2edd946835662d96b8c1cc07610202f9c5d936463a305870ec1cbde4df",
        ),
    ] {
        let one = render("one", &[&["-j", "1"], options].concat());
        let four = render("four", &[&["-j", "4"], options].concat());
        assert!(one == four, "{options:?}: 1 and 4 threads differ");
        assert_eq!(hex(&one[9]), recorded, "{options:?}: frame 9's bytes changed");
    }
}
