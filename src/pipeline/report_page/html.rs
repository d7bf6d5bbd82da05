//! The report page as HTML: one file, its style inline, figures linked relatively.

use std::fmt::Write as _;

use serde_json::Value;

use super::{Page, StagePage};

/// `<`, `>`, `&`, `"` escaped.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            c => out.push(c),
        }
    }
    out
}

/// A path in an attribute: each segment percent-encoded where a URL needs it.
fn href(path: &str) -> String {
    let mut out = String::new();
    for b in path.bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'_' | b'.' | b'/' | b'=' | b'~' => {
                out.push(b as char)
            }
            b => {
                let _ = write!(out, "%{b:02X}");
            }
        }
    }
    out
}

/// An anchor id for a stage.
pub fn anchor(name: &str) -> String {
    let mut out = String::from("stage-");
    for c in name.chars() {
        out.push(if c.is_ascii_alphanumeric() || c == '-' {
            c
        } else {
            '_'
        });
    }
    out
}

const STYLE: &str = "body{font-family:'DejaVu Sans',Verdana,sans-serif;margin:0;color:#222;\
line-height:1.4}nav{position:fixed;top:0;left:0;bottom:0;width:250px;overflow-y:auto;\
background:#f4f5f7;border-right:1px solid #ddd;padding:12px;font-size:13px;box-sizing:border-box}\
nav a{display:block;color:#1f4e99;text-decoration:none;padding:1px 0}\
nav .ran{font-weight:bold}nav .failed{color:#b00}\
main{margin-left:270px;padding:16px 28px;max-width:1200px}\
table{border-collapse:collapse;margin:8px 0 16px;font-size:13px}\
th,td{border:1px solid #ccc;padding:3px 7px;text-align:left;vertical-align:top}\
th{background:#eef0f3}td.n{text-align:right;white-space:nowrap}\
section{border-top:2px solid #ccd;margin-top:28px;padding-top:6px}\
figure{margin:10px 0 18px}figure img{max-width:100%;border:1px solid #ddd}\
figcaption{font-size:13px;color:#444}.missing{color:#b00;font-weight:bold}\
code{font-size:12px;background:#f2f2f2;padding:0 3px}details{margin:6px 0}\
pre{font-size:12px;background:#f6f6f6;padding:8px;overflow-x:auto}";

/// Marks a figure that did not load, and counts them: `body[data-images="loaded/all"]`.
const SCRIPT: &str = "window.addEventListener('load',function(){var all=document.images,ok=0;\
for(var i=0;i<all.length;i++){var im=all[i];if(im.complete&&im.naturalWidth>0){ok++;}else{\
var note=document.createElement('p');note.className='missing';\
note.textContent='figure not found: '+im.getAttribute('src')+' (edem-pipe plot redraws it)';\
im.parentNode.insertBefore(note,im);}}document.body.setAttribute('data-images',ok+'/'+all.length);});";

fn table(out: &mut String, head: &[&str], rows: &[Vec<String>], numeric: &[usize]) {
    out.push_str("<table><tr>");
    for h in head {
        let _ = write!(out, "<th>{}</th>", escape(h));
    }
    out.push_str("</tr>");
    for row in rows {
        out.push_str("<tr>");
        for (k, cell) in row.iter().enumerate() {
            let class = if numeric.contains(&k) {
                " class=\"n\""
            } else {
                ""
            };
            let _ = write!(out, "<td{class}>{}</td>", escape(cell));
        }
        out.push_str("</tr>");
    }
    out.push_str("</table>\n");
}

fn seconds(m: &Value, field: &str) -> String {
    m[field]
        .as_f64()
        .map(|s| format!("{s:.2} s"))
        .unwrap_or_else(|| "-".into())
}

fn provenance(out: &mut String, s: &StagePage) {
    let Some(m) = &s.manifest else {
        out.push_str("<p>No object in the cache: nothing to show.</p>\n");
        return;
    };
    let text = |f: &str| m[f].as_str().unwrap_or("-").to_string();
    let started = m["started_unix_s"]
        .as_f64()
        .map(|t| format!("{t:.0}"))
        .unwrap_or_default();
    let memory = m["peak_memory_bytes"]
        .as_f64()
        .map(|b| format!("{:.0} MB", b / 1e6))
        .unwrap_or_else(|| "-".into());
    let rows = vec![
        vec!["key".into(), text("key")],
        vec!["code fingerprint".into(), text("code_fingerprint")],
        vec!["outputs sha256".into(), text("outputs_sha256")],
        vec!["seed".into(), m["key_record"]["seed"].to_string()],
        vec!["wall time when made".into(), seconds(m, "wall_seconds")],
        vec!["CPU time".into(), seconds(m, "cpu_seconds")],
        vec!["started (unix s)".into(), started],
        vec!["threads".into(), m["threads"].to_string()],
        vec!["time steps".into(), m["steps"].to_string()],
        vec!["peak memory of the process".into(), memory],
    ];
    out.push_str("<details><summary>Provenance and parameters</summary>");
    table(out, &["", ""], &rows, &[]);
    let params = serde_json::to_string_pretty(&m["params"]).unwrap_or_default();
    let _ = writeln!(out, "<pre>{}</pre></details>", escape(&params));
}

