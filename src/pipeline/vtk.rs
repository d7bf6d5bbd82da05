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

/// Writes the export of `m` into `dir`, every `every`th frame; returns the .pvd's path.
pub fn export(m: &Model, dir: &Path, name: &str, every: usize) -> io::Result<PathBuf> {
    fs::create_dir_all(dir)?;
    let e = Columns(&m.elements.batch);
    let radius = e.f64s("radius").map_err(io_err)?;
    let division = e.u32s("division").map_err(io_err)?;
    let groups = e.strings("element_group").map_err(io_err)?;
    let motion = e.strings("motion").map_err(io_err)?;
    let mut group_names: Vec<String> = groups.clone();
    group_names.sort();
    group_names.dedup();
    let group_code: Vec<usize> = groups
        .iter()
        .map(|g| group_names.iter().position(|n| n == g).unwrap_or(0))
        .collect();
    let springs = match m.pore_springs {
        Some(t) => {
            let c = Columns(&t.batch);
            let (i, j) = (c.u32s("i").map_err(io_err)?, c.u32s("j").map_err(io_err)?);
            let state = c.strings("state").map_err(io_err)?;
            let cause = c.strings("cause").map_err(io_err)?;
            Some((i, j, state, cause))
        }
        None => None,
    };
    let cracks = match m.cracks {
        Some(t) => {
            let c = Columns(&t.batch);
            Some((
                c.f64s("time_s").map_err(io_err)?,
                c.u64s("step").map_err(io_err)?,
                c.u32s("pore_spring").map_err(io_err)?,
                c.f64s("x_m").map_err(io_err)?,
                c.f64s("z_m").map_err(io_err)?,
                c.strings("cause").map_err(io_err)?,
            ))
        }
        None => None,
    };
    let frames = frames_of(m)?;
    // without frames the one set shows the end: every crack
    let all = m.frames.is_none();
    let n = radius.len();
    if frames.iter().any(|f| f.x.len() != n) {
        return Err(io_err(
            "the frames hold another number of elements than the model",
        ));
    }
    let comment = format!(
        "edem-pipe export of {name}; group: {}; cause: {}",
        group_names
            .iter()
            .enumerate()
            .map(|(k, g)| format!("{k} {g}"))
            .collect::<Vec<_>>()
            .join(", "),
        CAUSES
            .iter()
            .enumerate()
            .map(|(k, c)| format!("{k} {c}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let mut datasets = String::new();
    for (k, f) in frames
        .iter()
        .enumerate()
        .filter(|(k, _)| k % every.max(1) == 0)
    {
        let xz = || f.x.iter().copied().zip(f.z.iter().copied());
        // elements
        let mut body = String::new();
        points(&mut body, xz());
        body.push_str("<PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
        array(&mut body, "UInt32", "id", 1, 0..n as u32);
        array(
            &mut body,
            "Float64",
            "radius",
            1,
            radius.iter().map(|r| format!("{r:e}")),
        );
        array(
            &mut body,
            "Float64",
            "velocity",
            3,
            (0..n).map(|i| format!("{:e} {:e} 0", f.vx[i], f.vz[i])),
        );
        array(
            &mut body,
            "Float64",
            "omega",
            1,
            f.omega.iter().map(|w| format!("{w:e}")),
        );
        array(&mut body, "UInt32", "division", 1, division.iter());
        array(
            &mut body,
            "UInt8",
            "support",
            1,
            motion.iter().map(|m| u8::from(m != "free")),
        );
        array(&mut body, "UInt32", "group", 1, group_code.iter());
        body.push_str("</PointData>\n");
        let verts: Vec<u32> = (0..n as u32).collect();
        cells(&mut body, "Verts", &verts, 1);
        let piece = format!(
            "NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\""
        );
        let elements = format!("elements_{k:04}.vtp");
        fs::write(dir.join(&elements), file(&comment, &piece, &body))?;
        let _ = writeln!(
            datasets,
            "<DataSet timestep=\"{:e}\" group=\"\" part=\"0\" file=\"{elements}\"/>",
            f.time
        );
        // pore springs, their state at this frame's step
        if let Some((i, j, state, cause)) = &springs {
            let mut now_state: Vec<u8> = state.iter().map(|s| u8::from(s != "intact")).collect();
            let mut now_cause: Vec<u8> = cause.iter().map(|c| cause_code(c)).collect();
            if let Some((_, step, spring, _, _, why)) = &cracks {
                for c in 0..step.len() {
                    let p = spring[c] as usize;
                    if (all || step[c] <= f.step) && p < now_state.len() {
                        now_state[p] = 1;
                        now_cause[p] = cause_code(&why[c]);
                    }
                }
            }
            let mut body = String::new();
            points(&mut body, xz());
            let connectivity: Vec<u32> = i.iter().zip(j).flat_map(|(a, b)| [*a, *b]).collect();
            cells(&mut body, "Lines", &connectivity, 2);
            body.push_str("<CellData Scalars=\"state\">\n");
            array(&mut body, "UInt8", "state", 1, now_state.iter());
            array(&mut body, "UInt8", "cause", 1, now_cause.iter());
            body.push_str("</CellData>\n");
            let lines = i.len();
            let piece = format!(
                "NumberOfPoints=\"{n}\" NumberOfVerts=\"0\" NumberOfLines=\"{lines}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\""
            );
            let springs_file = format!("pore_springs_{k:04}.vtp");
            fs::write(dir.join(&springs_file), file(&comment, &piece, &body))?;
            let _ = writeln!(
                datasets,
                "<DataSet timestep=\"{:e}\" group=\"\" part=\"1\" file=\"{springs_file}\"/>",
                f.time
            );
        }
        // cracks so far
        if let Some((time, step, _, x, z, why)) = &cracks {
            let so_far: Vec<usize> = (0..time.len())
                .filter(|&c| all || step[c] <= f.step)
                .collect();
            let mut body = String::new();
            points(&mut body, so_far.iter().map(|&c| (x[c], z[c])));
            body.push_str("<PointData Scalars=\"cause\">\n");
            array(
                &mut body,
                "Float64",
                "time_s",
                1,
                so_far.iter().map(|&c| format!("{:e}", time[c])),
            );
            array(
                &mut body,
                "UInt8",
                "cause",
                1,
                so_far.iter().map(|&c| cause_code(&why[c])),
            );
            body.push_str("</PointData>\n");
            let verts: Vec<u32> = (0..so_far.len() as u32).collect();
            cells(&mut body, "Verts", &verts, 1);
            let count = so_far.len();
            let piece = format!(
                "NumberOfPoints=\"{count}\" NumberOfVerts=\"{count}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\""
            );
            let cracks_file = format!("cracks_{k:04}.vtp");
            fs::write(dir.join(&cracks_file), file(&comment, &piece, &body))?;
            let _ = writeln!(
                datasets,
                "<DataSet timestep=\"{:e}\" group=\"\" part=\"2\" file=\"{cracks_file}\"/>",
                f.time
            );
        }
    }
    let pvd = dir.join(format!("{name}.pvd"));
    let text = format!(
        "<?xml version=\"1.0\"?>\n<!-- {comment} -->\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n<Collection>\n{datasets}</Collection>\n</VTKFile>\n"
    );
    fs::write(&pvd, text)?;
    Ok(pvd)
}
