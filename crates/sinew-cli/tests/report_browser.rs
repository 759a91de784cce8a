//! Browser test of the study report: runs the elbow cable grid example with `sinew study` (which
//! writes report.html), opens the report in headless Chromium, fails on console errors, and
//! checks in the screenshot that the cost-surface heatmap is drawn.
//!
//! Without Chromium (`/usr/bin/chromium`, or `SINEW_CHROMIUM`) the test prints SKIPPED and
//! passes, unless `SINEW_REQUIRE_BROWSER=1`. The screenshot, DOM dump and browser log are kept in
//! `target/tmp/report_browser/`.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn chromium() -> Result<PathBuf, String> {
    if let Ok(p) = std::env::var("SINEW_CHROMIUM") {
        return if Path::new(&p).exists() { Ok(PathBuf::from(p)) } else { Err(format!("SINEW_CHROMIUM={p} does not exist")) };
    }
    ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.exists())
        .ok_or_else(|| "no /usr/bin/chromium (install: apt-get install -y chromium)".to_string())
}

/// Runs `cmd` with a time limit; returns (success, stdout). Stderr goes to `log`.
fn run_limited(mut cmd: Command, log: &Path, limit: Duration) -> (bool, Vec<u8>) {
    let out_path = log.with_extension("stdout");
    cmd.stdin(Stdio::null()).stdout(std::fs::File::create(&out_path).unwrap()).stderr(std::fs::File::create(log).unwrap());
    let mut child = cmd.spawn().expect("starting chromium");
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let stdout = std::fs::read(&out_path).unwrap_or_default();
    match status {
        Some(s) => (s.success(), stdout),
        None => panic!("chromium did not finish within {limit:?}; log: {}", log.display()),
    }
}

fn chromium_cmd(exe: &Path, profile: &Path) -> Command {
    let _ = std::fs::remove_dir_all(profile);
    std::fs::create_dir_all(profile).unwrap();
    let mut c = Command::new(exe);
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        "--enable-logging=stderr",
        "--v=0",
    ]);
    c.arg(format!("--user-data-dir={}", profile.display()));
    c
}

/// Console errors, uncaught exceptions and failed loads in a Chromium log.
fn console_errors(log: &str) -> Vec<String> {
    log.lines()
        .filter(|l| {
            l.contains("Uncaught")
                || l.contains("ERROR:CONSOLE")
                || (l.contains(":CONSOLE") && l.contains("rror"))
                || l.contains("Failed to load resource")
                || l.contains("net::ERR_")
        })
        .map(str::to_string)
        .collect()
}

/// Pixels as RGB, with width and height.
fn decode_png(path: &Path) -> (Vec<[u8; 3]>, u32, u32) {
    let mut dec = png::Decoder::new(std::fs::File::open(path).unwrap());
    dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let ch = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Indexed => 3,
    };
    let px = buf[..info.buffer_size()]
        .chunks(ch)
        .map(|c| match ch {
            1 | 2 => [c[0]; 3],
            _ => [c[0], c[1], c[2]],
        })
        .collect();
    (px, info.width, info.height)
}

