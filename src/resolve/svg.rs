//! An SVG file as `artwork` reads it, parsed once however many drawings take from it: usvg's tree (of
//! the text with every hidden layer shown), and what roxmltree sees that usvg does not keep: the
//! layers with their Inkscape labels, each id's line and column, and the elements usvg drops.

use std::collections::HashMap;
use std::path::PathBuf;

/// An SVG file, parsed once however many drawings take from it.
pub(super) struct Document {
    pub(super) tree: usvg::Tree,
    /// The ids of the root's `<g>` children (Inkscape's layers), in document order, with their labels.
    pub(super) layers: Vec<(String, Option<String>)>,
    /// `inkscape:label` → id, for `#label`.
    pub(super) labels: HashMap<String, String>,
    /// Each id → the line and column of its element's start tag.
    pub(super) positions: HashMap<String, (u32, u32)>,
    /// The file as read.
    pub(super) path: PathBuf,
    /// What usvg drops without a trace (`<text>`, `<image>`, `<foreignObject>`) or what is ignored
    /// (`vector-effect: non-scaling-stroke`): the element as named in messages, what happens to it,
    /// and the ids of the elements that contain it.
    pub(super) dropped: Vec<(String, String, Vec<String>)>,
    /// What lies directly under `<svg>` but in no layer `drawings from` takes: a shape outside the
    /// layers, a layer without an id (as named in messages, and whether it is a layer).
    pub(super) outside: Vec<(String, bool)>,
}

/// The elements that draw something (or hold what does), as `<svg>`'s children: outside the layers,
/// `drawings from` would leave them out.
const DRAWN: [&str; 11] = [
    "path", "rect", "circle", "ellipse", "line", "polyline", "polygon", "use", "text", "image", "g",
];

/// Whether an element's stroke keeps its width on screen (`vector-effect="non-scaling-stroke"`, as an
/// attribute or in its `style`), which a drawing's strokes cannot say.
fn non_scaling(node: roxmltree::Node) -> bool {
    let in_style = node.attribute("style").is_some_and(|style| {
        style.split(';').any(|declaration| {
            declaration
                .split_once(':')
                .is_some_and(|(p, v)| p.trim() == "vector-effect" && v.trim() == "non-scaling-stroke")
        })
    });
    in_style
        || node
            .attribute("vector-effect")
            .is_some_and(|v| v.trim() == "non-scaling-stroke")
}

const INKSCAPE: &str = "http://www.inkscape.org/namespaces/inkscape";

/// Why a file is not SVG, and where in it (line, column) when the XML says.
pub(super) struct Invalid {
    pub(super) at: Option<(u32, u32)>,
    pub(super) why: String,
}

impl From<String> for Invalid {
    fn from(why: String) -> Invalid {
        Invalid { at: None, why }
    }
}

impl From<roxmltree::Error> for Invalid {
    fn from(e: roxmltree::Error) -> Invalid {
        let pos = e.pos();
        let text = e.to_string();
        // roxmltree ends its message with ` at LINE:COLUMN`, which the path says instead.
        let why = text.strip_suffix(&format!(" at {pos}")).unwrap_or(&text).to_string();
        Invalid {
            at: Some((pos.row, pos.col)),
            why,
        }
    }
}

