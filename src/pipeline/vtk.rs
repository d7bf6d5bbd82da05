//! `edem-pipe export vtk`: a stage's model as VTK XML PolyData (.vtp) for ParaView, one set of
//! files per frame and a .pvd time series over them. Per frame:
//! - `elements_NNNN.vtp`: each element a point (a vertex cell) with `id`, `radius` (m),
//!   `velocity` (m/s, 3 components, y = 0), `omega` (rad/s), `division`, `support` (1 for a
//!   prescribed or anchored element) and `group` (an index into the groups listed in the
//!   file's comment and the .pvd's);
//! - `pore_springs_NNNN.vtp`: each pore spring a line between its elements' centres, with
//!   `state` (0 intact, 1 cracked or weakened at that time) and `cause` (0 none, 1 tension,
//!   2 shear, 3 incited, 4 other);
//! - `cracks_NNNN.vtp`: each crack so far a point at its position, with `time_s` and `cause`.
//!
//! x maps to VTK's x and z to VTK's y (the model's plane). A stage that recorded frames
//! (`frames: {every: ..}`) gives one set per frame; any other its end state (or the state it
//! was given, for a stage that hands none on). Files are written ASCII: small, diffable, read
//! by ParaView and by VTK's own reader (tests/it/vtk_export.rs).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use crate::tables::{Columns, Table};

/// The cause codes of `cause` arrays.
pub const CAUSES: [&str; 5] = ["none", "tension", "shear", "incited", "other"];

fn cause_code(cause: &str) -> u8 {
    match cause {
        "" => 0,
        "tension" => 1,
        "shear" => 2,
        "incited" => 3,
        _ => 4,
    }
}

/// The cause codes of a table's `cause` column.
fn causes(c: &Columns) -> io::Result<Vec<u8>> {
    let words = c.strings("cause").map_err(io_err)?;
    Ok(words.iter().map(|w| cause_code(w)).collect())
}

/// One frame's element state.
struct Frame {
    time: f64,
    step: u64,
    x: Vec<f64>,
    z: Vec<f64>,
    vx: Vec<f64>,
    vz: Vec<f64>,
    omega: Vec<f64>,
}

/// What the export is made from.
pub struct Model<'a> {
    /// The elements' static properties and (without frames) their state.
    pub elements: &'a Table,
    /// The pore springs as the stage started (or ended, if it started with none).
    pub pore_springs: Option<&'a Table>,
    /// The stage's cracks.
    pub cracks: Option<&'a Table>,
    /// The stage's frames.
    pub frames: Option<&'a Table>,
}

fn io_err(e: impl std::fmt::Display) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidData, e.to_string())
}

fn frames_of(m: &Model) -> io::Result<Vec<Frame>> {
    let c = Columns(&m.elements.batch);
    let Some(t) = m.frames else {
        let clock_step = 0;
        return Ok(vec![Frame {
            time: 0.0,
            step: clock_step,
            x: c.f64s("x").map_err(io_err)?,
            z: c.f64s("z").map_err(io_err)?,
            vx: c.f64s("vx").map_err(io_err)?,
            vz: c.f64s("vz").map_err(io_err)?,
            omega: c.f64s("omega").map_err(io_err)?,
        }]);
    };
    let f = Columns(&t.batch);
    let frame = f.u32s("frame").map_err(io_err)?;
    let (time, step) = (
        f.f64s("time_s").map_err(io_err)?,
        f.u64s("step").map_err(io_err)?,
    );
    let cols: Vec<Vec<f64>> = ["x", "z", "vx", "vz", "omega"]
        .iter()
        .map(|n| f.f64s(n).map_err(io_err))
        .collect::<io::Result<_>>()?;
    let mut out: BTreeMap<u32, Frame> = BTreeMap::new();
    for k in 0..frame.len() {
        let e = out.entry(frame[k]).or_insert_with(|| Frame {
            time: time[k],
            step: step[k],
            x: Vec::new(),
            z: Vec::new(),
            vx: Vec::new(),
            vz: Vec::new(),
            omega: Vec::new(),
        });
        e.x.push(cols[0][k]);
        e.z.push(cols[1][k]);
        e.vx.push(cols[2][k]);
        e.vz.push(cols[3][k]);
        e.omega.push(cols[4][k]);
    }
    Ok(out.into_values().collect())
}

fn array<T: std::fmt::Display>(
    out: &mut String,
    ty: &str,
    name: &str,
    comps: usize,
    v: impl Iterator<Item = T>,
) {
    let _ = write!(
        out,
        "<DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"ascii\">"
    );
    for (k, x) in v.enumerate() {
        if k > 0 {
            out.push(' ');
        }
        let _ = write!(out, "{x}");
    }
    out.push_str("</DataArray>\n");
}

