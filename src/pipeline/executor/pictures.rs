//! A stage's pictures: the figures its kind declares (`stages/figures`), drawn from its tables
//! into its object's `figures/` folder as PNG and SVG, with `figures/index.json` listing what
//! was drawn, what had nothing to show and what failed. They are a view of the tables, not
//! part of what the key covers: the outputs hash (and so every downstream key) leaves them
//! out, and a run redraws the figures of a cached object whose `index.json` names another
//! drawing code (`EDEM_FIGURES_FINGERPRINT`, from build.rs). A figure that fails to draw is
//! reported and never fails the stage.

use std::fs;
use std::io;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use super::object::{load_tables, read_manifest};
use crate::pipeline::dag::Dag;
use crate::pipeline::spec::Pipeline;
use crate::report::chart::Figure;
use crate::stages::StageKind;
use crate::stages::figures::{self, Input};
use crate::tables::Table;

/// The fingerprint of the code that draws figures.
pub const FIGURES_FINGERPRINT: &str = env!("EDEM_FIGURES_FINGERPRINT");

/// The folder of an object that holds its figures.
pub const FOLDER: &str = "figures";

/// What a stage's figures came to.
#[derive(Debug, Default)]
pub struct Drawn {
    /// (name, title) of each figure written.
    pub figures: Vec<(String, String)>,
    /// (name, why) of each figure that could not be drawn.
    pub failed: Vec<(String, String)>,
}

/// Draws one figure, a panic in the drawing library taken as its failure.
fn draw_one(name: &str, input: &Input) -> Result<Option<Figure>, String> {
    catch_unwind(AssertUnwindSafe(|| figures::draw(&[name], input)))
        .unwrap_or_else(|_| Err(format!("figure {name}: the drawing code panicked")))
        .map(|mut v| v.pop())
}