pub(super) fn parse(bytes: &[u8], path: &std::path::Path) -> Result<Document, Invalid> {
    let text = std::str::from_utf8(bytes).map_err(|e| format!("byte {} is not UTF-8", e.valid_up_to()))?;
    let xml_options = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    let xml = roxmltree::Document::parse_with_options(text, xml_options)?;
    // usvg leaves out what `display:none` hides, but a hidden layer is a key drawing kept out of the
    // animator's way: the layers are shown, in a copy of the text of the same length (positions kept).
    let shown;
    let xml = match unhidden(&xml, text) {
        Some(copy) => {
            shown = copy;
            roxmltree::Document::parse_with_options(&shown, xml_options)?
        }
        None => xml,
    };
    let root = xml.root_element();
    if root.tag_name().name() != "svg" {
        return Err(format!("its root element is `<{}>`, not `<svg>`", root.tag_name().name()).into());
    }
    let mut layers = Vec::new();
    let mut labels = HashMap::new();
    let mut positions = HashMap::new();
    let mut dropped = Vec::new();
    let mut outside = Vec::new();
    for node in root.descendants().filter(roxmltree::Node::is_element) {
        let id = node.attribute("id");
        if let Some(id) = id {
            let pos = xml.text_pos_at(node.range().start);
            positions.entry(id.to_string()).or_insert((pos.row, pos.col));
        }
        if let (Some(id), Some(label)) = (id, node.attribute((INKSCAPE, "label"))) {
            labels.entry(label.to_string()).or_insert_with(|| id.to_string());
        }
        let tag = node.tag_name().name();
        let pos = xml.text_pos_at(node.range().start);
        let named = match id {
            Some(id) => format!("`{id}` (line {})", pos.row),
            None => format!("the `<{tag}>` at line {}, column {}", pos.row, pos.col),
        };
        if node.parent() == Some(root) {
            match (tag, id) {
                ("g", Some(id)) => {
                    layers.push((id.to_string(), node.attribute((INKSCAPE, "label")).map(str::to_string)));
                }
                ("g", None) => outside.push((named.clone(), true)),
                (tag, _) if DRAWN.contains(&tag) => outside.push((named.clone(), false)),
                _ => {}
            }
        }
        let what = match tag {
            "text" => "text (convert it to paths: Inkscape's Path > Object to Path), dropped",
            "image" => "a raster image, dropped",
            "foreignObject" => "a foreign object, dropped",
            _ if non_scaling(node) => {
                "`vector-effect: non-scaling-stroke`, ignored (its width scales with the drawing)"
            }
            _ => continue,
        };
        let ancestors = node
            .ancestors()
            .filter_map(|a| a.attribute("id").map(str::to_string))
            .collect();
        dropped.push((named, what.to_string(), ancestors));
    }
    // No file is read on the SVG's behalf (see the module docs); embedded images are dropped too.
    let options = usvg::Options {
        image_href_resolver: usvg::ImageHrefResolver {
            resolve_data: Box::new(|_, _, _| None),
            resolve_string: Box::new(|_, _| None),
        },
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_xmltree(&xml, &options).map_err(|e| e.to_string())?;
    Ok(Document {
        tree,
        layers,
        labels,
        positions,
        path: path.to_path_buf(),
        dropped,
        outside,
    })
}

/// The text with every layer shown, or `None` when none is hidden: a layer is a `<g>` under the root
/// or one Inkscape calls a layer (`inkscape:groupmode="layer"`), hidden by `display="none"` or by
/// `display:none` in its `style`. Each of those is overwritten with spaces, so every line and column
/// stays where it was.
fn unhidden(xml: &roxmltree::Document, text: &str) -> Option<String> {
    let root = xml.root_element();
    let mut blanks: Vec<std::ops::Range<usize>> = Vec::new();
    let layers = root.descendants().filter(|n| {
        n.is_element()
            && n.tag_name().name() == "g"
            && (n.parent() == Some(root) || n.attribute((INKSCAPE, "groupmode")) == Some("layer"))
    });
    for layer in layers {
        for attribute in layer.attributes() {
            let range = attribute.range_value();
            let Some(raw) = text.get(range.clone()) else { continue };
            match attribute.name() {
                "display" if attribute.namespace().is_none() && raw.trim() == "none" => {
                    blanks.push(attribute.range());
                }
                "style" if attribute.namespace().is_none() => {
                    let mut at = range.start;
                    for declaration in raw.split_inclusive(';') {
                        let end = at + declaration.len();
                        let body = declaration.trim_end_matches(';');
                        if let Some((property, value)) = body.split_once(':')
                            && property.trim() == "display"
                            && value.split_whitespace().next() == Some("none")
                        {
                            blanks.push(at..at + body.len());
                        }
                        at = end;
                    }
                }
                _ => {}
            }
        }
    }
    if blanks.is_empty() {
        return None;
    }
    let mut shown = text.to_string();
    for range in blanks {
        let spaces = " ".repeat(range.len());
        shown.replace_range(range, &spaces);
    }
    Some(shown)
}
