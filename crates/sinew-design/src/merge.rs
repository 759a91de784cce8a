//! Sharded studies: every run records its identity in `shard.json`, and [`merge_shards`] joins
//! the output folders of the shards `0..N` of one study into the output a single run would write.
//!
//! * **Identity.** `shard.json` holds the study name, the FNV-1a 64 hash of the study file's
//!   bytes ([`study_hash`]), the shard index and count (`0`/`1` for an unsharded run), the search
//!   strategy, the variable names and the number of evaluated designs. Shards merge only when
//!   they come from the same study file text, agree on the shard count, and cover `0..N` exactly
//!   once.
//! * **Grid.** A grid shard holds the grid ids with `id % N == I`, so the merged `results.csv`
//!   is the shards' rows, unchanged, sorted by id under the common header: byte for byte the file
//!   of an unsharded run. The best design (lowest finite score, ties to the lowest id, as in
//!   [`crate::run::run_study`]) is the best of the shard that evaluated it, so that shard's
//!   `best.toml` and `series_<motion>.json` are copied unchanged.
//! * **GA / CMA-ES.** Shards are independent restarts whose ids all start at 0. The merged
//!   `results.csv` renumbers design `id` of shard `I` (of `N`) to `id * N + I` — the shard is
//!   `merged_id % N` and its own id `merged_id / N`, the grid's partition convention — and sorts
//!   by that id; the best over all shards gives `best.toml` (its `design =` line renumbered the
//!   same way) and the series.
//!
//! No model or engine is needed: merging reads only the shards' files.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// File name of the shard identity record.
pub const SHARD_FILE: &str = "shard.json";

/// FNV-1a, 64 bit.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The study hash recorded in `shard.json`: FNV-1a 64 of the study file's bytes, 16 hex digits.
pub fn study_hash(text: &str) -> String {
    format!("{:016x}", fnv1a64(text.as_bytes()))
}

/// Contents of `shard.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardInfo {
    /// Study name (`[study] name`).
    pub study: String,
    /// [`study_hash`] of the study file text.
    pub study_hash: String,
    /// Shard index, 0-based (0 for an unsharded run).
    pub shard: usize,
    /// Shard count (1 for an unsharded run).
    pub shards: usize,
    /// Search strategy (`"grid"`, `"genetic"`, `"cmaes"`).
    pub search: String,
    /// Design variable names, in column order.
    pub variables: Vec<String>,
    /// Designs evaluated by this run (rows of its `results.csv`).
    pub designs: usize,
    /// Grid designs of this shard skipped because they lie in an excluded region.
    #[serde(default)]
    pub excluded: usize,
    /// For a merged folder: how many shards it was merged from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub merged_from: Option<usize>,
}

impl ShardInfo {
    /// The identity of `run`, shard `shard` (`None`: unsharded, recorded as 0 of 1).
    pub fn of_run(engine: &crate::runner::Engine, run: &crate::run::StudyRun, shard: Option<(usize, usize)>) -> ShardInfo {
        let study = &engine.study;
        let (shard, shards) = shard.unwrap_or((0, 1));
        ShardInfo {
            study: study.name.clone(),
            study_hash: study_hash(&study.text),
            shard,
            shards,
            search: run.strategy.to_string(),
            variables: study.variables.iter().map(|v| v.name.clone()).collect(),
            designs: run.rows.len(),
            excluded: run.excluded,
            merged_from: None,
        }
    }

    /// Writes `dir/shard.json`.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(dir)?;
        let mut text = serde_json::to_string_pretty(self).map_err(std::io::Error::other)?;
        text.push('\n');
        std::fs::write(dir.join(SHARD_FILE), text)
    }

    /// Reads `dir/shard.json`.
    pub fn read(dir: &Path) -> Result<ShardInfo, MergeError> {
        let path = dir.join(SHARD_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                if dir.is_dir() {
                    err(format!("{}: no {SHARD_FILE} (not an output folder of `sinew study`, or the shard did not finish)", dir.display()))
                } else {
                    err(format!("{}: no such folder", dir.display()))
                }
            } else {
                err(format!("{}: cannot read: {e}", path.display()))
            }
        })?;
        let info: ShardInfo = serde_json::from_str(&text).map_err(|e| err(format!("{}: invalid {SHARD_FILE}: {e}", path.display())))?;
        if info.shards == 0 || info.shard >= info.shards {
            return Err(err(format!("{}: shard index {} is out of range for {} shards", path.display(), info.shard, info.shards)));
        }
        Ok(info)
    }
}

