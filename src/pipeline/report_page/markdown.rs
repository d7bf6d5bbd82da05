//! The report page as Markdown: the same content as the HTML, figures as image links.

use std::fmt::Write as _;

use super::Page;

/// A table cell: `|` escaped, line breaks flattened.
fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

fn table(out: &mut String, head: &[&str], rows: impl Iterator<Item = Vec<String>>) {
    let _ = writeln!(out, "| {} |", head.join(" | "));
    let _ = writeln!(out, "|{}", "---|".repeat(head.len()));
    for row in rows {
        let cells: Vec<String> = row.iter().map(|c| cell(c)).collect();
        let _ = writeln!(out, "| {} |", cells.join(" | "));
    }
    out.push('\n');
}

/// The whole page.
pub fn page(p: &Page) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "# {}: the EDEM experiments\n\nPipeline file `{}` (sha256 `{}`), seed {}, code \
         fingerprint `{}`; {} stages. Figures are in each stage's `figures/` folder beside this \
         file; `edem-pipe plot` redraws them from the cache.\n\n",
        p.pipeline,
        p.file,
        p.file_sha256,
        p.seed,
        p.code,
        p.stages.len()
    );
    if !p.cases.is_empty() {
        out.push_str("## Rupture experiments beside the paper (sections 6-7)\n\n");
        table(
            &mut out,
            &["case", "stage", "Vr, km/s", "Vr/Vp", "outcome", "the paper"],
            p.cases.iter().map(|r| r.to_vec()),
        );
    }
    if !p.crust.is_empty() {
        out.push_str("## Crust experiments beside the paper (sections 4-5)\n\n");
        table(
            &mut out,
            &["stage", "figure", "here", "the paper"],
            p.crust.iter().map(|r| r.to_vec()),
        );
    }
    out.push_str("## Stages\n\n");
    table(
        &mut out,
        &["stage", "kind", "this run", "key figure"],
        p.stages.iter().map(|s| {
            vec![
                s.name.clone(),
                s.kind.clone(),
                s.status.clone(),
                s.key_figure.clone(),
            ]
        }),
    );
    for s in &p.stages {
        let _ = writeln!(
            out,
            "## {}\n\n`{}` stage, needs: {}; {}.\n",
            s.name,
            s.kind,
            if s.needs.is_empty() {
                "nothing".to_string()
            } else {
                s.needs.join(", ")
            },
            s.status
        );
        for [title, about, png, _] in &s.figures {
            let _ = writeln!(out, "![{title}](<{png}>)\n\n*{title}: {about}*\n");
        }
        for m in &s.missing {
            let _ = writeln!(out, "Figure {m}\n");
        }
        if !s.summary.is_empty() {
            table(
                &mut out,
                &["figure", "value", "unit", "meaning", "the paper"],
                s.summary.iter().map(|r| r.to_vec()),
            );
        }
        if let Some(m) = &s.manifest {
            let _ = writeln!(
                out,
                "Key `{}`, code fingerprint `{}`, made in {} s.\n",
                m["key"].as_str().unwrap_or("-"),
                m["code_fingerprint"].as_str().unwrap_or("-"),
                m["wall_seconds"]
                    .as_f64()
                    .map(|w| format!("{w:.2}"))
                    .unwrap_or_else(|| "-".into())
            );
        }
    }
    out
}
