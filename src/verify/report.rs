//! Verdicts → words: the line printed per frame, the summary, a self-contained HTML report and JUnit
//! XML.

use super::{Change, FrameResult, Verdict};
use base64::Engine;
use std::fmt::Write;

/// The line printed for a result, with why the frame changed when the golden's key tells.
pub fn describe(r: &FrameResult) -> String {
    let mut line = verdict_line(r);
    if let Some(change) = r.change {
        line.push_str(" — ");
        line.push_str(&change_words(change));
    }
    line
}

/// Why a frame differs from its golden, in words.
pub fn change_words(change: Change) -> String {
    match change {
        Change::Scene => {
            "scene changed: the frame's inputs are not the golden's (re-bless with --update if intended)".into()
        }
        Change::Renderer => "renderer changed: the same inputs as the golden, other pixels (a regression)".into(),
        Change::Output { was } => format!(
            "renderer's output version changed: the goldens were blessed by version {was}, this is version {} (re-bless with --update if intended)",
            crate::export::OUTPUT_VERSION
        ),
    }
}

fn verdict_line(r: &FrameResult) -> String {
    let at = match r.frame {
        Some(f) => format!("{} frame {f}", r.scene),
        None => r.scene.clone(),
    };
    let golden = r.golden.display();
    match &r.verdict {
        Verdict::Pass { difference, ssim } => {
            let mut s = format!("pass     {at}");
            if difference.pixels > 0 {
                let _ = write!(s, " ({}, within the allowance", pixels_differ(difference.pixels));
                if let Some(v) = ssim {
                    let _ = write!(s, "; ssim {v:.5}");
                }
                s.push(')');
            }
            s
        }
        Verdict::Fail { difference, ssim, diff } => format!(
            "FAIL     {at}: {} (largest {}{}); diff written to {}",
            pixels_differ(difference.pixels),
            difference
                .linear
                .map_or(format!("channel difference {}", difference.largest), |v| format!(
                    "linear difference {v:.5}"
                )),
            ssim.map_or(String::new(), |v| format!(", ssim {v:.5}")),
            diff.display()
        ),
        Verdict::SizeChanged { expected, actual } => format!(
            "FAIL     {at}: the frame is {} x {} but the golden {golden} is {} x {}",
            actual.0, actual.1, expected.0, expected.1
        ),
        Verdict::Missing => format!("FAIL     {at}: no golden at {golden} (bless it with --update)"),
        Verdict::Unreadable(e) => format!("FAIL     {at}: cannot read the golden {golden}: {e}"),
        Verdict::Stale => format!("FAIL     {at}: the golden {golden} is verified by no frame of the scene"),
        Verdict::Updated { was: None } => format!("new      {at}: wrote {golden}"),
        Verdict::Updated { was: Some(d) } => {
            format!(
                "updated  {at}: {} (largest channel difference {}); wrote {golden}",
                pixels_differ(d.pixels),
                d.largest
            )
        }
        Verdict::Removed => format!("removed  {at}: {golden} was verified by no frame"),
    }
}

fn pixels_differ(n: u64) -> String {
    if n == 1 {
        "1 pixel differs".into()
    } else {
        format!("{n} pixels differ")
    }
}