fn points(out: &mut String, xz: impl Iterator<Item = (f64, f64)>) {
    out.push_str("<Points>");
    array(
        out,
        "Float64",
        "Points",
        3,
        xz.map(|(x, z)| format!("{x:e} {z:e} 0")),
    );
    out.push_str("</Points>\n");
}

/// `n` cells of `per` points each, numbered in order (verts: per 1) or given (lines).
fn cells(out: &mut String, tag: &str, connectivity: &[u32], per: usize) {
    let _ = write!(out, "<{tag}>");
    array(out, "Int64", "connectivity", 1, connectivity.iter());
    let n = connectivity.len() / per.max(1);
    array(out, "Int64", "offsets", 1, (1..=n).map(|k| k * per));
    let _ = writeln!(out, "</{tag}>");
}

fn file(comment: &str, piece: &str, body: &str) -> String {
    format!(
        "<?xml version=\"1.0\"?>\n<!-- {comment} -->\n<VTKFile type=\"PolyData\" version=\"1.0\" \
         byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PolyData>\n<Piece {piece}>\n{body}</Piece>\n</PolyData>\n</VTKFile>\n"
    )
}

/// The elements' properties that do not change from frame to frame.
struct Statics {
    radius: Vec<f64>,
    division: Vec<u32>,
    support: Vec<u8>,
    group: Vec<usize>,
    group_names: Vec<String>,
}

impl Statics {
    fn of(t: &Table) -> io::Result<Statics> {
        let e = Columns(&t.batch);
        let groups = e.strings("element_group").map_err(io_err)?;
        let mut group_names: Vec<String> = groups.clone();
        group_names.sort();
        group_names.dedup();
        Ok(Statics {
            radius: e.f64s("radius").map_err(io_err)?,
            division: e.u32s("division").map_err(io_err)?,
            support: e
                .strings("motion")
                .map_err(io_err)?
                .iter()
                .map(|m| u8::from(m != "free"))
                .collect(),
            group: groups
                .iter()
                .map(|g| group_names.iter().position(|n| n == g).unwrap_or(0))
                .collect(),
            group_names,
        })
    }
}

/// The pore springs: their elements, and state and cause as the export starts from.
struct Springs {
    i: Vec<u32>,
    j: Vec<u32>,
    state: Vec<u8>,
    cause: Vec<u8>,
}

impl Springs {
    fn of(t: &Table) -> io::Result<Springs> {
        let c = Columns(&t.batch);
        Ok(Springs {
            i: c.u32s("i").map_err(io_err)?,
            j: c.u32s("j").map_err(io_err)?,
            state: c
                .strings("state")
                .map_err(io_err)?
                .iter()
                .map(|s| u8::from(s != "intact"))
                .collect(),
            cause: causes(&c)?,
        })
    }
}

/// The stage's cracks.
struct Cracks {
    time: Vec<f64>,
    step: Vec<u64>,
    spring: Vec<u32>,
    x: Vec<f64>,
    z: Vec<f64>,
    cause: Vec<u8>,
}

impl Cracks {
    fn of(t: &Table) -> io::Result<Cracks> {
        let c = Columns(&t.batch);
        Ok(Cracks {
            time: c.f64s("time_s").map_err(io_err)?,
            step: c.u64s("step").map_err(io_err)?,
            spring: c.u32s("pore_spring").map_err(io_err)?,
            x: c.f64s("x_m").map_err(io_err)?,
            z: c.f64s("z_m").map_err(io_err)?,
            cause: causes(&c)?,
        })
    }

    /// The cracks up to a frame's step (every crack for the end state, `all`).
    fn so_far(&self, f: &Frame, all: bool) -> Vec<usize> {
        (0..self.time.len())
            .filter(|&c| all || self.step[c] <= f.step)
            .collect()
    }
}

/// The `Piece` attributes of a file of `points` points, `verts` vertices and `lines` lines.
fn piece(points: usize, verts: usize, lines: usize) -> String {
    format!(
        "NumberOfPoints=\"{points}\" NumberOfVerts=\"{verts}\" NumberOfLines=\"{lines}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\""
    )
}