/// Why shards could not be merged.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct MergeError(pub String);

fn err(s: impl Into<String>) -> MergeError {
    MergeError(s.into())
}

/// What [`merge_shards`] wrote.
#[derive(Clone, Debug)]
pub struct MergeSummary {
    /// Identity of the merged folder (shard 0 of 1, `merged_from = N`).
    pub info: ShardInfo,
    /// Best design as (merged id, score, shard index), if any design has a finite score.
    pub best: Option<(usize, f64, usize)>,
    /// Files written.
    pub written: Vec<PathBuf>,
}

struct Shard {
    dir: PathBuf,
    info: ShardInfo,
}

struct CsvRow {
    /// Merged id.
    id: usize,
    /// Id in its shard.
    local_id: usize,
    shard: usize,
    score: f64,
    /// True if some frame of some motion failed (such a design is never the best).
    failed: bool,
    /// The line after its id field and comma.
    rest: String,
}

fn list(v: &[usize]) -> String {
    v.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(", ")
}

/// Checks that `dirs` are the shards `0..N` of one study, each exactly once; returns them sorted by index.
fn check_shards(dirs: &[PathBuf]) -> Result<Vec<Shard>, MergeError> {
    if dirs.is_empty() {
        return Err(err("no shard folders given"));
    }
    let mut shards = Vec::with_capacity(dirs.len());
    for d in dirs {
        shards.push(Shard { dir: d.clone(), info: ShardInfo::read(d)? });
    }
    let first = &shards[0];
    for s in &shards[1..] {
        if s.info.study_hash != first.info.study_hash {
            return Err(err(format!(
                "{} is a shard of a different study: study '{}' with file hash {}, but {} is study '{}' with file hash {} \
                 (shards merge only when run from the same study file text)",
                s.dir.display(),
                s.info.study,
                s.info.study_hash,
                first.dir.display(),
                first.info.study,
                first.info.study_hash
            )));
        }
        if s.info.shards != first.info.shards {
            return Err(err(format!(
                "{} is shard {} of {}, but {} is shard {} of {}: all shards must come from runs with the same shard count",
                s.dir.display(),
                s.info.shard,
                s.info.shards,
                first.dir.display(),
                first.info.shard,
                first.info.shards
            )));
        }
        if s.info.search != first.info.search || s.info.variables != first.info.variables {
            return Err(err(format!("{} and {} disagree on the search or the variables", s.dir.display(), first.dir.display())));
        }
    }
    let n = first.info.shards;
    let mut by_index: BTreeMap<usize, Vec<&Path>> = BTreeMap::new();
    for s in &shards {
        by_index.entry(s.info.shard).or_default().push(&s.dir);
    }
    let missing: Vec<usize> = (0..n).filter(|i| !by_index.contains_key(i)).collect();
    let duplicate: Vec<String> = by_index
        .iter()
        .filter(|(_, ds)| ds.len() > 1)
        .map(|(i, ds)| format!("{i} ({})", ds.iter().map(|d| d.display().to_string()).collect::<Vec<_>>().join(", ")))
        .collect();
    if !missing.is_empty() || !duplicate.is_empty() {
        let mut msg = format!("study '{}' was run as {n} shards (0..{}); ", first.info.study, n - 1);
        let mut parts = Vec::new();
        if !missing.is_empty() {
            parts.push(format!("missing shard{} {}", if missing.len() > 1 { "s" } else { "" }, list(&missing)));
        }
        if !duplicate.is_empty() {
            parts.push(format!("shard{} given more than once: {}", if duplicate.len() > 1 { "s" } else { "" }, duplicate.join("; ")));
        }
        msg.push_str(&parts.join("; "));
        return Err(err(msg));
    }
    shards.sort_by_key(|s| s.info.shard);
    Ok(shards)
}

