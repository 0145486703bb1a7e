//! The README's language example is a valid scene, and its test command is the one CI runs.

#[test]
fn the_readme_example_scene_checks() {
    let readme = include_str!("../README.md");
    let example = readme
        .split("```text\n")
        .map(|block| block.split("```").next().unwrap_or(""))
        .find(|block| block.trim_start().starts_with("film"))
        .expect("README has a scene example in a ```text block");
    let checked = inbetween::check("README.md", example);
    assert!(
        checked.sheet.is_some(),
        "{}",
        checked.sources.render(&checked.diagnostics, false)
    );
    assert!(
        checked.diagnostics.is_empty(),
        "{}",
        checked.sources.render(&checked.diagnostics, false)
    );
}

#[test]
fn ci_runs_the_readme_test_command() {
    let readme = include_str!("../README.md");
    let ci = include_str!("../.ci/run");
    let command = readme
        .lines()
        .find(|l| l.starts_with("cargo test"))
        .expect("README names its test command");
    assert!(
        ci.lines().any(|l| l.trim() == command.trim()),
        "`.ci/run` runs `{command}`"
    );
}
