//! Cost per element-step against model size (`cargo bench --bench scaling`): the benchmark
//! lattice of `kernel.rs` (Table 6.1's constants, bottom row fixed, top row at 0.1 m/s,
//! dt = 1e-4 s, with the energy ledger as every stage runs it) from 1,500 to 1,000,000
//! elements, each for about 3e7 element-steps (at least 20 steps), on 1 and 2 threads; the
//! median of three runs. Prints a table with the memory of each model per element and writes
//! `target/bench/scaling.csv` and the plot `target/bench/scaling.png` (log elements; log cost where it
//! spans two powers of ten, linear otherwise).
//!
//! `--round-trip` prints the time a cache line takes between two threads and back
//! ([`round_trip_ns`]), which decides what a second thread buys on this VM.
//!
//! Each run is a process of its own (this binary again, `--one ROWS COLUMNS THREADS STEPS LEDGER [baseline]`), so
//! that its peak resident memory (`VmHWM`) is its model's: memory per element is that peak less
//! the peak of a process that builds nothing, over the elements.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use edem_pipe::kernel::*;
use edem_pipe::report::chart::{Axis, Figure, Layer, Mark, Panel};

/// (rows, columns): 1,500 to 1,000,000 elements.
const SIZES: &[(usize, usize)] = &[(5, 300), (50, 300), (250, 400), (500, 1000), (1000, 1000)];
const ELEMENT_STEPS: f64 = 3e7;

fn scene(rows: usize, columns: usize, ledger: bool) -> Simulation {
    let m = Material::paper_table_6_1();
    let supports = LatticeSupports {
        bottom_row: true,
        top_row: false,
        end_columns: false,
    };
    let mut lattice = square_lattice(rows, columns, 2.5, 5.0, supports, 0, &m);
    for &t in &lattice.top {
        lattice.elements.set_velocity(t as usize, 0.1, 0.0);
    }
    let pores = PoreSpringSet::bond(&lattice.elements, &[m]);
    let mut config = SceneConfig::new(1e-4, 0.25);
    config.energy_ledger = ledger;
    config.derive_effects = true;
    Simulation::new(lattice.elements, pores, vec![m], config).expect("a valid scene")
}

fn peak_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
}

struct Row {
    elements: usize,
    steps: u64,
    threads: usize,
    ns: f64,
    peak: Option<u64>,
    bytes_per_element: Option<f64>,
}

/// One run in this process: prints `seconds peak_bytes`.
fn one(args: &[String]) {
    let n = |k: usize| args.get(k).and_then(|a| a.parse::<u64>().ok()).unwrap_or(0);
    let (rows, columns, threads, steps) = (n(0) as usize, n(1) as usize, n(2) as usize, n(3));
    let ledger = n(4) == 1;
    // an optional sixth word: the instruction set of the passes (default: the best there is)
    let isa = match args.get(5).map(String::as_str) {
        Some("baseline") => Isa::Baseline,
        _ => Isa::best(),
    };
    let mut seconds = 0.0;
    if rows > 0 {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .build()
            .expect("a pool");
        let mut sim = scene(rows, columns, ledger);
        sim.set_isa(isa);
        pool.install(|| sim.run(1));
        let clock = Instant::now();
        pool.install(|| sim.run(steps));
        seconds = clock.elapsed().as_secs_f64();
    }
    println!("{seconds} {}", peak_bytes().unwrap_or(0));
}