/// Reads a shard's `results.csv`: (header, rows).
fn read_rows(s: &Shard, grid: bool, n: usize) -> Result<(String, Vec<CsvRow>), MergeError> {
    let path = s.dir.join("results.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| err(format!("{}: cannot read: {e}", path.display())))?;
    let bytes = text.as_bytes();
    // Each record's raw text is kept (the merged file repeats the shard's rows byte for byte):
    // from its start (past the blank lines its position includes) to the next record's start.
    let skip_blank = |at: usize| at + bytes[at..].iter().take_while(|b| matches!(b, b'\n' | b'\r')).count();
    let line_at = |at: usize| bytes[..at].iter().filter(|b| **b == b'\n').count() + 1;
    let mut records = Vec::new();
    let mut reader = csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(bytes);
    for r in reader.records() {
        let r = r.map_err(|e| err(format!("{}: {e}", path.display())))?;
        let start = skip_blank((r.position().map_or(0, |p| p.byte()) as usize).min(bytes.len()));
        records.push((start, r));
    }
    let ends: Vec<usize> = records.iter().skip(1).map(|(start, _)| *start).chain(std::iter::once(bytes.len())).collect();
    let raw = |k: usize| text[records[k].0..ends[k]].trim_end_matches(['\n', '\r']);
    let Some((_, head)) = records.first() else { return Err(err(format!("{}: empty file", path.display()))) };
    let header = raw(0).to_string();
    let score_col = 1 + s.info.variables.len();
    let failed_cols: Vec<usize> = head.iter().enumerate().filter(|(_, h)| h.ends_with("_failed_frames")).map(|(i, _)| i).collect();
    if head.get(score_col) != Some("score") || head.get(0) != Some("design") {
        return Err(err(format!("{}: unexpected header (expected design, {} variables, score, ...)", path.display(), s.info.variables.len())));
    }
    let mut rows = Vec::new();
    for (k, (start, rec)) in records.iter().enumerate().skip(1) {
        let bad = |what: &str| err(format!("{}:{}: {what}", path.display(), line_at(*start)));
        let rest = raw(k).split_once(',').ok_or_else(|| bad("not a CSV row"))?.1;
        let local_id: usize = rec[0].trim().parse().map_err(|_| bad("design id is not an integer"))?;
        let score: f64 = rec.get(score_col).ok_or_else(|| bad("missing score"))?.trim().parse().map_err(|_| bad("score is not a number"))?;
        if grid && local_id % n != s.info.shard {
            return Err(bad(&format!("grid design {local_id} does not belong to shard {} of {n} (id % {n} = {})", s.info.shard, local_id % n)));
        }
        let id = if grid { local_id } else { local_id * n + s.info.shard };
        let failed = failed_cols.iter().any(|c| rec.get(*c).is_some_and(|v| v.trim() != "0"));
        rows.push(CsvRow { id, local_id, shard: s.info.shard, score, failed, rest: rest.to_string() });
    }
    if rows.len() != s.info.designs {
        return Err(err(format!(
            "{}: {} rows, but {} says the shard evaluated {} designs (incomplete or overwritten shard?)",
            path.display(),
            rows.len(),
            s.dir.join(SHARD_FILE).display(),
            s.info.designs
        )));
    }
    Ok((header, rows))
}

/// Merges the output folders of the shards `0..N` of one study into `out` (see the module docs):
/// `results.csv`, `best.toml`, `series_<motion>.json`, `study.toml` and `shard.json`.
pub fn merge_shards(dirs: &[PathBuf], out: &Path) -> Result<MergeSummary, MergeError> {
    let shards = check_shards(dirs)?;
    let canon = |p: &Path| std::fs::canonicalize(p).ok();
    if let Some(o) = canon(out) {
        if let Some(s) = shards.iter().find(|s| canon(&s.dir).as_ref() == Some(&o)) {
            return Err(err(format!("the output folder {} is one of the shard folders", s.dir.display())));
        }
    }
    let first = &shards[0].info;
    let n = first.shards;
    let grid = first.search == "grid";

    // Rows.
    let mut header: Option<(String, &Path)> = None;
    let mut rows: Vec<CsvRow> = Vec::new();
    for s in &shards {
        let (h, r) = read_rows(s, grid, n)?;
        match &header {
            None => header = Some((h, &s.dir)),
            Some((h0, d0)) if *h0 != h => {
                return Err(err(format!("{}/results.csv and {}/results.csv have different headers", s.dir.display(), d0.display())));
            }
            _ => {}
        }
        rows.extend(r);
    }
    rows.sort_by_key(|r| r.id);
    if let Some(w) = rows.windows(2).find(|w| w[0].id == w[1].id) {
        return Err(err(format!("design {} appears in shard {} and shard {}", w[0].id, w[0].shard, w[1].shard)));
    }
    let (header, _) = header.expect("at least one shard");
    let mut csv = header;
    csv.push('\n');
    for r in &rows {
        writeln!(csv, "{},{}", r.id, r.rest).unwrap();
    }

    // Best: lowest finite score of the designs that solved every frame, ties to the lowest id
    // (as in run_study).
    let best = rows.iter().filter(|r| r.score.is_finite() && !r.failed).min_by(|a, b| a.score.partial_cmp(&b.score).unwrap().then(a.id.cmp(&b.id)));
    let mut best_files: Vec<(String, Vec<u8>)> = Vec::new();
    if let Some(b) = best {
        let sdir = &shards[b.shard].dir;
        let path = sdir.join("best.toml");
        let text =
            std::fs::read_to_string(&path).map_err(|e| err(format!("{}: cannot read: {e} (the shard's best design is {})", path.display(), b.local_id)))?;
        let design_line = format!("design = {}", b.local_id);
        let score_line = format!("score = {}", b.score);
        if !text.lines().any(|l| l == design_line) || !text.lines().any(|l| l == score_line) {
            return Err(err(format!(
                "{}: does not describe the shard's best design {} (score {}) from its results.csv (stale file?)",
                path.display(),
                b.local_id,
                b.score
            )));
        }
        let text = if grid {
            text
        } else {
            let mut t = String::new();
            let mut renumbered = false;
            for l in text.split_inclusive('\n') {
                if !renumbered && l.trim_end() == design_line {
                    renumbered = true;
                    writeln!(t, "design = {}", b.id).unwrap();
                    writeln!(t, "# merged from {n} {} restarts: design {} of shard {} (merged id = id * {n} + shard)", first.search, b.local_id, b.shard)
                        .unwrap();
                } else {
                    t.push_str(l);
                }
            }
            t
        };
        best_files.push(("best.toml".into(), text.into_bytes()));
        let entries = std::fs::read_dir(sdir).map_err(|e| err(format!("{}: cannot list: {e}", sdir.display())))?;
        let mut series: Vec<String> = entries
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|f| f.starts_with("series_") && f.ends_with(".json"))
            .collect();
        series.sort();
        for f in series {
            let p = sdir.join(&f);
            let bytes = std::fs::read(&p).map_err(|e| err(format!("{}: cannot read: {e}", p.display())))?;
            best_files.push((f, bytes));
        }
    }

    // The study file copy: must be the text the shards hashed.
    let study_path = shards[0].dir.join("study.toml");
    let study_text = std::fs::read_to_string(&study_path).map_err(|e| err(format!("{}: cannot read: {e}", study_path.display())))?;
    if study_hash(&study_text) != first.study_hash {
        return Err(err(format!(
            "{}: its hash {} differs from the shard's recorded study hash {}",
            study_path.display(),
            study_hash(&study_text),
            first.study_hash
        )));
    }

    let info = ShardInfo {
        study: first.study.clone(),
        study_hash: first.study_hash.clone(),
        shard: 0,
        shards: 1,
        search: first.search.clone(),
        variables: first.variables.clone(),
        designs: rows.len(),
        excluded: shards.iter().map(|s| s.info.excluded).sum(),
        merged_from: Some(n),
    };
    let io = |p: &Path, e: std::io::Error| err(format!("{}: cannot write: {e}", p.display()));
    std::fs::create_dir_all(out).map_err(|e| io(out, e))?;
    let mut written = Vec::new();
    let mut put = |name: &str, bytes: &[u8]| -> Result<(), MergeError> {
        let p = out.join(name);
        std::fs::write(&p, bytes).map_err(|e| io(&p, e))?;
        written.push(p);
        Ok(())
    };
    put("results.csv", csv.as_bytes())?;
    put("study.toml", study_text.as_bytes())?;
    for (name, bytes) in &best_files {
        put(name, bytes)?;
    }
    info.write(out).map_err(|e| io(&out.join(SHARD_FILE), e))?;
    written.push(out.join(SHARD_FILE));
    Ok(MergeSummary { info, best: best.map(|b| (b.id, b.score, b.shard)), written })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a64_reference_values() {
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x85944171f73967e8);
        assert_eq!(study_hash(""), "cbf29ce484222325");
    }

    fn shard(dir: &Path, i: usize, n: usize, search: &str, rows: &[(usize, f64)], study_text: &str) {
        std::fs::create_dir_all(dir).unwrap();
        let mut csv = String::from("design,a,score,m_x\n");
        for (id, s) in rows {
            csv.push_str(&format!("{id},{},{s},{}\n", *id as f64 * 0.5, s * 2.0));
        }
        std::fs::write(dir.join("results.csv"), csv).unwrap();
        std::fs::write(dir.join("study.toml"), study_text).unwrap();
        if let Some((id, s)) = rows.iter().filter(|r| r.1.is_finite()).min_by(|a, b| a.1.partial_cmp(&b.1).unwrap().then(a.0.cmp(&b.0))) {
            std::fs::write(dir.join("best.toml"), format!("[best]\ndesign = {id}\nscore = {s}\n")).unwrap();
            std::fs::write(dir.join("series_m.json"), format!("{{\"shard\":{i}}}")).unwrap();
        }
        let info = ShardInfo {
            study: "t".into(),
            study_hash: study_hash(study_text),
            shard: i,
            shards: n,
            search: search.into(),
            variables: vec!["a".into()],
            designs: rows.len(),
            excluded: 0,
            merged_from: None,
        };
        info.write(dir).unwrap();
    }

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("sinew-merge-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn grid_and_restart_merges() {
        let t = tmp("grid");
        shard(&t.join("s0"), 0, 2, "grid", &[(0, 0.9), (2, 0.5), (4, f64::NAN)], "x");
        shard(&t.join("s1"), 1, 2, "grid", &[(1, 0.7), (3, 0.5)], "x");
        let m = merge_shards(&[t.join("s1"), t.join("s0")], &t.join("m")).unwrap();
        assert_eq!(m.best.map(|b| (b.0, b.2)), Some((2, 0)));
        let csv = std::fs::read_to_string(t.join("m/results.csv")).unwrap();
        let ids: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
        assert_eq!(ids, ["0", "1", "2", "3", "4"]);
        assert_eq!(std::fs::read_to_string(t.join("m/best.toml")).unwrap(), "[best]\ndesign = 2\nscore = 0.5\n");

        shard(&t.join("g0"), 0, 2, "genetic", &[(0, 0.9), (1, 0.6)], "y");
        shard(&t.join("g1"), 1, 2, "genetic", &[(0, 0.4), (1, 0.8)], "y");
        let m = merge_shards(&[t.join("g0"), t.join("g1")], &t.join("gm")).unwrap();
        assert_eq!(m.best.map(|b| (b.0, b.2)), Some((1, 1)));
        let csv = std::fs::read_to_string(t.join("gm/results.csv")).unwrap();
        let ids: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
        assert_eq!(ids, ["0", "1", "2", "3"]);
        assert!(std::fs::read_to_string(t.join("gm/best.toml")).unwrap().starts_with("[best]\ndesign = 1\n# merged"));
        let _ = std::fs::remove_dir_all(&t);
    }

    #[test]
    fn merge_errors() {
        let t = tmp("errors");
        shard(&t.join("s0"), 0, 3, "grid", &[(0, 0.9)], "x");
        shard(&t.join("s1"), 1, 3, "grid", &[(1, 0.7)], "x");
        shard(&t.join("o1"), 1, 3, "grid", &[(1, 0.7)], "other");
        let e = merge_shards(&[t.join("s0"), t.join("s1")], &t.join("m")).unwrap_err().0;
        assert!(e.contains("missing shard 2"), "{e}");
        let e = merge_shards(&[t.join("s0"), t.join("s1"), t.join("s1")], &t.join("m")).unwrap_err().0;
        assert!(e.contains("missing shard 2") && e.contains("more than once: 1"), "{e}");
        let e = merge_shards(&[t.join("s0"), t.join("o1")], &t.join("m")).unwrap_err().0;
        assert!(e.contains("o1") && e.contains("different study"), "{e}");
        let e = merge_shards(&[t.join("nope")], &t.join("m")).unwrap_err().0;
        assert!(e.contains("no such folder"), "{e}");
        let _ = std::fs::remove_dir_all(&t);
    }
}
