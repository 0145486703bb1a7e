//! `inbetween lsp` end to end: the binary is spawned and driven over stdio with scripted JSON-RPC
//! (initialize, didOpen with a broken scene, didChange fixing it, definition, references, hover,
//! completion, outline, formatting, shutdown and exit), and its answers are checked. Also measures
//! didChange → publishDiagnostics on `scenes/reference.dope` (run with `--nocapture` to see it).

use serde_json::{Value, json};
use std::time::{Duration, Instant};

#[path = "common/lsp_client.rs"]
mod lsp_client;
use lsp_client::Server;

impl Server {
    /// The next publishDiagnostics.
    fn diagnostics(&mut self) -> Value {
        loop {
            let m = self.next();
            if m["method"] == "textDocument/publishDiagnostics" {
                return m["params"].clone();
            }
        }
    }
}

const URI: &str = "file:///tmp/wave.dope";

const FIXED: &str = "film \"wave\" { size 64 x 48 frames 30 }
drawing arm_up { stroke (0,0) (10,10) }
drawing arm_down { use arm_up translate (0, 5) }
cel arm level 2 { key 0 arm_up ease-in-out key 24 arm_down }
";

impl Server {
    /// Replaces the document's text (as version `version`) and asks what completes right after
    /// `needle` in it: the labels offered.
    /// A server started and initialized, with the scene `name` open in a new folder that holds `files`
    /// (paths in it): the folder (kept while it is used), the scene's URI and the server.
    fn open_in_folder(files: &[(&str, &str)], name: &str, scene: &str) -> (tempfile::TempDir, String, Server) {
        let dir = tempfile::tempdir().unwrap();
        for (file, text) in files.iter().chain([&(name, scene)]) {
            let path = dir.path().join(file);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, text).unwrap();
        }
        let path = dir.path().join(name);
        let uri = format!("file://{}", path.display());
        let mut s = Server::start();
        s.request("initialize", json!({"capabilities": {}}));
        s.notify("initialized", json!({}));
        s.notify(
            "textDocument/didOpen",
            json!({"textDocument": {"uri": uri, "languageId": "dope", "version": 1, "text": scene}}),
        );
        (dir, uri, s)
    }

    fn complete_after_edit(&mut self, uri: &str, version: u32, text: &str, needle: &str) -> Vec<String> {
        self.notify(
            "textDocument/didChange",
            json!({"textDocument": {"uri": uri, "version": version}, "contentChanges": [{"text": text}]}),
        );
        let position = position(text, needle, needle.len());
        let items = self.request(
            "textDocument/completion",
            json!({"textDocument": {"uri": uri}, "position": position}),
        );
        let labels = items.as_array().unwrap().iter();
        labels.map(|i| i["label"].as_str().unwrap().to_string()).collect()
    }
}

fn position(text: &str, needle: &str, plus: usize) -> Value {
    let at = text.find(needle).expect("needle") + plus;
    let line = text[..at].matches('\n').count();
    let column = at - text[..at].rfind('\n').map_or(0, |i| i + 1);
    json!({"line": line, "character": column})
}

fn at(text: &str, needle: &str, plus: usize) -> Value {
    json!({"textDocument": {"uri": URI}, "position": position(text, needle, plus)})
}