fn elements_body(f: &Frame, e: &Statics) -> (String, String) {
    let n = e.radius.len();
    let mut body = String::new();
    points(&mut body, f.x.iter().copied().zip(f.z.iter().copied()));
    body.push_str("<PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
    array(&mut body, "UInt32", "id", 1, 0..n as u32);
    array(
        &mut body,
        "Float64",
        "radius",
        1,
        e.radius.iter().map(|r| format!("{r:e}")),
    );
    let velocity = (0..n).map(|i| format!("{:e} {:e} 0", f.vx[i], f.vz[i]));
    array(&mut body, "Float64", "velocity", 3, velocity);
    array(
        &mut body,
        "Float64",
        "omega",
        1,
        f.omega.iter().map(|w| format!("{w:e}")),
    );
    array(&mut body, "UInt32", "division", 1, e.division.iter());
    array(&mut body, "UInt8", "support", 1, e.support.iter());
    array(&mut body, "UInt32", "group", 1, e.group.iter());
    body.push_str("</PointData>\n");
    cells(&mut body, "Verts", &(0..n as u32).collect::<Vec<_>>(), 1);
    (piece(n, n, 0), body)
}

/// The pore springs at a frame: cracked where a crack of the stage came by its step.
fn springs_body(f: &Frame, s: &Springs, cracks: Option<&Cracks>, all: bool) -> (String, String) {
    let (mut state, mut cause) = (s.state.clone(), s.cause.clone());
    if let Some(c) = cracks {
        for k in c.so_far(f, all) {
            let p = c.spring[k] as usize;
            if p < state.len() {
                state[p] = 1;
                cause[p] = c.cause[k];
            }
        }
    }
    let mut body = String::new();
    points(&mut body, f.x.iter().copied().zip(f.z.iter().copied()));
    let connectivity: Vec<u32> = s.i.iter().zip(&s.j).flat_map(|(a, b)| [*a, *b]).collect();
    cells(&mut body, "Lines", &connectivity, 2);
    body.push_str("<CellData Scalars=\"state\">\n");
    array(&mut body, "UInt8", "state", 1, state.iter());
    array(&mut body, "UInt8", "cause", 1, cause.iter());
    body.push_str("</CellData>\n");
    (piece(f.x.len(), 0, s.i.len()), body)
}

fn cracks_body(f: &Frame, c: &Cracks, all: bool) -> (String, String) {
    let so_far = c.so_far(f, all);
    let mut body = String::new();
    points(&mut body, so_far.iter().map(|&k| (c.x[k], c.z[k])));
    body.push_str("<PointData Scalars=\"cause\">\n");
    array(
        &mut body,
        "Float64",
        "time_s",
        1,
        so_far.iter().map(|&k| format!("{:e}", c.time[k])),
    );
    array(
        &mut body,
        "UInt8",
        "cause",
        1,
        so_far.iter().map(|&k| c.cause[k]),
    );
    body.push_str("</PointData>\n");
    cells(
        &mut body,
        "Verts",
        &(0..so_far.len() as u32).collect::<Vec<_>>(),
        1,
    );
    (piece(so_far.len(), so_far.len(), 0), body)
}

/// Writes the export of `m` into `dir`, every `every`th frame; returns the .pvd's path.
pub fn export(m: &Model, dir: &Path, name: &str, every: usize) -> io::Result<PathBuf> {
    fs::create_dir_all(dir)?;
    let statics = Statics::of(m.elements)?;
    let springs = m.pore_springs.map(Springs::of).transpose()?;
    let cracks = m.cracks.map(Cracks::of).transpose()?;
    let frames = frames_of(m)?;
    // without frames the one set shows the end: every crack
    let all = m.frames.is_none();
    if frames.iter().any(|f| f.x.len() != statics.radius.len()) {
        return Err(io_err(
            "the frames hold another number of elements than the model",
        ));
    }
    let listed = |names: &[String]| {
        names
            .iter()
            .enumerate()
            .map(|(k, g)| format!("{k} {g}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let causes: Vec<String> = CAUSES.iter().map(|c| c.to_string()).collect();
    let comment = format!(
        "edem-pipe export of {name}; group: {}; cause: {}",
        listed(&statics.group_names),
        listed(&causes)
    );
    let mut datasets = String::new();
    let mut write = |f: &Frame, part: usize, file_name: String, (piece, body): (String, String)| {
        fs::write(dir.join(&file_name), file(&comment, &piece, &body))?;
        let _ = writeln!(
            datasets,
            "<DataSet timestep=\"{:e}\" group=\"\" part=\"{part}\" file=\"{file_name}\"/>",
            f.time
        );
        io::Result::Ok(())
    };
    for (k, f) in frames
        .iter()
        .enumerate()
        .filter(|(k, _)| k % every.max(1) == 0)
    {
        write(
            f,
            0,
            format!("elements_{k:04}.vtp"),
            elements_body(f, &statics),
        )?;
        if let Some(s) = &springs {
            write(
                f,
                1,
                format!("pore_springs_{k:04}.vtp"),
                springs_body(f, s, cracks.as_ref(), all),
            )?;
        }
        if let Some(c) = &cracks {
            write(f, 2, format!("cracks_{k:04}.vtp"), cracks_body(f, c, all))?;
        }
    }
    let pvd = dir.join(format!("{name}.pvd"));
    let text = format!(
        "<?xml version=\"1.0\"?>\n<!-- {comment} -->\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n<Collection>\n{datasets}</Collection>\n</VTKFile>\n"
    );
    fs::write(&pvd, text)?;
    Ok(pvd)
}
