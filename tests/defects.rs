//! Issue 28's frictions, end to end through the binary: fragments under `check`, `--deny-warnings`,
//! `new`'s suggestion, the project's `--allow-path` file.

use std::path::Path;
use std::process::{Command, Output};

/// A scene that checks with one warning (a drawing no cel uses).
const WARNED: &str = r#"film "t" { size 64 x 48 frames 12 background #fff }
drawing a { stroke (4,4) (30,20) width 3 color #222 }
drawing spare { stroke (10,30) (20,40) }
cel c { key 0 a }
"#;

fn bin(dir: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_inbetween"));
    c.current_dir(dir);
    c
}

fn run(dir: &Path, args: &[&str]) -> Output {
    bin(dir).args(args).output().expect("run inbetween")
}

fn write(dir: &Path, name: &str, text: &str) {
    let p = dir.join(name);
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::fs::write(&p, text).unwrap();
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// `inbetween check 'scenes/**/*.dope'` on this repository: the included set and the motion file are
/// fragments, each said to be included by the scene that reads it, and the run passes.
#[test]
fn the_whole_project_checks_with_its_fragments() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let o = run(root, &["check", "-q", "scenes/**/*.dope", "scenes/motions/wave.motion"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let o = run(root, &["check", "scenes/**/*.dope", "scenes/motions/wave.motion"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let fragments: Vec<String> = text(&o.stdout)
        .lines()
        .filter(|l| l.contains("fragment"))
        .map(str::to_string)
        .collect();
    insta::assert_snapshot!("fragments_of_the_project", fragments.join("\n"));
    let o = run(
        root,
        &[
            "check",
            "--message-format",
            "json",
            "scenes/shared/garden.dope",
            "scenes/motion_retarget.dope",
            "scenes/motions/wave.motion",
        ],
    );
    let files: Vec<String> = text(&o.stdout)
        .lines()
        .filter(|l| !l.contains("\"diagnostic\""))
        .map(str::to_string)
        .collect();
    insta::assert_snapshot!("fragments_of_the_project_json", files.join("\n"));
}

/// The example scenes are examples to copy: none raises a warning (`scenes/svg_flower.dope` raised four
/// true "paint under ink" ones, its stems running into its flower heads, until its art was fixed).
#[test]
fn the_example_scenes_check_without_warnings() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let o = run(
        root,
        &[
            "check",
            "-q",
            "--deny-warnings",
            "scenes/**/*.dope",
            "scenes/motions/wave.motion",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
}

/// A fragment nobody in the run includes is still checked on its own: the names it uses must be its
/// own, and what it defines unused is no warning; a command that renders still wants a `film` header.
#[test]
fn a_fragment_is_checked_on_its_own() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "sets/lonely.dope", "drawing tree { stroke (0,0) (1,1) }\n");
    write(
        d,
        "sets/broken.dope",
        "drawing tree { stroke (0,0) (1,1) }\ncel c { key 0 nowhere }\n",
    );
    let o = run(d, &["check", "sets/lonely.dope", "sets/broken.dope"]);
    assert_eq!(o.status.code(), Some(1));
    insta::assert_snapshot!(
        "fragment_on_its_own",
        format!("{}\n{}", text(&o.stdout), text(&o.stderr))
    );
    let o = run(d, &["render", "sets/lonely.dope", "-o", "f_####.png"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(text(&o.stderr).contains("no `film` header"), "{}", text(&o.stderr));
}

/// `--deny-warnings` (and `-D warnings`) on `check`, `render` and `verify`: a scene with warnings
/// fails with status 1, its warnings shown even with `-q`, and nothing is written.
#[test]
fn denied_warnings_fail_check_render_and_verify() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "warned.dope", WARNED);
    for deny in [["--deny-warnings", "-q"], ["-D", "warnings"]] {
        let mut check = vec!["check", "warned.dope"];
        check.extend(deny);
        let o = run(d, &check);
        assert_eq!(o.status.code(), Some(1), "{check:?}");
        assert!(text(&o.stderr).contains("never used"), "{}", text(&o.stderr));
        let mut render = vec!["render", "warned.dope", "-o", "f_####.png"];
        render.extend(deny);
        assert_eq!(run(d, &render).status.code(), Some(1), "{render:?}");
        let mut verify = vec!["verify", "warned.dope", "--golden", "golden", "--update"];
        verify.extend(deny);
        assert_eq!(run(d, &verify).status.code(), Some(1), "{verify:?}");
    }
    assert!(!d.join("f_0000.png").exists() && !d.join("golden").exists());
    let o = run(d, &["check", "warned.dope", "-D", "warnings"]);
    insta::assert_snapshot!("denied_warnings", text(&o.stderr));
    let o = run(
        d,
        &["check", "--message-format", "json", "warned.dope", "--deny-warnings"],
    );
    assert_eq!(o.status.code(), Some(1));
    let file = text(&o.stdout)
        .lines()
        .find(|l| l.contains("\"type\":\"file\""))
        .unwrap_or_default()
        .to_string();
    insta::assert_snapshot!("denied_warnings_json", file);
    let o = run(d, &["check", "warned.dope", "-D", "unused"]);
    assert_eq!(o.status.code(), Some(2), "only `warnings` can be denied");
    // Without the flag, warnings pass.
    assert_eq!(run(d, &["check", "warned.dope"]).status.code(), Some(0));
    assert_eq!(
        run(d, &["render", "-q", "warned.dope", "-o", "f_####.png"])
            .status
            .code(),
        Some(0)
    );
}

/// `new "my shot"` suggests a command a shell reads back: the scene and the pattern quoted.
#[test]
fn new_suggests_a_command_quoted_for_the_shell() {
    let dir = tempfile::tempdir().unwrap();
    let o = run(dir.path(), &["new", "my shot"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    insta::assert_snapshot!("new_with_a_space", text(&o.stderr));
    assert!(dir.path().join("my shot.dope").exists());
}

/// README's Install makes every command's man page, and `man motion export` the subcommand's; a
/// subcommand that does not exist is said with the ones that do.
#[test]
fn every_command_has_a_man_page_and_the_readme_installs_each() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let help = text(&run(root, &["--help"]).stdout);
    let commands: Vec<&str> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        // A wrapped description continues under the first one's column.
        .filter(|l| !l.starts_with("   "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert!(commands.len() > 10, "{help}");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let listed = readme
        .lines()
        .find_map(|l| l.strip_prefix("for c in ").and_then(|l| l.strip_suffix("; do")))
        .expect("README's loop over the man pages");
    let listed: Vec<&str> = listed.split_whitespace().collect();
    for c in &commands {
        assert!(listed.contains(c), "README's Install does not make `{c}`'s man page");
        let o = run(root, &["man", c]);
        assert_eq!(o.status.code(), Some(0), "man {c}");
    }
    assert!(readme.contains("mkdir -p ~/.local/share/bash-completion/completions ~/.zfunc ~/.config/fish/completions"));
    let o = run(root, &["man", "motion", "export"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("inbetween\\-motion\\-export") || text(&o.stdout).contains("inbetween-motion-export")
    );
    assert!(readme.contains("inbetween man motion export > "));
    let o = run(root, &["man", "motion", "import"]);
    assert_eq!(o.status.code(), Some(2));
    insta::assert_snapshot!("man_of_an_unknown_subcommand", text(&o.stderr));
}

/// The project's settings file, `inbetween.project`: the folders it allows are `--allow-path`s for
/// every scene below it (found by walking up from the scene's folder, stopping at a repository's
/// root); a scene outside the project, or above the repository root, is not governed by it; a bad line
/// is a located error.
#[test]
fn the_project_settings_file_allows_folders_for_its_scenes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = "film \"t\" { size 64 x 48 frames 2 }\ninclude \"../../library/set.dope\"\n";
    write(
        d,
        "library/set.dope",
        "drawing a { stroke (0,0) (9,9) }\ncel c { key 0 a }\n",
    );
    write(d, "p/shots/a.dope", scene);
    let refused = run(d, &["check", "p/shots/a.dope"]);
    assert_eq!(refused.status.code(), Some(1), "refused without the setting");
    write(
        d,
        "p/inbetween.project",
        "# the studio's shared sets\nallow-path ../library\n",
    );
    let o = run(d, &["check", "p/shots/a.dope"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    // From the scene's own folder too, and with --allow-path added.
    let o = run(&d.join("p/shots"), &["check", "a.dope", "--allow-path", "."]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    // A repository root between the scene and the file: the file is another project's.
    write(d, "p/shots/.git/HEAD", "ref: refs/heads/main\n");
    assert_eq!(run(d, &["check", "p/shots/a.dope"]).status.code(), Some(1));
    std::fs::remove_dir_all(d.join("p/shots/.git")).unwrap();
    write(
        d,
        "p/inbetween.project",
        "allow-path ../library\nallow-path ../nowhere\nallow ../x\n",
    );
    let o = run(d, &["check", "p/shots/a.dope"]);
    assert_eq!(o.status.code(), Some(1));
    insta::assert_snapshot!(
        "project_settings_errors",
        text(&o.stderr).replace(&d.display().to_string(), "[DIR]")
    );
}

/// `onion` and `sheet` thin frames one way, `--every N` with the key frames kept (`sheet --every`
/// dropped them); `--skip`, onion's old name, still works and draws the same sheet.
#[test]
fn onion_and_sheet_take_every_nth_frame_and_the_keys_alike() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/bouncing_ball.dope");
    let scene = scene.to_str().unwrap();
    for (flag, out) in [("--every", "every.png"), ("--skip", "skip.png")] {
        let o = run(d, &["onion", "-q", scene, flag, "5", "-o", out]);
        assert_eq!(o.status.code(), Some(0), "{flag}: {}", text(&o.stderr));
    }
    assert_eq!(
        std::fs::read(d.join("every.png")).unwrap(),
        std::fs::read(d.join("skip.png")).unwrap()
    );
    let o = run(d, &["sheet", scene, "--every", "5", "-o", "sheet.png"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    // Frames 0, 5, … 55, the ball's key frames off that step and the last: 23 thumbnails (12 before).
    insta::assert_snapshot!(
        "sheet_every_keeps_the_keys",
        text(&o.stderr).replace(d.to_str().unwrap(), "[DIR]")
    );
}

/// `--allow-path` is offered by the commands that read a scene, and by no other: `new`, `fmt`,
/// `completions` and `man` refuse it as an unknown option, and their help does not list it.
#[test]
fn allow_path_is_an_option_of_the_commands_that_read_a_scene() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for command in [&["render"][..], &["check"], &["lsp"], &["motion", "export"]] {
        let mut args = command.to_vec();
        args.push("--help");
        let help = text(&run(root, &args).stdout);
        assert!(help.contains("--allow-path <DIR>"), "{command:?}");
    }
    for command in [&["new"][..], &["fmt"], &["completions"], &["man"]] {
        let mut args = command.to_vec();
        args.push("--help");
        assert!(!text(&run(root, &args).stdout).contains("--allow-path"), "{command:?}");
    }
    let o = run(root, &["new", "x", "--allow-path", "."]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("unexpected argument '--allow-path'"),
        "{}",
        text(&o.stderr)
    );
    let o = run(root, &["check", "-q", "scenes/two_cels.dope", "--allow-path", "scenes"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
}