#[test]
fn a_scripted_session() {
    let mut s = Server::start();
    let init = s.request(
        "initialize",
        json!({"processId": null, "rootUri": null, "capabilities": {}}),
    );
    let caps = &init["capabilities"];
    for cap in [
        "definitionProvider",
        "referencesProvider",
        "hoverProvider",
        "documentSymbolProvider",
        "documentFormattingProvider",
    ] {
        assert_eq!(caps[cap], json!(true), "{cap}: {init}");
    }
    assert!(caps["completionProvider"].is_object());
    s.notify("initialized", json!({}));

    // Broken: a misspelt drawing.
    let broken = FIXED.replace("key 24 arm_down", "key 24 arm_dwn");
    s.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": URI, "languageId": "dope", "version": 1, "text": broken}}),
    );
    let d = s.diagnostics();
    assert_eq!(d["uri"], URI);
    let list = d["diagnostics"].as_array().unwrap();
    assert_eq!(list.len(), 2, "{d}");
    // Warnings come too: `arm_down` is unused while the key misspells it.
    let w = list.iter().find(|d| d["severity"] == 2).expect("a warning");
    assert!(w["message"].as_str().unwrap().contains("never used"), "{w}");
    let e = list.iter().find(|d| d["severity"] == 1).expect("an error");
    assert_eq!(e["severity"], 1);
    assert_eq!(e["source"], "inbetween");
    assert!(e["message"].as_str().unwrap().contains("`arm_dwn`"), "{e}");
    assert_eq!(e["range"]["start"], position(&broken, "arm_dwn", 0));
    let related = e["relatedInformation"].as_array().expect("hints and related spans");
    assert!(
        related
            .iter()
            .any(|r| r["message"].as_str().unwrap().contains("arm_down")),
        "a did-you-mean hint: {e}"
    );

    // Fixed: the diagnostics clear.
    s.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": URI, "version": 2}, "contentChanges": [{"text": FIXED}]}),
    );
    let d = s.diagnostics();
    assert_eq!(d["diagnostics"], json!([]), "{d}");

    // Go to definition: from the key's drawing to the drawing, from `use` too.
    let def = s.request("textDocument/definition", at(FIXED, "key 24 arm_down", 9));
    assert_eq!(def["uri"], URI);
    assert_eq!(def["range"]["start"], position(FIXED, "drawing arm_down", 8));
    let def = s.request("textDocument/definition", at(FIXED, "use arm_up", 5));
    assert_eq!(def["range"]["start"], position(FIXED, "drawing arm_up", 8));

    // References of arm_up: its `use` and its key, and the definition when asked.
    let mut params = at(FIXED, "drawing arm_up", 9);
    params["context"] = json!({"includeDeclaration": true});
    let refs = s.request("textDocument/references", params);
    assert_eq!(refs.as_array().unwrap().len(), 3, "{refs}");

    // Hover: a drawing's counts, a cel's level and key frames, a law's formula.
    let hover = |s: &mut Server, needle: &str, plus: usize| -> String {
        let h = s.request("textDocument/hover", at(FIXED, needle, plus));
        assert_eq!(h["contents"]["kind"], "markdown");
        h["contents"]["value"].as_str().unwrap().to_string()
    };
    let text = hover(&mut s, "drawing arm_down", 10);
    assert!(text.contains("1 stroke, 0 fills"), "{text}");
    let text = hover(&mut s, "cel arm", 4);
    assert!(
        text.contains("level 2") && text.contains("0 `arm_up`, 24 `arm_down`"),
        "{text}"
    );
    let text = hover(&mut s, "ease-in-out", 2);
    assert!(text.contains("3u² − 2u³"), "{text}");

    // Completion after `key N`: the drawings.
    let edited = FIXED.replace("key 24 arm_down }", "key 24 arm_down key 28  }");
    let labels = s.complete_after_edit(URI, 3, &edited, "key 28 ");
    assert_eq!(labels, ["arm_up", "arm_down"]);
    s.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": URI, "version": 4}, "contentChanges": [{"text": FIXED}]}),
    );

    // The outline.
    let symbols = s.request("textDocument/documentSymbol", json!({"textDocument": {"uri": URI}}));
    let names: Vec<&str> = symbols
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["film \"wave\"", "arm_up", "arm_down", "arm"]);
    assert_eq!(symbols[3]["children"].as_array().unwrap().len(), 2);

    // Formatting: one edit, the whole text, the formatter's layout.
    let edits = s.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": URI}, "options": {"tabSize": 2, "insertSpaces": true}}),
    );
    let edits = edits.as_array().unwrap();
    assert_eq!(edits.len(), 1);
    assert_eq!(edits[0]["range"]["start"], json!({"line": 0, "character": 0}));
    let expected = inbetween::syntax::format(inbetween::diag::FileId(0), FIXED).unwrap();
    assert_eq!(edits[0]["newText"], expected);
    assert!(
        expected.contains("  key 0  arm_up   ease-in-out\n  key 24 arm_down\n"),
        "{expected}"
    );

    // Shutdown, then exit: the server ends cleanly.
    assert_eq!(s.request("shutdown", Value::Null), Value::Null);
    s.notify("exit", Value::Null);
    drop(s.stdin);
    let status = s.child.wait().unwrap();
    assert!(status.success(), "{status}");
}

