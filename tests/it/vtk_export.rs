//! VTK export (issue 16): a rupture that records frames (`frames: {every: ..}`) exports as a
//! .pvd series of .vtp files that an XML parser and VTK's own reader (Python's `vtk`, where it
//! is installed: `.ci/run` installs it) read back as written: the element count, a radius, a
//! pore spring's state before and after the rupture. Frames are refused where a kind cannot
//! record them, and their memory is budgeted before anything runs.

use std::path::Path;

use crate::support::{Project, short_fault};
use edem_pipe::tables::{Columns, read_parquet};

fn pipeline() -> String {
    short_fault(
        "frames",
        "  rupture:\n    kind: rupture\n    needs: critical\n    incite: {x: 0.0, z: 0.0, count: 3}\n    limits: {duration: 0.12, quiet_time: 0.05}\n    frames: {every: 0.02}\n",
    )
}

/// The `<DataArray Name=name>` values of a .vtp file, and the Piece's attributes.
fn read_vtp(
    path: &Path,
) -> (
    std::collections::HashMap<String, String>,
    std::collections::HashMap<String, Vec<f64>>,
) {
    use quick_xml::events::Event;
    let text = std::fs::read_to_string(path).unwrap();
    let mut reader = quick_xml::Reader::from_str(&text);
    let (mut piece, mut arrays) = (
        std::collections::HashMap::new(),
        std::collections::HashMap::new(),
    );
    let mut current: Option<String> = None;
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) if e.name().as_ref() == b"Piece" => {
                for a in e.attributes() {
                    let a = a.unwrap();
                    piece.insert(
                        String::from_utf8_lossy(a.key.as_ref()).into_owned(),
                        a.unescape_value().unwrap().into_owned(),
                    );
                }
            }
            Event::Start(e) if e.name().as_ref() == b"DataArray" => {
                current = e
                    .attributes()
                    .map(|a| a.unwrap())
                    .find(|a| a.key.as_ref() == b"Name")
                    .map(|a| a.unescape_value().unwrap().into_owned());
            }
            Event::Text(t) => {
                if let Some(name) = current.take() {
                    let values = t
                        .decode()
                        .unwrap()
                        .split_whitespace()
                        .map(|v| v.parse::<f64>().unwrap())
                        .collect();
                    arrays.insert(name, values);
                }
            }
            Event::End(e) if e.name().as_ref() == b"DataArray" => current = None,
            Event::Eof => break,
            _ => {}
        }
    }
    (piece, arrays)
}

