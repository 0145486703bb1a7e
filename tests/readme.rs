//! The README's language example is a valid scene, and its test command is the one CI runs.

/// The README's ```text blocks, in order, each dedented.
fn text_blocks(readme: &str) -> Vec<String> {
    readme
        .split("```text\n")
        .skip(1)
        .map(|block| {
            let body = block.split("```").next().unwrap_or("");
            let indent = body
                .lines()
                .filter(|l| !l.trim().is_empty())
                .map(|l| l.len() - l.trim_start().len())
                .min()
                .unwrap_or(0);
            body.lines()
                .map(|l| l.get(indent..).unwrap_or(""))
                .collect::<Vec<_>>()
                .join("\n")
        })
        .collect()
}

const ITEMS: [&str; 7] = ["drawing", "skeleton", "control", "motion", "sequence", "cel", "camera"];

/// Every complete example (a block that starts with `film`) checks with no diagnostic at all, and every
/// fragment made of whole items (a block that starts with `drawing`, `control`, …) checks without
/// errors when added to the complete example before it: snippets may use only names the README
/// defines.
#[test]
fn the_readme_example_scenes_check() {
    let readme = include_str!("../README.md");
    let mut complete: Option<String> = None;
    let (mut scenes, mut fragments) = (0, 0);
    for block in text_blocks(readme) {
        let first = block.split_whitespace().next().unwrap_or("");
        if first == "film" {
            let checked = inbetween::check("README.md", &block);
            assert!(
                checked.sheet.is_some() && checked.diagnostics.is_empty(),
                "{}\n{block}",
                checked.sources.render(&checked.diagnostics, false)
            );
            complete = Some(block);
            scenes += 1;
        } else if ITEMS.contains(&first) {
            let base = complete.as_deref().expect("a fragment follows a complete example");
            let text = format!("{base}\n{block}\n");
            let checked = inbetween::check("README.md", &text);
            assert_eq!(
                inbetween::diag::error_count(&checked.diagnostics),
                0,
                "{}\n{text}",
                checked.sources.render(&checked.diagnostics, false)
            );
            fragments += 1;
        }
    }
    assert!(
        scenes >= 2 && fragments >= 1,
        "{scenes} complete examples, {fragments} fragments"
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