#[test]
fn unknown_requests_get_an_error_not_a_crash() {
    let mut s = Server::start();
    s.request("initialize", json!({"capabilities": {}}));
    s.notify("initialized", json!({}));
    s.send(json!({"jsonrpc": "2.0", "id": 99, "method": "textDocument/rename", "params": {}}));
    let m = s.next();
    assert_eq!(m["id"], 99);
    assert_eq!(m["error"]["code"], -32601, "{m}");
    s.send(json!({"jsonrpc": "2.0", "id": 100, "method": "textDocument/hover", "params": {"bad": 1}}));
    let m = s.next();
    assert_eq!(m["error"]["code"], -32602, "{m}");
    assert_eq!(s.request("shutdown", Value::Null), Value::Null);
    s.notify("exit", Value::Null);
    assert!(s.child.wait().unwrap().success());
}

/// didChange → publishDiagnostics on the 35 kB reference scene, each change a different valid text
/// (the median of 15 is printed; the issue's target is 50 ms, the assertion leaves room for a busy
/// CI machine), and the formatter's time on the same text.
#[test]
fn latency_on_the_reference_scene() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/reference.dope");
    let text = std::fs::read_to_string(path).unwrap();
    let mut s = Server::start();
    s.request("initialize", json!({"capabilities": {}}));
    s.notify("initialized", json!({}));
    let uri = "file:///tmp/reference.dope";
    s.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": uri, "languageId": "dope", "version": 1, "text": text}}),
    );
    assert_eq!(s.diagnostics()["diagnostics"], json!([]));
    let mut times = Vec::new();
    for version in 2..17 {
        let changed = format!("{text}\n# edit {version}\n");
        let start = Instant::now();
        s.notify(
            "textDocument/didChange",
            json!({"textDocument": {"uri": uri, "version": version}, "contentChanges": [{"text": changed}]}),
        );
        let d = s.diagnostics();
        times.push(start.elapsed());
        assert_eq!(d["diagnostics"], json!([]));
    }
    times.sort();
    let median = times[times.len() / 2];
    let mut fmt_times: Vec<Duration> = (0..15)
        .map(|_| {
            let start = Instant::now();
            inbetween::syntax::format(inbetween::diag::FileId(0), &text).unwrap();
            start.elapsed()
        })
        .collect();
    fmt_times.sort();
    eprintln!(
        "lsp didChange → publishDiagnostics on reference.dope: median {:.1} ms (min {:.1}, max {:.1}); \
         fmt: median {:.1} ms",
        median.as_secs_f64() * 1e3,
        times[0].as_secs_f64() * 1e3,
        times[times.len() - 1].as_secs_f64() * 1e3,
        fmt_times[7].as_secs_f64() * 1e3
    );
    assert!(median < Duration::from_millis(500), "median {median:?}");
    assert_eq!(s.request("shutdown", Value::Null), Value::Null);
    s.notify("exit", Value::Null);
    assert!(s.child.wait().unwrap().success());
}

/// Two Inkscape layers of two filled and stroked circles and two polylines each (4 strokes, 2 fills).
const POSES_SVG: &str = r##"<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"
     width="200" height="100" viewBox="0 0 200 100">
  <g id="layer1" inkscape:label="up" inkscape:groupmode="layer">
    <circle id="head" cx="20" cy="20" r="10" fill="#ff0000" stroke="#000" stroke-width="2"/>
    <circle id="hand" cx="50" cy="20" r="5" fill="#00ff00" stroke="#000" stroke-width="2"/>
    <polyline id="arm" points="0,0 10,0 10,10" fill="none" stroke="#000"/>
    <polyline id="leg" points="0,50 10,50 10,60" fill="none" stroke="#000"/>
  </g>
  <g id="layer2" inkscape:label="down" inkscape:groupmode="layer">
    <circle id="head2" cx="20" cy="30" r="10" fill="#ff0000" stroke="#000" stroke-width="2"/>
    <circle id="hand2" cx="50" cy="30" r="5" fill="#00ff00" stroke="#000" stroke-width="2"/>
    <polyline id="arm2" points="0,10 10,10 10,20" fill="none" stroke="#000"/>
    <polyline id="leg2" points="0,60 10,60 10,70" fill="none" stroke="#000"/>
  </g>