#[test]
fn a_recorded_rupture_exports_as_a_time_series_that_reads_back() {
    let p = Project::new("vtk");
    p.write("pipelines/frames.yaml", &pipeline());
    p.ok(&["run", "pipelines/frames.yaml", "--quiet"]);
    let stage = p.dir.join("results/frames/rupture");
    let frames = read_parquet(&stage.join("frames.parquet")).unwrap();
    let elements = read_parquet(&stage.join("elements.parquet")).unwrap();
    let n = elements.num_rows();
    let frame_numbers = Columns(&frames).u32s("frame").unwrap();
    let count = *frame_numbers.iter().max().unwrap() as usize + 1;
    assert_eq!(frames.num_rows(), n * count, "every element in every frame");
    // 0.12 s at a frame every 0.02 s: the start and six more
    assert_eq!(count, 7);
    let out = p.ok(&["export", "vtk", "pipelines/frames.yaml", "rupture"]);
    assert!(out.stdout.contains("rupture.pvd"), "{}", out.stdout);
    let dir = p.dir.join("results/frames/vtk/rupture");
    let pvd = std::fs::read_to_string(dir.join("rupture.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 3 * count);
    let (piece, arrays) = read_vtp(&dir.join("elements_0000.vtp"));
    assert_eq!(piece["NumberOfPoints"], n.to_string());
    let radius = Columns(&elements).f64s("radius").unwrap();
    assert_eq!(arrays["radius"][7], radius[7]);
    assert_eq!(arrays["Points"].len(), 3 * n);
    // a pore spring that cracked in the rupture: intact in the first frame, cracked in the last
    // (not one of the incited springs, which are cracked before the first frame)
    let springs = read_parquet(&stage.join("pore_springs.parquet")).unwrap();
    let cracks = read_parquet(&stage.join("cracks.parquet")).unwrap();
    let cause = Columns(&cracks).strings("cause").unwrap();
    let which = Columns(&cracks).u32s("pore_spring").unwrap();
    let first_tension = cause
        .iter()
        .position(|c| c == "tension")
        .expect("the rupture ran");
    let cracked = which[first_tension] as usize;
    assert_eq!(
        Columns(&springs).strings("state").unwrap()[cracked],
        "cracked"
    );
    let (_, first) = read_vtp(&dir.join("pore_springs_0000.vtp"));
    let (last_piece, last) = read_vtp(&dir.join(format!("pore_springs_{:04}.vtp", count - 1)));
    assert_eq!(last_piece["NumberOfLines"], springs.num_rows().to_string());
    assert_eq!(
        (first["state"][cracked], last["state"][cracked]),
        (0.0, 1.0)
    );
    python_vtk_reads(&dir.join("elements_0000.vtp"), n, radius[7]);
    // and a stage that recorded no frames exports its end state
    let end = p.ok(&[
        "export",
        "vtk",
        "pipelines/frames.yaml",
        "shear",
        "--out",
        p.dir.join("end").to_str().unwrap(),
    ]);
    assert!(end.stdout.contains("recorded no frames"), "{}", end.stdout);
    assert!(p.dir.join("end/elements_0000.vtp").is_file());
}

/// VTK's own reader, where Python's `vtk` is installed.
fn python_vtk_reads(file: &Path, n: usize, radius7: f64) {
    let script = "import sys, vtk\nr = vtk.vtkXMLPolyDataReader()\nr.SetFileName(sys.argv[1])\nr.Update()\no = r.GetOutput()\nprint(o.GetNumberOfPoints(), repr(o.GetPointData().GetArray('radius').GetValue(7)), r.GetErrorCode())";
    let out = std::process::Command::new("python3")
        .args(["-c", script])
        .arg(file)
        .output();
    match out {
        Ok(o) if o.status.success() => {
            let text = String::from_utf8_lossy(&o.stdout);
            let words: Vec<&str> = text.split_whitespace().collect();
            assert_eq!(words[0], n.to_string(), "{text}");
            assert_eq!(words[1].parse::<f64>().unwrap(), radius7, "{text}");
            assert_eq!(words[2], "0", "{text}");
        }
        Ok(o) => println!(
            "skipped VTK's own reader: {}",
            String::from_utf8_lossy(&o.stderr)
                .lines()
                .last()
                .unwrap_or("")
        ),
        Err(e) => println!("skipped VTK's own reader: no python3 ({e})"),
    }
}

#[test]
fn frames_are_refused_where_a_kind_cannot_record_them_and_budgeted() {
    let p = Project::new("vtk-refused");
    let text = pipeline().replace(
        "  critical: {kind: critical, needs: shear, apply: [beta], cohesion_otherwise: 5.0e9}",
        "  critical: {kind: critical, needs: shear, apply: [beta], cohesion_otherwise: 5.0e9, frames: {every: 0.01}}",
    );
    p.write("pipelines/frames.yaml", &text);
    let run = p.run(&["run", "pipelines/frames.yaml"]);
    assert_eq!(run.code, 2, "{}", run.stderr);
    assert!(
        run.stderr.contains("frames") && run.stderr.contains("records no frames"),
        "{}",
        run.stderr
    );
    let tiny = pipeline().replace("every: 0.02", "every: 1.0e-9");
    p.write("pipelines/frames.yaml", &tiny);
    let run = p.run(&["run", "pipelines/frames.yaml"]);
    assert_eq!(run.code, 2, "{}", run.stderr);
    assert!(
        run.stderr.contains("frames.every") || run.stderr.contains("GiB"),
        "{}",
        run.stderr
    );
    assert!(!p.dir.join("results").exists(), "nothing written");
}
