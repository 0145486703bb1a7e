//! `include "shared/character.dope"`: the included file's items take the place of the statement, before
//! any name is resolved, so a drawing defined in one file and keyed in another is one scene. Each file
//! is parsed under its own [`FileId`], so every diagnostic names the file, line and column it is about,
//! and a name defined in two files is reported with both places by the usual duplicate checks.
//!
//! A file included twice along different paths (two shared files that both include a third) is read
//! once: its definitions are not duplicates of themselves. A file that includes itself, directly or
//! through others, is an error showing the chain.

use super::files::Project;
use crate::diag::{Diagnostic, FileId, Sources};
use crate::syntax::{self, IncludeAst, Item, MotionAst, SceneAst};
use std::path::PathBuf;

/// The files being included, outermost first: each one's resolved path and the statement naming it.
type Chain = Vec<(PathBuf, Option<IncludeAst>)>;

/// The scene with every `include` replaced by the included file's items (recursively), and the errors
/// found on the way (unreadable files, syntax errors in them, cycles).
pub fn expand(project: &mut Project, sources: &mut Sources, ast: SceneAst) -> (SceneAst, Vec<Diagnostic>) {
    let root = project.scene.clone();
    let comments = ast.comments.clone();
    let mut diags = Vec::new();
    let mut seen = vec![root.clone()];
    let mut items = Vec::new();
    let mut chain: Chain = vec![(root, None)];
    expand_into(project, sources, ast, &mut chain, &mut seen, &mut items, &mut diags);
    (SceneAst { items, comments }, diags)
}

#[allow(clippy::too_many_arguments)]
fn expand_into(
    project: &mut Project,
    sources: &mut Sources,
    ast: SceneAst,
    chain: &mut Chain,
    seen: &mut Vec<PathBuf>,
    out: &mut Vec<Item>,
    diags: &mut Vec<Diagnostic>,
) {
    for item in ast.items {
        let include = match item {
            Item::Include(include) => include,
            Item::Motion(m) if m.from.is_some() => {
                out.push(Item::Motion(motion_from(project, sources, m, chain, diags)));
                continue;
            }
            item => {
                out.push(item);
                continue;
            }
        };
        let Some(included) = read(project, sources, &include, chain, seen, diags) else {
            continue;
        };
        let (file, path, text) = included;
        match syntax::parse(file, &text) {
            Err(errors) => diags.extend(errors),
            Ok(inner) => {
                chain.push((path, Some(include)));
                expand_into(project, sources, inner, chain, seen, out, diags);
                chain.pop();
            }
        }
    }
}

/// `motion NAME from "walk.motion"`: the file's one `motion` block, under this name (the statement
/// unchanged, so left unresolved, when the file cannot be read, does not parse or holds no single motion:
/// reported). A motion file may be read by several statements.
fn motion_from(
    project: &mut Project,
    sources: &mut Sources,
    m: MotionAst,
    chain: &Chain,
    diags: &mut Vec<Diagnostic>,
) -> MotionAst {
    let Some(path) = m.from.clone() else { return m };
    let statement = IncludeAst { span: m.span, path };
    let Some((file, _, text)) = read(project, sources, &statement, chain, &mut Vec::new(), diags) else {
        return m;
    };
    let inner = match syntax::parse(file, &text) {
        Err(errors) => {
            diags.extend(errors);
            return m;
        }
        Ok(inner) => inner,
    };
    let mut found: Vec<MotionAst> = Vec::new();
    let mut other = None;
    for item in inner.items {
        match item {
            Item::Motion(block) if block.from.is_none() && block.blend.is_none() => found.push(block),
            _ => other = other.or(Some(())),
        }
    }
    if found.len() != 1 || other.is_some() {
        diags.push(
            Diagnostic::error(
                statement.path.span,
                format!("`{}` is not a motion file", statement.path.value),
            )
            .with_label(format!(
                "it holds {} `motion {{ … }}` block{} and {} other item{}",
                found.len(),
                if found.len() == 1 { "" } else { "s" },
                if other.is_some() { "some" } else { "no" },
                if other.is_some() { "s" } else { "" }
            ))
            .with_hint("a motion file holds one `motion NAME { … }` block, as `inbetween motion export` writes it"),
        );
        return m;
    }
    let block = found.remove(0);
    MotionAst {
        span: m.span,
        name: m.name,
        from: None,
        ..block
    }
}

/// Reads the file an `include` names: its new source id, resolved path and text, or `None` when it was
/// already included, is part of a cycle (reported) or cannot be read (reported).
fn read(
    project: &mut Project,
    sources: &mut Sources,
    include: &IncludeAst,
    chain: &Chain,
    seen: &mut Vec<PathBuf>,
    diags: &mut Vec<Diagnostic>,
) -> Option<(FileId, PathBuf, String)> {
    let located = match project.locate(&include.path) {
        Ok(l) => l,
        Err(d) => {
            diags.push(d);
            return None;
        }
    };
    if let Some(at) = chain.iter().position(|(p, _)| *p == located.resolved) {
        let names: Vec<String> = chain[at..]
            .iter()
            .map(|(p, s)| match s {
                Some(s) => s.path.value.clone(),
                None => p
                    .file_name()
                    .map_or(String::new(), |n| n.to_string_lossy().into_owned()),
            })
            .chain(std::iter::once(include.path.value.clone()))
            .collect();
        let mut d = Diagnostic::error(include.path.span, format!("`{}` includes itself", include.path.value))
            .with_label(format!("`{}`", names.join("` → `")))
            .with_hint("an included file may not include, directly or through others, a file that includes it");
        for (_, statement) in &chain[at + 1..] {
            if let Some(s) = statement.as_ref() {
                d = d.with_related(s.span, "included here");
            }
        }
        diags.push(d);
        return None;
    }
    if seen.contains(&located.resolved) {
        return None;
    }
    seen.push(located.resolved.clone());
    let bytes = match project.read(include.path.span, &located) {
        Ok(b) => b,
        Err(d) => {
            diags.push(d);
            return None;
        }
    };
    let bytes = bytes.strip_prefix("\u{feff}".as_bytes()).unwrap_or(&bytes);
    let text = match std::str::from_utf8(bytes) {
        Ok(t) => t.to_string(),
        Err(e) => {
            diags.push(
                Diagnostic::error(
                    include.path.span,
                    format!("`{}` is not UTF-8 text", located.shown.display()),
                )
                .with_label(format!("byte {} is not UTF-8", e.valid_up_to()))
                .with_hint("save included scenes as UTF-8"),
            );
            return None;
        }
    };
    let file = sources.add(located.shown.display().to_string(), text.clone());
    project.add_source(file, &located.shown);
    Some((file, located.resolved, text))
}
