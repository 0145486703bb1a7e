//! Hover text: what a defined name is (a drawing's strokes and fills, a skeleton's bones, a cel's level
//! and key frames, …) and what a law computes (its formula, from `model::Taper::hover`).

use super::{Name, NameKind};
use crate::model::Sheet;
use crate::syntax::{ControlStmt, DrawingAst, DrawingStmt, Item, LawAst, PieceAst, SceneAst, Time, TimelineStmt};

/// Markdown for a definition.
pub(super) fn describe(ast: &SceneAst, sheet: Option<&Sheet>, def: &Name) -> String {
    let title = format!("{} `{}`", def.kind.word(), def.name);
    let body = match def.kind {
        NameKind::Drawing => drawing(ast, def),
        NameKind::Skeleton => skeleton(ast, def),
        NameKind::Control => control(ast, sheet, def),
        NameKind::Sequence => sequence(ast, def),
        NameKind::Cel => cel(ast, sheet, def),
        NameKind::Motion => motion(ast, def),
    };
    format!("**{title}**\n\n{body}")
}

/// Markdown for a law: its formula (`model::Taper::hover`).
pub(super) fn law(law: &LawAst) -> String {
    match law.taper() {
        Some(taper) => taper.hover(law.word()),
        None => format!("**law `{}`**\n\n`(unknown law)`", law.word()),
    }
}

fn plural(n: usize, word: &str) -> String {
    if n == 1 {
        format!("1 {word}")
    } else {
        format!("{n} {word}s")
    }
}

fn time(t: Time) -> String {
    match t {
        Time::At(f) => f.to_string(),
        Time::After(d) => format!("+{d}"),
    }
}

fn find_drawing<'a>(ast: &'a SceneAst, name: &str) -> Option<&'a DrawingAst> {
    ast.items.iter().find_map(|i| match i {
        Item::Drawing(d) if d.name.value == name => Some(d),
        _ => None,
    })
}

/// Strokes and fills of a drawing, `use`s followed (a cycle or an unknown name counts nothing; the
/// checker reports those).
fn counts(ast: &SceneAst, name: &str, depth: usize) -> (usize, usize) {
    let Some(d) = find_drawing(ast, name).filter(|_| depth < 16) else {
        return (0, 0);
    };
    let mut total = (0, 0);
    for stmt in &d.stmts {
        match stmt {
            DrawingStmt::Stroke(_) => total.0 += 1,
            DrawingStmt::Fill(_) => total.1 += 1,
            DrawingStmt::Use { name, .. } => {
                let (s, f) = counts(ast, &name.value, depth + 1);
                total = (total.0 + s, total.1 + f);
            }
            DrawingStmt::Pen { .. } => {}
        }
    }
    total
}

fn drawing(ast: &SceneAst, def: &Name) -> String {
    let (strokes, fills) = counts(ast, &def.name, 0);
    let uses: Vec<String> = find_drawing(ast, &def.name)
        .map(|d| {
            d.stmts
                .iter()
                .filter_map(|s| match s {
                    DrawingStmt::Use { name, .. } => Some(format!("`{}`", name.value)),
                    _ => None,
                })
                .collect()
        })
        .unwrap_or_default();
    let mut text = format!("{}, {}", plural(strokes, "stroke"), plural(fills, "fill"));
    if !uses.is_empty() {
        text.push_str(&format!(" (with those of {})", uses.join(", ")));
    }
    text.push_str("\n\nconsecutive key drawings need the same stroke and fill counts");
    text
}

fn bones(pieces: &[PieceAst]) -> String {
    let bones: usize = pieces.iter().map(|p| p.core.len().saturating_sub(1)).sum();
    let nodes: usize = pieces.iter().map(|p| p.core.len()).sum();
    let mut text = format!("{} ({} core nodes)", plural(bones, "bone"), nodes);
    if pieces.len() > 1 {
        text.push_str(&format!(" in {}", plural(pieces.len(), "piece")));
    }
    let attached: Vec<String> = pieces
        .iter()
        .enumerate()
        .filter_map(|(i, p)| {
            p.attach
                .as_ref()
                .map(|a| format!("piece {} on node C{} of piece {}", i + 1, a.value.node, a.value.piece))
        })
        .collect();
    if !attached.is_empty() {
        text.push_str(&format!("; attached: {}", attached.join(", ")));
    }
    text
}

fn skeleton(ast: &SceneAst, def: &Name) -> String {
    ast.items
        .iter()
        .find_map(|i| match i {
            Item::Skeleton(s) if s.name.value == def.name => Some(bones(&s.pieces)),
            _ => None,
        })
        .unwrap_or_default()
}

