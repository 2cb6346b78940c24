//! Every figure the project writes is an SVG a real renderer (resvg) reads and draws: each
//! committed figure, and each figure of a fresh sweep of a run with periodic and imposed-timing
//! variants. A figure that fails to parse, or renders as a blank page, fails the test. With
//! `GAIT_FIGURES_PNG=DIR` the renderings are also written there as PNG, to look at.

use resvg::{tiny_skia, usvg};
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Renders the SVG at `path`; the error names the file and what went wrong.
fn render(path: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut options = usvg::Options::default();
    // The figures name the generic `sans-serif`: the bundled DejaVu Sans, as plotters measured.
    let fonts = options.fontdb_mut();
    fonts.load_font_data(include_bytes!("../assets/DejaVuSans.ttf").to_vec());
    fonts.set_sans_serif_family("DejaVu Sans");
    let tree = usvg::Tree::from_str(&text, &options).map_err(|e| format!("{}: {e}", path.display()))?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| format!("{}: an empty canvas ({size:?})", path.display()))?;
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    // Something other than the white page: at least 0.2 % of the pixels.
    let inked = pixmap
        .pixels()
        .iter()
        .filter(|p| p.alpha() > 0 && (p.red() < 200 || p.green() < 200 || p.blue() < 200))
        .count();
    if inked * 500 < pixmap.pixels().len() {
        return Err(format!(
            "{}: renders nearly blank ({inked} inked pixels)",
            path.display()
        ));
    }
    if let Some(dir) = std::env::var_os("GAIT_FIGURES_PNG") {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        pixmap
            .save_png(Path::new(&dir).join(format!("{name}.png")))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn svgs(dir: &Path) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    out.sort();
    out
}

#[test]
fn every_committed_figure_renders() {
    let mut failures = Vec::new();
    let mut count = 0;
    for dir in ["optimal-gait", "parameter-study", "thesis", "fit"] {
        for svg in svgs(&repo().join("results").join(dir)) {
            count += 1;
            failures.extend(render(&svg).err());
        }
    }
    for svg in std::fs::read_dir(repo().join("results/calibration"))
        .unwrap()
        .flatten()
        .flat_map(|d| svgs(&d.path()))
    {
        count += 1;
        failures.extend(render(&svg).err());
    }
    assert!(count > 40, "only {count} committed figures");
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn a_fresh_sweeps_figures_render_and_the_stride_is_animated() {
    let dir = std::env::temp_dir().join(format!("gaitopt-figures-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let run = r#"{
      "body": {"height_m": 1.72, "mass_kg": 70.2},
      "anti_gravity": [0.0, 0.2, 0.7], "hip_friction": 0.02, "knee_friction": 0.015,
      "speeds_m_s": [1.1, 1.3, 1.5],
      "variants": [
        {"name": "improved.thesis.fixed-fraction", "label": "the thesis's improved model"},
        {"name": "improved.thesis.hip-travel", "timing": {"closure": "hip-travel"}},
        {"name": "improved.thesis.periodic", "timing": {"closure": "periodic"}}
      ]
    }"#;
    std::fs::write(dir.join("run.json"), run).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_gait"))
        .current_dir(&dir)
        .args(["sweep", "run.json", "--out", "out"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let figures = svgs(&dir.join("out"));
    let names: Vec<String> = figures
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for expected in [
        "cadence.svg",
        "errors.svg",
        "joint_angles.svg",
        "stride.svg",
        "periodic_timing.svg",
    ] {
        assert!(names.iter().any(|n| n == expected), "no {expected} in {names:?}");
    }
    let failures: Vec<String> = figures.iter().filter_map(|p| render(p).err()).collect();
    assert!(failures.is_empty(), "{failures:#?}");
    // The stride loops in real time: its animation lasts one stride (two steps of the optimum).
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("out/summary.json")).unwrap()).unwrap();
    let stride = std::fs::read_to_string(dir.join("out/stride.svg")).unwrap();
    assert_eq!(stride.matches("<animate ").count(), 4, "two legs and the hip's x and y");
    assert!(stride.contains("repeatCount=\"indefinite\""));
    let durations: Vec<f64> = stride
        .split("dur=\"")
        .skip(1)
        .map(|s| s[..s.find('s').unwrap()].parse().unwrap())
        .collect();
    let cadences: Vec<f64> = summary["points"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|p| p["cadence_steps_min"].as_f64())
        .collect();
    assert!(
        durations
            .iter()
            .all(|d| cadences.iter().any(|c| (d - 120.0 / c).abs() < 1e-5)),
        "{durations:?} against strides of {cadences:?} steps/min"
    );
    // No title inside a figure: the report captions each one.
    let report = std::fs::read_to_string(dir.join("out/REPORT.md")).unwrap();
    for name in &names {
        assert!(
            report.contains(&format!("![{name}]({name})\n\n*")),
            "no caption for {name}"
        );
    }
    let cadence = std::fs::read_to_string(dir.join("out/cadence.svg")).unwrap();
    assert!(cadence.contains("the thesis&apos;s improved model") || cadence.contains("the thesis's improved model"));
    assert!(
        cadence.contains("improved, thesis, hip travel"),
        "a label made from the name"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