</svg>
"##;

const POSES: &str = "film \"t\" { size 200 x 100 frames 20 }
drawings from \"poses.svg\"
drawing pose from \"poses.svg#layer1\"
cel c { key 0 pose key 10 down }
";

const MORE_SVG: &str = r##"<svg xmlns="http://www.w3.org/2000/svg" width="200" height="100">
  <g id="spare"><path d="M 0 0 L 10 10" stroke="#000" fill="none"/></g>
  <g id="layer3"><path d="M 0 5 L 10 15" stroke="#000" fill="none"/></g>
</svg>
"##;

const TWO_FILES: &str = "film \"t\" { size 200 x 100 frames 20 }
drawings from \"poses.svg\"
drawings from \"more.svg\"
cel c { key 0 up key 10 down }
cel d { key 0 layer3 }
";

/// The rest of issue 28's bug 3: each `drawings from` defines its own layers at its own line, a layer
/// no cel uses is known too (completion, hover), and go-to-definition also reaches the layer's start
/// tag in the SVG file.
#[test]
fn svg_layers_are_defined_at_their_own_file_and_in_it() {
    let (dir, uri, mut s) = Server::open_in_folder(
        &[("poses.svg", POSES_SVG), ("more.svg", MORE_SVG)],
        "scene.dope",
        TWO_FILES,
    );
    let at = |text: &str, needle: &str, plus: usize| json!({"textDocument": {"uri": uri}, "position": position(text, needle, plus)});
    let d = s.diagnostics();
    assert!(!d["diagnostics"].to_string().contains("\"severity\":1"), "{d}");

    let def = s.request("textDocument/definition", at(TWO_FILES, "layer3 }", 2));
    assert_eq!(
        def[0]["range"]["start"],
        position(TWO_FILES, "\"more.svg\"", 0),
        "{def}"
    );
    let svg = format!("file://{}", dir.path().join("more.svg").display());
    assert_eq!(def[1]["uri"], svg.as_str(), "{def}");
    assert_eq!(def[1]["range"]["start"], json!({"line": 2, "character": 2}), "{def}");
    let def = s.request("textDocument/definition", at(TWO_FILES, "down }", 2));
    assert_eq!(
        def[0]["range"]["start"],
        position(TWO_FILES, "\"poses.svg\"", 0),
        "{def}"
    );
    assert_eq!(def[1]["range"]["start"], json!({"line": 8, "character": 2}), "{def}");

    let edited = TWO_FILES.replace("key 0 layer3 }", "key 0 layer3 key 5  }");
    let labels = s.complete_after_edit(&uri, 2, &edited, "key 5 ");
    assert!(labels.iter().any(|l| l == "spare"), "the unused layer: {labels:?}");
    let h = s.request("textDocument/hover", at(&edited, "\"more.svg\"", 2));
    let text = h["contents"]["value"].as_str().unwrap_or_default();
    assert!(
        text.contains("`spare`") && text.contains("1 stroke, 0 fills; from `more.svg#spare` (line 2)"),
        "{text}"
    );

    // An error elsewhere: resolve still says what the files define.
    let broken = TWO_FILES.replace("key 0 layer3", "key 0 layer3 key 5 nowhere");
    s.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 3}, "contentChanges": [{"text": broken}]}),
    );
    let d = s.diagnostics();
    assert!(d["diagnostics"].to_string().contains("nowhere"), "{d}");
    let def = s.request("textDocument/definition", at(&broken, "layer3 key", 2));
    assert_eq!(def[0]["range"]["start"], position(&broken, "\"more.svg\"", 0), "{def}");

    assert_eq!(s.request("shutdown", Value::Null), Value::Null);
    s.notify("exit", Value::Null);
    assert!(s.child.wait().unwrap().success());
}

