//! What people look at (issue 16): every stage of the paper pipeline draws the figures its
//! kind declares into `figures/` (PNG and SVG, listed in `index.json`); `edem-pipe plot`
//! redraws one from the cache; a cached stage whose figures were drawn by other code gets them
//! redrawn; `report.html` lists every stage and shows every figure, checked in a real headless
//! Chromium where one is installed (`.ci/run` installs Debian's).

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::support::{PAPER, from_paper, paper, paper_cache, stage_dir};

/// The stage names of paper.yaml, as its run table lists them.
fn paper_stages() -> Vec<String> {
    let p = paper();
    let run = p.ok(&[
        "status",
        "pipelines/paper.yaml",
        "--cache",
        paper_cache().to_str().unwrap(),
    ]);
    run.stdout
        .lines()
        .skip(1)
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect()
}

fn index(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("figures/index.json"))
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    serde_json::from_str(&text).unwrap()
}

#[test]
fn every_stage_draws_the_figures_its_kind_declares() {
    let p = paper();
    let results = p.dir.join("results/paper");
    let mut drawn = 0;
    for stage in paper_stages() {
        let dir = results.join(stage_dir(&stage));
        if !dir.join("figures").exists() {
            // kinds that declare none: lattice, bond, report
            let manifest = std::fs::read_to_string(dir.join("manifest.json")).unwrap();
            assert!(
                ["\"lattice\"", "\"bond\"", "\"report\""]
                    .iter()
                    .any(|k| manifest.contains(k)),
                "{stage} has no figures"
            );
            continue;
        }
        let i = index(&dir);
        assert_eq!(i["failed"], serde_json::json!([]), "{stage}");
        for f in i["figures"].as_array().unwrap() {
            let png = std::fs::read(dir.join("figures").join(f["png"].as_str().unwrap())).unwrap();
            assert_eq!(&png[1..4], b"PNG", "{stage}");
            let svg = std::fs::read_to_string(dir.join("figures").join(f["svg"].as_str().unwrap()))
                .unwrap();
            assert!(svg.contains("<svg"), "{stage}");
            drawn += 1;
        }
    }
    // the paper's figures: crack maps, fronts, forces, decay, the crust's, ...
    assert!(drawn >= 80, "{drawn} figures");
    let standard = index(&results.join("standard"));
    let names: Vec<&str> = standard["figures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["crack_map", "rupture_front", "forces"]);
}

#[test]
fn plot_redraws_from_the_cache_and_refuses_what_a_stage_does_not_draw() {
    let p = paper();
    let cache = paper_cache();
    let cache = cache.to_str().unwrap();
    let out = p.dir.join("front.svg");
    let run = p.ok(&[
        "plot",
        "pipelines/paper.yaml",
        "standard",
        "--what",
        "rupture_front",
        "--out",
        out.to_str().unwrap(),
        "--cache",
        cache,
    ]);
    assert!(run.stdout.contains("wrote"), "{}", run.stdout);
    let svg = std::fs::read_to_string(&out).unwrap();
    assert!(
        svg.contains("<svg") && svg.contains(" m/s = "),
        "the legend names the speed"
    );
    let bad = p.run(&[
        "plot",
        "pipelines/paper.yaml",
        "standard",
        "--what",
        "crack_mapp",
        "--cache",
        cache,
    ]);
    assert_eq!(bad.code, 2);
    assert!(
        bad.stderr.contains("did you mean 'crack_map'"),
        "{}",
        bad.stderr
    );
    let bad = p.run(&["plot", "pipelines/paper.yaml", "report", "--cache", cache]);
    assert_eq!(bad.code, 2);
    assert!(bad.stderr.contains("draws no figures"), "{}", bad.stderr);
}

#[test]
fn figures_drawn_by_other_code_are_redrawn_by_a_cached_run() {
    let p = from_paper("figures-stale");
    p.write("pipelines/paper.yaml", PAPER);
    // the first run links results/; then make standard's figures look old
    p.ok(&["run", "pipelines/paper.yaml", "--quiet"]);
    let object = std::fs::canonicalize(p.dir.join("results/paper/standard")).unwrap();
    let path = object.join("figures/index.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let fingerprint = index(&object)["figures_fingerprint"]
        .as_str()
        .unwrap()
        .to_string();
    std::fs::write(&path, text.replace(&fingerprint, "older-code")).unwrap();
    std::fs::remove_file(object.join("figures/crack_map.png")).unwrap();
    let run = p.ok(&["run", "pipelines/paper.yaml"]);
    assert_eq!(run.status("standard"), "cached");
    assert_eq!(index(&object)["figures_fingerprint"], fingerprint.as_str());
    assert!(object.join("figures/crack_map.png").is_file());
}

fn chromium() -> Option<PathBuf> {
    [
        "/usr/bin/chromium",
        "/usr/bin/chromium-browser",
        "/usr/bin/google-chrome",
    ]
    .iter()
    .map(PathBuf::from)
    .find(|p| p.is_file())
}

#[test]
fn the_report_lists_every_stage_and_shows_every_figure_in_a_browser() {
    let p = paper();
    let page = p.dir.join("results/paper/report.html");
    let html = std::fs::read_to_string(&page).unwrap();
    for stage in paper_stages() {
        assert!(
            html.contains(&format!("<h2>{}</h2>", stage.replace('<', "&lt;"))),
            "{stage} is not in the report"
        );
    }
    let images = html.matches("<img ").count();
    assert!(images >= 80, "{images} images");
    assert!(
        html.contains("Crust experiments beside the paper")
            && html.contains("Rupture experiments beside the paper")
    );
    let md = std::fs::read_to_string(p.dir.join("results/paper/report.md")).unwrap();
    assert_eq!(md.matches("![").count(), images);
    let Some(browser) = chromium() else {
        println!("skipped the browser check: no chromium installed (.ci/run installs Debian's)");
        return;
    };
    let profile = p.dir.join("chromium-profile");
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=10000",
            &format!("--user-data-dir={}", profile.display()),
            "--dump-dom",
            &format!("file://{}", std::fs::canonicalize(&page).unwrap().display()),
        ])
        .output()
        .expect("chromium starts");
    let dom = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let expected = format!("data-images=\"{images}/{images}\"");
    assert!(
        dom.contains(&expected),
        "the page's own count: {:?}; stderr {stderr}",
        dom.find("data-images")
    );
    let console: Vec<&str> = stderr.lines().filter(|l| l.contains("CONSOLE")).collect();
    assert!(console.is_empty(), "console messages: {console:?}");
}