#[test]
fn report_opens_in_chromium_with_a_drawn_heatmap() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("report_browser");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let study_dir = dir.join("study");

    // The study writes results and, at the end, the report.
    let out = Command::new(env!("CARGO_BIN_EXE_sinew"))
        .arg("study")
        .arg(workspace().join("examples/studies/elbow_cable_grid.toml"))
        .arg("--out")
        .arg(&study_dir)
        .output()
        .unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "sinew study failed:\n{text}");
    assert!(!text.contains("warning: plot") && !text.contains("warning: report"), "report warnings:\n{text}");
    assert!(text.contains("report.html"), "sinew study did not write the report:\n{text}");
    let report = study_dir.join("report.html");
    let html = std::fs::read_to_string(&report).expect("sinew study wrote no report.html");
    for p in ["surface_anchor_ventral_anchor_distal", "ranked_scores", "device_flexion_cable", "activations_flexion", "reaction_flexion"] {
        for ext in ["png", "svg"] {
            let f = study_dir.join("plots").join(format!("{p}.{ext}"));
            assert!(f.metadata().map(|m| m.len() > 1000).unwrap_or(false), "missing or empty {}", f.display());
        }
        assert!(html.contains(&format!("id=\"plot-{p}\"")), "report.html lacks plot {p}");
    }
    // Self-contained: no external scripts or resources (the 3-D viewer's script is inline).
    let lower = html.to_ascii_lowercase();
    for bad in ["<script src", "<link", "src=\"http", "href=\"http", "url(http", "@import", "<img src=\"plots"] {
        assert!(!lower.contains(bad), "report.html contains `{bad}`");
    }
    assert!(html.contains("id=\"top-designs\"") && html.contains("id=\"study-toml\"") && html.contains("id=\"best-variables\""));

    // `sinew report` on its own rewrites the same report.
    let again = Command::new(env!("CARGO_BIN_EXE_sinew")).arg("report").arg(&study_dir).output().unwrap();
    assert!(again.status.success(), "sinew report failed: {}", String::from_utf8_lossy(&again.stderr));

    let exe = match chromium() {
        Ok(e) => e,
        Err(why) => {
            if std::env::var("SINEW_REQUIRE_BROWSER").as_deref() == Ok("1") {
                panic!("SINEW_REQUIRE_BROWSER=1 but {why}");
            }
            println!("SKIPPED browser check: {why}");
            eprintln!("SKIPPED browser check: {why}");
            return;
        }
    };
    let url = format!("file://{}", report.canonicalize().unwrap().display());
    let limit = Duration::from_secs(180);

    // Screenshot.
    let shot = dir.join("report.png");
    let mut c = chromium_cmd(&exe, &dir.join("profile-shot"));
    c.arg(format!("--screenshot={}", shot.display())).arg("--window-size=1400,3000").arg(&url);
    let log_shot = dir.join("chromium-screenshot.log");
    let (ok, _) = run_limited(c, &log_shot, limit);
    let log = std::fs::read_to_string(&log_shot).unwrap_or_default();
    assert!(ok && shot.exists(), "chromium screenshot failed:\n{log}");
    let errs = console_errors(&log);
    assert!(errs.is_empty(), "console errors while rendering the report:\n{}", errs.join("\n"));

    // DOM as rendered.
    let mut c = chromium_cmd(&exe, &dir.join("profile-dom"));
    c.arg("--dump-dom").arg(&url);
    let log_dom = dir.join("chromium-dom.log");
    let (ok, dom) = run_limited(c, &log_dom, limit);
    let dom = String::from_utf8_lossy(&dom).to_string();
    std::fs::write(dir.join("report.dom.html"), &dom).unwrap();
    let log = std::fs::read_to_string(&log_dom).unwrap_or_default();
    assert!(ok, "chromium --dump-dom failed:\n{log}");
    let errs = console_errors(&log);
    assert!(errs.is_empty(), "console errors while loading the report:\n{}", errs.join("\n"));
    let heat = dom.find("id=\"plot-surface_anchor_ventral_anchor_distal\"").expect("heatmap figure missing from the DOM");
    let fig = &dom[heat..dom[heat..].find("</figure>").map(|e| heat + e).unwrap_or(dom.len())];
    assert!(fig.contains("<svg") && fig.matches("<rect").count() >= 25 + 100, "heatmap SVG lacks its cells and colour bar");

    // The heatmap is painted: the screenshot holds many large areas of distinct viridis colours
    // (the 5 x 5 cells), and the page is not blank.
    let (px, w, h) = decode_png(&shot);
    assert!(w >= 1000 && h >= 2000, "screenshot is {w}x{h}");
    let non_white = px.iter().filter(|p| p.iter().any(|&c| c < 235)).count();
    let frac = non_white as f64 / px.len() as f64;
    let mut counts: HashMap<[u8; 3], usize> = HashMap::new();
    for p in &px {
        *counts.entry(*p).or_default() += 1;
    }
    let lut: Vec<(u8, u8, u8)> = (0..=512).map(|k| sinew_report::contour::viridis(k as f64 / 512.0)).collect();
    let viridis_like = |p: &[u8; 3]| {
        lut.iter().any(|q| (p[0] as i32 - q.0 as i32).abs() <= 6 && (p[1] as i32 - q.1 as i32).abs() <= 6 && (p[2] as i32 - q.2 as i32).abs() <= 6)
    };
    let big_viridis: Vec<_> = counts.iter().filter(|(p, n)| **n >= 300 && viridis_like(p)).collect();
    let summary = format!(
        "screenshot {w}x{h}: {:.1}% non-white pixels, {} distinct colours, {} viridis colours covering >= 300 px each\n",
        100.0 * frac,
        counts.len(),
        big_viridis.len()
    );
    std::fs::write(dir.join("screenshot-check.txt"), &summary).unwrap();
    println!("{summary}screenshot: {}", shot.display());
    assert!(frac > 0.05, "the page looks blank: {summary}");
    assert!(counts.len() > 200, "too few colours: {summary}");
    assert!(big_viridis.len() >= 15, "the heatmap is not drawn: {summary}");
}