/// Drawings from SVG (issue 28, bug 3): `drawing pose from "…#layer1"` hovers with the layer's counts,
/// and a name made by `drawings from` is defined at that line, referenced, completed and hovered —
/// also after an edit that breaks the scene, with what the last check knew.
#[test]
fn svg_drawings_are_known() {
    let (_dir, uri, mut s) = Server::open_in_folder(&[("poses.svg", POSES_SVG)], "scene.dope", POSES);
    let at = |text: &str, needle: &str, plus: usize| json!({"textDocument": {"uri": uri}, "position": position(text, needle, plus)});
    let d = s.diagnostics();
    let errors: Vec<&Value> = d["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|d| d["severity"] == 1)
        .collect();
    assert!(errors.is_empty(), "the scene checks: {d}");

    let hover = |s: &mut Server, text: &str, needle: &str, plus: usize| -> String {
        let h = s.request("textDocument/hover", at(text, needle, plus));
        h["contents"]["value"].as_str().unwrap_or_default().to_string()
    };
    let text = hover(&mut s, POSES, "key 0 pose", 7);
    assert!(
        text.contains("4 strokes, 2 fills") && text.contains("poses.svg#layer1"),
        "{text}"
    );
    let text = hover(&mut s, POSES, "down }", 2);
    assert!(
        text.contains("4 strokes, 2 fills") && text.contains("poses.svg"),
        "{text}"
    );
    assert!(!text.contains("not defined"), "{text}");

    let from = position(POSES, "\"poses.svg\"", 0);
    let def = s.request("textDocument/definition", at(POSES, "down }", 2));
    assert_eq!(def[0]["range"]["start"], from, "{def}");
    let mut params = at(POSES, "down }", 2);
    params["context"] = json!({"includeDeclaration": true});
    let refs = s.request("textDocument/references", params);
    assert_eq!(refs.as_array().unwrap().len(), 2, "the key and the `from` line: {refs}");

    let edited = POSES.replace("key 10 down }", "key 10 down key 15  }");
    let labels = s.complete_after_edit(&uri, 2, &edited, "key 15 ");
    assert!(
        labels.iter().any(|l| l == "pose") && labels.iter().any(|l| l == "down"),
        "{labels:?}"
    );

    // An error elsewhere: no sheet, but the SVG's drawing is still defined where it was.
    let broken = POSES.replace("key 0 pose", "key 0 pose key 5 nowhere");
    s.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": uri, "version": 3}, "contentChanges": [{"text": broken}]}),
    );
    let d = s.diagnostics();
    assert!(d["diagnostics"].to_string().contains("nowhere"), "{d}");
    let def = s.request("textDocument/definition", at(&broken, "down }", 2));
    assert_eq!(def[0]["range"]["start"], from, "{def}");
    let text = hover(&mut s, &broken, "down }", 2);
    assert!(text.contains("4 strokes, 2 fills"), "{text}");

    assert_eq!(s.request("shutdown", Value::Null), Value::Null);
    s.notify("exit", Value::Null);
    assert!(s.child.wait().unwrap().success());
}

/// The language server takes no command line: the project's settings file (`inbetween.project`) lets a
/// scene read a folder besides its own, as `--allow-path` does for the commands.
#[test]
fn the_language_server_reads_the_project_settings_file() {
    let scene = "film \"t\" { size 64 x 48 frames 2 }\ninclude \"../library/set.dope\"\n";
    let set = "drawing a { stroke (0,0) (9,9) }\ncel c { key 0 a }\n";
    let (_dir, _, mut s) = Server::open_in_folder(
        &[
            ("library/set.dope", set),
            ("p/inbetween.project", "allow-path ../library\n"),
        ],
        "p/scene.dope",
        scene,
    );
    let d = s.diagnostics();
    assert_eq!(d["diagnostics"], json!([]), "{d}");
    let (_dir, _, mut s) = Server::open_in_folder(&[("library/set.dope", set)], "p/scene.dope", scene);
    let d = s.diagnostics();
    assert!(
        d["diagnostics"].to_string().contains("leaves the scene"),
        "refused without it: {d}"
    );
}