fn stage(out: &mut String, s: &StagePage) {
    let _ = writeln!(
        out,
        "<section id=\"{}\"><h2>{}</h2><p><b>{}</b> stage; needs: {}; {}.<br>{}</p>",
        anchor(&s.name),
        escape(&s.name),
        escape(&s.kind),
        if s.needs.is_empty() {
            "nothing".into()
        } else {
            escape(&s.needs.join(", "))
        },
        escape(&s.status),
        escape(&s.key_figure)
    );
    for [title, about, png, svg] in &s.figures {
        let _ = writeln!(
            out,
            "<figure><a href=\"{}\"><img src=\"{}\" alt=\"{}\"></a>\
             <figcaption>{}: {} (<a href=\"{}\">SVG</a>)</figcaption></figure>",
            href(png),
            href(png),
            escape(title),
            escape(title),
            escape(about),
            href(svg)
        );
    }
    for m in &s.missing {
        let _ = writeln!(out, "<p>Figure {}</p>", escape(m));
    }
    if !s.summary.is_empty() {
        out.push_str("<h3>Summary</h3>\n");
        let rows: Vec<Vec<String>> = s.summary.iter().map(|r| r.to_vec()).collect();
        table(
            out,
            &["figure", "value", "unit", "meaning", "the paper"],
            &rows,
            &[1],
        );
    }
    if !s.tables.is_empty() {
        out.push_str("<details><summary>Tables (Parquet, in the stage's folder)</summary>");
        let rows: Vec<Vec<String>> = s
            .tables
            .iter()
            .map(|(n, r, c)| {
                vec![
                    format!("{}/{n}.parquet", s.folder),
                    r.to_string(),
                    c.join(", "),
                ]
            })
            .collect();
        table(
            out,
            &[
                "table",
                "rows",
                "columns [SI unit; none: a word or a yes/no]",
            ],
            &rows,
            &[1],
        );
        out.push_str("</details>\n");
    }
    provenance(out, s);
    out.push_str("</section>\n");
}

/// The whole page.
pub fn page(p: &Page) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <title>{} - edem-pipe report</title><style>{STYLE}</style></head><body>\n<nav><b>{}</b>\
         <a href=\"#top\">overview</a>",
        escape(&p.pipeline),
        escape(&p.pipeline)
    );
    for s in &p.stages {
        let class = if s.status.starts_with("ran") {
            "ran"
        } else if s.status.starts_with("FAILED") {
            "failed"
        } else {
            ""
        };
        let _ = write!(
            out,
            "<a class=\"{class}\" href=\"#{}\">{}</a>",
            anchor(&s.name),
            escape(&s.name)
        );
    }
    out.push_str("</nav>\n<main>\n");
    let _ = write!(
        out,
        "<h1 id=\"top\">{}: the EDEM experiments</h1>\n<p>Pipeline file <code>{}</code> \
         (sha256 <code>{}</code>), seed {}, code fingerprint <code>{}</code>; {} stages, each \
         below with its figures, summary and provenance. The figures are PNG files in each \
         stage's <code>figures/</code> folder beside this page (SVG beside each); \
         <code>edem-pipe plot</code> redraws them from the cache.</p>\n",
        escape(&p.pipeline),
        escape(&p.file),
        p.file_sha256,
        p.seed,
        p.code,
        p.stages.len()
    );
    if !p.cases.is_empty() {
        out.push_str("<h2>Rupture experiments beside the paper (sections 6-7)</h2>\n");
        let rows: Vec<Vec<String>> = p.cases.iter().map(|r| r.to_vec()).collect();
        table(
            &mut out,
            &["case", "stage", "Vr, km/s", "Vr/Vp", "outcome", "the paper"],
            &rows,
            &[2, 3],
        );
    }
    if !p.crust.is_empty() {
        out.push_str("<h2>Crust experiments beside the paper (sections 4-5)</h2>\n");
        let rows: Vec<Vec<String>> = p.crust.iter().map(|r| r.to_vec()).collect();
        table(
            &mut out,
            &["stage", "figure", "here", "the paper"],
            &rows,
            &[2],
        );
    }
    out.push_str("<h2>Stages</h2>\n");
    let rows: Vec<Vec<String>> = p
        .stages
        .iter()
        .map(|s| {
            vec![
                s.name.clone(),
                s.kind.clone(),
                s.status.clone(),
                s.key_figure.clone(),
            ]
        })
        .collect();
    table(
        &mut out,
        &["stage", "kind", "this run", "key figure"],
        &rows,
        &[],
    );
    for s in &p.stages {
        stage(&mut out, s);
    }
    let _ = write!(out, "</main>\n<script>{SCRIPT}</script>\n</body></html>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_and_paths_are_escaped() {
        assert_eq!(escape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
        assert_eq!(
            href("barrier/scale=beta/f x.png"),
            "barrier/scale=beta/f%20x.png"
        );
        assert_eq!(anchor("barrier[scale=beta]"), "stage-barrier_scale_beta_");
    }
}