/// Draws the figures of `kind` from `input` into `dir/figures` (replaced as a whole).
pub fn draw(dir: &Path, kind: &StageKind, input: &Input) -> io::Result<Drawn> {
    let temp = dir.join(format!(".{FOLDER}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&temp);
    fs::create_dir_all(&temp)?;
    let mut drawn = Drawn::default();
    let mut index = Vec::new();
    let mut nothing = Vec::new();
    for name in kind.figures {
        let about = figures::figure_kind(name).map(|k| k.about).unwrap_or("");
        match draw_one(name, input).and_then(|f| match f {
            Some(f) => f.write(&temp).map(|()| Some(f)),
            None => Ok(None),
        }) {
            Ok(Some(f)) => {
                index.push(json!({
                    "name": f.name, "title": f.title, "about": about,
                    "png": format!("{}.png", f.name), "svg": format!("{}.svg", f.name),
                }));
                drawn.figures.push((f.name.clone(), f.title.clone()));
            }
            Ok(None) => nothing.push(json!(name)),
            Err(e) => drawn.failed.push((name.to_string(), e)),
        }
    }
    let failed: Vec<Value> = drawn
        .failed
        .iter()
        .map(|(n, e)| json!({"name": n, "error": e}))
        .collect();
    let text = serde_json::to_string_pretty(&json!({
        "figures_fingerprint": FIGURES_FINGERPRINT,
        "figures": index,
        "nothing_to_show": nothing,
        "failed": failed,
    }))
    .map_err(io::Error::other)?;
    fs::write(temp.join("index.json"), text)?;
    replace(&temp, &dir.join(FOLDER))?;
    Ok(drawn)
}

/// Puts the folder `new` where `target` is: the old one moved aside first, then removed.
fn replace(new: &Path, target: &Path) -> io::Result<()> {
    let old = target.with_file_name(format!(".{FOLDER}-old-{}", std::process::id()));
    if target.exists() {
        let _ = fs::remove_dir_all(&old);
        fs::rename(target, &old)?;
    }
    let moved = fs::rename(new, target);
    let _ = fs::remove_dir_all(&old);
    moved
}

/// The figures index of an object, if its figures were drawn.
pub fn index(dir: &Path) -> Option<Value> {
    let text = fs::read_to_string(dir.join(FOLDER).join("index.json")).ok()?;
    serde_json::from_str(&text).ok()
}

/// Whether an object's figures were drawn by this binary's drawing code.
pub fn current(dir: &Path) -> bool {
    index(dir).is_some_and(|i| i["figures_fingerprint"] == FIGURES_FINGERPRINT)
}

/// The tables of the stages stage `s` needs, from their objects.
pub fn upstream_tables(
    p: &Pipeline,
    dag: &Dag,
    s: usize,
    dirs: &[Option<PathBuf>],
) -> io::Result<Vec<(String, Vec<Table>)>> {
    let mut out = Vec::new();
    for &u in &dag.upstream[s] {
        if let Some(d) = &dirs[u] {
            out.push((p.stages[u].name.clone(), load_tables(d)?));
        }
    }
    Ok(out)
}

/// What the figures of stage `s` are drawn from, read from the cache: its object's folder,
/// its tables, the tables of the stages it needs and its parameters.
struct Cached {
    dir: PathBuf,
    tables: Vec<Table>,
    upstream: Vec<(String, Vec<Table>)>,
    params: Value,
}

impl Cached {
    fn read(p: &Pipeline, dag: &Dag, s: usize, dirs: &[Option<PathBuf>]) -> io::Result<Cached> {
        let dir = dirs[s]
            .clone()
            .ok_or_else(|| io::Error::other("the stage has no object"))?;
        Ok(Cached {
            tables: load_tables(&dir)?,
            upstream: upstream_tables(p, dag, s, dirs)?,
            params: read_manifest(&dir)?["params"].clone(),
            dir,
        })
    }

    fn input<'a>(&'a self, stage: &'a str) -> Input<'a> {
        Input {
            stage,
            tables: &self.tables,
            upstream: &self.upstream,
            params: &self.params,
        }
    }
}

/// Redraws the figures of stage `s`'s object from its cached tables.
pub fn redraw(p: &Pipeline, dag: &Dag, s: usize, dirs: &[Option<PathBuf>]) -> io::Result<Drawn> {
    let stage = &p.stages[s];
    let cached = Cached::read(p, dag, s, dirs)?;
    draw(&cached.dir, stage.kind, &cached.input(&stage.name))
}

/// Draws the figures of every finished stage whose figures are missing or were drawn by other
/// code (a cache made by an older binary); `log` hears of each figure that failed.
pub fn refresh(p: &Pipeline, dag: &Dag, dirs: &[Option<PathBuf>], log: &(dyn Fn(&str) + Sync)) {
    for (s, dir) in dirs.iter().enumerate() {
        let Some(dir) = dir else { continue };
        if p.stages[s].kind.figures.is_empty() || current(dir) {
            continue;
        }
        match redraw(p, dag, s, dirs) {
            Ok(drawn) => report(&p.stages[s].name, &drawn, log),
            Err(e) if super::read_only(&e) => {
                log(&format!(
                    "the cache is read-only ({e}): figures drawn by other code were not redrawn"
                ));
                return;
            }
            Err(e) => log(&format!("{:<16} figures not drawn: {e}", p.stages[s].name)),
        }
    }
}

/// Logs the figures that failed.
pub fn report(stage: &str, drawn: &Drawn, log: &(dyn Fn(&str) + Sync)) {
    for (name, why) in &drawn.failed {
        log(&format!("{stage:<16} figure {name} not drawn: {why}"));
    }
}

/// The figure `name` of stage `s`, drawn from its cached tables (None: its tables hold
/// nothing it could show).
pub fn figure_of(
    p: &Pipeline,
    dag: &Dag,
    s: usize,
    dirs: &[Option<PathBuf>],
    name: &str,
) -> io::Result<Option<Figure>> {
    let cached = Cached::read(p, dag, s, dirs)?;
    draw_one(name, &cached.input(&p.stages[s].name)).map_err(io::Error::other)
}

/// Writes `figure` to `out`, PNG or SVG by its extension, through a temporary file.
pub fn write_figure(figure: &Figure, out: &Path) -> io::Result<()> {
    let ext = out.extension().and_then(|e| e.to_str()).unwrap_or("");
    let temp = out.with_file_name(format!(
        ".{}.{}.{ext}",
        out.file_name().and_then(|n| n.to_str()).unwrap_or("figure"),
        std::process::id()
    ));
    let drawn = match ext {
        "png" => figure.png(&temp),
        "svg" => figure.svg(&temp),
        _ => Err(format!(
            "{}: a figure is written as .png or .svg",
            out.display()
        )),
    };
    drawn.map_err(io::Error::other)?;
    fs::rename(&temp, out)
}