/// Runs `one` in a child process.
fn child(rows: usize, columns: usize, threads: usize, steps: u64, ledger: bool) -> (f64, u64) {
    let exe = std::env::current_exe().expect("this benchmark's binary");
    let out = std::process::Command::new(exe)
        .args(["--one", &rows.to_string(), &columns.to_string()])
        .args([threads.to_string(), steps.to_string()])
        .arg(if ledger { "1" } else { "0" })
        .output()
        .expect("the benchmark runs itself");
    let text = String::from_utf8_lossy(&out.stdout);
    let mut words = text.split_whitespace();
    let seconds = words.next().and_then(|w| w.parse().ok());
    let peak = words.next().and_then(|w| w.parse().ok()).unwrap_or(0);
    match seconds {
        Some(s) if out.status.success() => (s, peak),
        _ => panic!(
            "the run of {rows} x {columns} on {threads} threads failed ({}): {}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        ),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--one") {
        return one(&args[1..]);
    }
    if args.iter().any(|a| a == "--cases") {
        return cases();
    }
    if args.iter().any(|a| a == "--round-trip") {
        return println!("{:.0} ns", round_trip_ns());
    }
    let (_, baseline) = child(0, 0, 1, 0, false);
    let mut rows = Vec::new();
    for &(r, c) in SIZES {
        let n = r * c;
        let steps = ((ELEMENT_STEPS / n as f64).round() as u64).max(20);
        for threads in [1, 2] {
            let mut times = Vec::new();
            let mut peak = 0;
            for _ in 0..3 {
                let (seconds, p) = child(r, c, threads, steps, true);
                times.push(seconds);
                peak = peak.max(p);
            }
            times.sort_by(f64::total_cmp);
            let ns = times[1] / (n as f64 * steps as f64) * 1e9;
            let per_element = (peak > 0).then(|| peak.saturating_sub(baseline) as f64 / n as f64);
            rows.push(Row {
                elements: n,
                steps,
                threads,
                ns,
                peak: (peak > 0).then_some(peak),
                bytes_per_element: per_element,
            });
            println!(
                "{n:>9} elements x {steps:>6} steps, {threads} thread(s): {ns:6.1} ns/element-step, peak {} MB, {} B/element",
                (peak as f64 / 1e6).round(),
                per_element.map_or("-".into(), |m| format!("{m:.0}"))
            );
        }
    }
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let spread = |threads: usize| {
        let ns: Vec<f64> = rows
            .iter()
            .filter(|r| r.threads == threads)
            .map(|r| r.ns)
            .collect();
        let (lo, hi) = ns
            .iter()
            .fold((f64::MAX, 0.0f64), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        hi / lo - 1.0
    };
    println!(
        "spread of ns/element-step over sizes: {:.0}% on 1 thread, {:.0}% on 2 (target: within \
         20%); baseline process {} MB; load {}",
        100.0 * spread(1),
        100.0 * spread(2),
        (baseline as f64 / 1e6).round(),
        load.trim()
    );
    if let Err(e) = write(&rows) {
        eprintln!("scaling: {e}");
    }
}

/// `--cases` (for `benches/peers.sh`): the kernel issue's cases P and S on 1 and 2 threads,
/// without and with the energy ledger, the median of three runs each, one line per run:
/// `edem CASE THREADS LEDGER SECONDS NS_PER_ELEMENT_STEP PEAK_BYTES`, after a line `isa NAME`
/// (the instruction set of the passes), a line `round_trip NS` before the runs and one after
/// ([`round_trip_ns`]).
fn cases() {
    println!("isa {}", Isa::best().name());
    println!("round_trip {:.0}", round_trip_ns());
    for (name, r, c, steps) in [("P", 5, 300, 20_000u64), ("S", 250, 400, 2_000)] {
        for threads in [1, 2] {
            for ledger in [false, true] {
                let mut runs: Vec<(f64, u64)> = (0..3)
                    .map(|_| child(r, c, threads, steps, ledger))
                    .collect();
                runs.sort_by(|a, b| a.0.total_cmp(&b.0));
                let (seconds, peak) = runs[1];
                let ns = seconds / (r * c) as f64 / steps as f64 * 1e9;
                println!(
                    "edem {name} {threads} {} {seconds:.3} {ns:.1} {peak}",
                    if ledger { "on" } else { "off" }
                );
            }
        }
    }
    println!("round_trip {:.0}", round_trip_ns());
}

/// The time a cache line takes to go from one thread to another and back, ns: two threads
/// hand a counter to each other 200,000 times. On this 2-vCPU VM it is about 120 ns where the
/// two vCPUs share a cache and about 500 ns where they do not (the host places them; it
/// changes from hour to hour), and case P on two threads is 1.3-1.7x faster than on one in the
/// first state and slower than on one in the second: each step hands the model's state from
/// one thread to the other several times.
fn round_trip_ns() -> f64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    const N: u64 = 200_000;
    let counter = AtomicU64::new(0);
    let wait_for = |v: u64| {
        while counter.load(Ordering::Acquire) != v {
            std::hint::spin_loop();
        }
    };
    std::thread::scope(|s| {
        s.spawn(|| {
            for k in 0..N {
                wait_for(2 * k + 1);
                counter.store(2 * k + 2, Ordering::Release);
            }
        });
        let clock = Instant::now();
        for k in 0..N {
            counter.store(2 * k + 1, Ordering::Release);
            wait_for(2 * k + 2);
        }
        clock.elapsed().as_secs_f64() / N as f64 * 1e9
    })
}

fn write(rows: &[Row]) -> Result<(), String> {
    let dir = PathBuf::from(std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into()))
        .join("bench");
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let mut csv = String::from(
        "elements,steps,threads,ns_per_element_step,peak_memory_bytes,bytes_per_element\n",
    );
    for r in rows {
        let _ = writeln!(
            csv,
            "{},{},{},{:.2},{},{}",
            r.elements,
            r.steps,
            r.threads,
            r.ns,
            r.peak.map_or(String::new(), |p| p.to_string()),
            r.bytes_per_element
                .map_or(String::new(), |m| format!("{m:.0}"))
        );
    }
    std::fs::write(dir.join("scaling.csv"), csv).map_err(|e| e.to_string())?;
    let line = |threads: usize| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r.threads == threads)
            .map(|r| (r.elements as f64, r.ns))
            .collect()
    };
    let layers = vec![
        Layer::new("1 thread", 0, Mark::Line(line(1))),
        Layer::new("1 thread", 0, Mark::Points(line(1), 4)).unlabelled(),
        Layer::new("2 threads", 1, Mark::Line(line(2))),
        Layer::new("2 threads", 1, Mark::Points(line(2), 4)).unlabelled(),
    ];
    // log-log where the costs span two powers of ten or more: a log axis labels its powers of
    // ten only, so over a narrower span it would carry one label or none (43-146 ns once did),
    // and a linear axis reads the same shape with its values
    let (lo, hi) = rows.iter().fold((f64::MAX, 0.0f64), |(lo, hi), r| {
        (lo.min(r.ns), hi.max(r.ns))
    });
    let decades = hi.log10().floor() - lo.log10().ceil();
    let y = "time per element-step, ns";
    let panel = Panel {
        title: "Cost per element-step, energy ledger on".into(),
        x: Axis::log("elements"),
        y: if decades >= 1.0 {
            Axis::log(y)
        } else {
            Axis::linear(y)
        },
        layers,
        equal_aspect: false,
    };
    let figure = Figure::one(
        "scaling",
        "Kernel cost against model size (the benchmark lattice, Table 6.1)".into(),
        panel,
    );
    figure.png(&dir.join("scaling.png"))?;
    println!("wrote {}", dir.join("scaling.png").display());
    Ok(())
}