/// Counts of a run.
pub fn summary(results: &[FrameResult]) -> String {
    let failed = results.iter().filter(|r| !r.verdict.passed()).count();
    let updated = results
        .iter()
        .filter(|r| matches!(r.verdict, Verdict::Updated { .. } | Verdict::Removed))
        .count();
    let passed = results.len() - failed - updated;
    let mut s = format!("{passed} passed, {failed} failed");
    if updated > 0 {
        let _ = write!(s, ", {updated} updated");
    }
    s
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// A self-contained HTML page: a summary table and, for each failing frame, expected | diff | actual.
pub fn html_report(results: &[FrameResult]) -> String {
    let b64 = |png: &[u8]| base64::engine::general_purpose::STANDARD.encode(png);
    let mut h = String::from(
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>inbetween verify</title>\n<style>\
         body{font:14px system-ui,sans-serif;margin:2em;color:#222}table{border-collapse:collapse}\
         td,th{border:1px solid #ccc;padding:4px 8px;text-align:left}.fail{color:#b00;font-weight:bold}\
         .pass{color:#070}figure{margin:1em 0}img{max-width:100%;image-rendering:pixelated;border:1px solid #ccc}\
         </style></head><body>\n<h1>inbetween verify</h1>\n",
    );
    let _ = writeln!(
        h,
        "<p>{}</p>\n<table><tr><th>scene</th><th>frame</th><th>result</th><th>details</th></tr>",
        escape(&summary(results))
    );
    for r in results {
        let class = if r.verdict.passed() { "pass" } else { "fail" };
        let word = if r.verdict.passed() { "pass" } else { "fail" };
        let frame = r.frame.map_or("—".to_string(), |f| f.to_string());
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{frame}</td><td class=\"{class}\">{word}</td><td>{}</td></tr>",
            escape(&r.scene),
            escape(&describe(r))
        );
    }
    h.push_str("</table>\n");
    for r in results.iter().filter(|r| !r.verdict.passed()) {
        if let (Some(frame), Some([expected, diff, actual])) = (r.frame, &r.images) {
            let _ = writeln!(
                h,
                "<h2 id=\"{0}-{frame}\">{0} frame {frame}</h2>\n<p>{1}</p>\n<figure><img alt=\"expected | diff | actual\" \
                 src=\"data:image/png;base64,{2}\"><figcaption>expected | diff | actual</figcaption></figure>",
                escape(&r.scene),
                escape(&describe(r)),
                b64(diff)
            );
            let _ = writeln!(
                h,
                "<details><summary>expected and actual alone</summary><img alt=\"expected\" src=\"data:image/png;base64,{}\"> \
                 <img alt=\"actual\" src=\"data:image/png;base64,{}\"></details>",
                b64(expected),
                b64(actual)
            );
        }
    }
    h.push_str("</body></html>\n");
    h
}

/// JUnit XML: one test suite per scene, one test case per frame.
pub fn junit(results: &[FrameResult]) -> String {
    let mut scenes: Vec<&str> = results.iter().map(|r| r.scene.as_str()).collect();
    scenes.dedup();
    let failures = results.iter().filter(|r| !r.verdict.passed()).count();
    let mut x = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"inbetween verify\" tests=\"{}\" failures=\"{failures}\">\n",
        results.len()
    );
    for scene in scenes {
        let cases: Vec<&FrameResult> = results.iter().filter(|r| r.scene == scene).collect();
        let failed = cases.iter().filter(|r| !r.verdict.passed()).count();
        let _ = writeln!(
            x,
            "  <testsuite name=\"{}\" tests=\"{}\" failures=\"{failed}\">",
            escape(scene),
            cases.len()
        );
        for r in cases {
            let name = r
                .frame
                .map_or_else(|| format!("golden {}", r.golden.display()), |f| format!("frame {f}"));
            let _ = write!(
                x,
                "    <testcase classname=\"{}\" name=\"{}\"",
                escape(scene),
                escape(&name)
            );
            if r.verdict.passed() {
                x.push_str("/>\n");
            } else {
                let kind = match r.change {
                    Some(Change::Scene) => " type=\"scene-changed\"",
                    Some(Change::Renderer) => " type=\"renderer-changed\"",
                    Some(Change::Output { .. }) => " type=\"output-version-changed\"",
                    None => "",
                };
                let _ = writeln!(
                    x,
                    ">\n      <failure{kind} message=\"{}\"/>\n    </testcase>",
                    escape(&describe(r))
                );
            }
        }
        x.push_str("  </testsuite>\n");
    }
    x.push_str("</testsuites>\n");
    x
}