fn control(ast: &SceneAst, sheet: Option<&Sheet>, def: &Name) -> String {
    let Some(c) = ast.items.iter().find_map(|i| match i {
        Item::Control(c) if c.name.value == def.name => Some(c),
        _ => None,
    }) else {
        return String::new();
    };
    let resolved = sheet.and_then(|s| {
        s.cels
            .iter()
            .filter_map(|cel| cel.control.as_ref())
            .find(|ctl| ctl.name == def.name)
    });
    let frames: Vec<String> = match resolved {
        Some(ctl) => ctl.keys.iter().map(|k| k.frame.to_string()).collect(),
        None => c
            .stmts
            .iter()
            .filter_map(|s| match s {
                ControlStmt::Key(k) => Some(time(k.time.value)),
                _ => None,
            })
            .collect(),
    };
    let drives: Vec<String> = ast
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Cel(cel) if cel.controls.iter().any(|n| n.value == def.name) => Some(format!("`{}`", cel.name.value)),
            _ => None,
        })
        .collect();
    let mut text = format!("control frames {}", frames.join(", "));
    if !c.cameras.is_empty() {
        text.push_str("; moved by its own camera");
    }
    if !drives.is_empty() {
        text.push_str(&format!("\n\ndrives {}", drives.join(", ")));
    }
    text
}

/// A motion: where it comes from, its connection of bones and control frames, what applies it.
fn motion(ast: &SceneAst, def: &Name) -> String {
    let Some(m) = ast.items.iter().find_map(|i| match i {
        Item::Motion(m) if m.name.value == def.name => Some(m),
        _ => None,
    }) else {
        return String::new();
    };
    let mut text = if let Some(b) = &m.blend {
        format!(
            "a blend: {:.0}% `{}`, {:.0}% `{}`",
            (1.0 - b.t.value) * 100.0,
            b.a.value,
            b.t.value * 100.0,
            b.b.value
        )
    } else if m.from.is_some() && m.nodes.is_empty() {
        format!(
            "read from `{}`",
            m.from.as_ref().map_or(String::new(), |f| f.value.clone())
        )
    } else {
        let nodes: Vec<String> = m
            .nodes
            .iter()
            .map(|(n, at)| match at {
                Some(a) => format!("{} (attached to {}.{})", n.value, a.value.piece, a.value.node),
                None => n.value.to_string(),
            })
            .collect();
        let frames: Vec<String> = m.keys.iter().map(|k| k.frame.value.to_string()).collect();
        format!(
            "{} of {} nodes; control frames {}",
            plural(nodes.len(), "piece"),
            nodes.join(", "),
            frames.join(", ")
        )
    };
    let applied: Vec<String> = ast
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Control(c) => c
                .motion
                .as_ref()
                .filter(|u| u.motion.value == def.name)
                .map(|u| format!("`{}` on `{}`", c.name.value, u.skeleton.value)),
            _ => None,
        })
        .collect();
    if !applied.is_empty() {
        text.push_str(&format!("\n\napplied by {}", applied.join(", ")));
    }
    text
}

fn timeline_times(stmts: &[TimelineStmt]) -> String {
    let parts: Vec<String> = stmts
        .iter()
        .map(|s| match s {
            TimelineStmt::Key(k) => format!("{} `{}`", time(k.time.value), k.drawing.value),
            TimelineStmt::Hold { frames, .. } => format!("hold {}", frames.value),
            TimelineStmt::Play { name, .. } => format!("play `{}`", name.value),
        })
        .collect();
    parts.join(", ")
}

fn sequence(ast: &SceneAst, def: &Name) -> String {
    let Some(s) = ast.items.iter().find_map(|i| match i {
        Item::Sequence(s) if s.name.value == def.name => Some(s),
        _ => None,
    }) else {
        return String::new();
    };
    let length = s
        .length
        .as_ref()
        .map_or("no length (lasts to its last key or hold)".to_string(), |l| {
            format!("length {} (a cycle)", l.value)
        });
    format!("{length}\n\nkeys (relative): {}", timeline_times(&s.stmts))
}

fn cel(ast: &SceneAst, sheet: Option<&Sheet>, def: &Name) -> String {
    let mut position = 0;
    let mut found = None;
    for item in &ast.items {
        if let Item::Cel(c) = item {
            if c.name.value == def.name {
                found = Some((c, position));
                break;
            }
            position += 1;
        }
    }
    let Some((c, position)) = found else {
        return String::new();
    };
    let resolved = sheet.and_then(|s| s.cels.iter().find(|cel| cel.name == def.name));
    let level = match (resolved, c.levels.first()) {
        (Some(r), _) => format!("level {}", r.level),
        (None, Some(l)) => format!("level {}", l.value),
        (None, None) => format!("level {position} (its position among the cels)"),
    };
    let mut text = level;
    if let Some(s) = c.skeletons.first() {
        text.push_str(&format!(", bound to skeleton `{}`", s.value));
    }
    if let Some(ctl) = c.controls.first() {
        text.push_str(&format!(", driven by control sequence `{}`", ctl.value));
    }
    match resolved {
        Some(r) => {
            let frames: Vec<String> = r
                .keys
                .iter()
                .map(|k| format!("{} `{}`", k.frame, k.drawing_name))
                .collect();
            text.push_str(&format!("\n\nkey frames: {}", frames.join(", ")));
        }
        None => text.push_str(&format!("\n\nkeys as written: {}", timeline_times(&c.stmts))),
    }
    text
}
