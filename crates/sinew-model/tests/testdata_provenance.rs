//! Every file under `testdata/` has a provenance record in `testdata/PROVENANCE.tsv` (source
//! repository, commit, path, how it was made, the model's credits) whose size and SHA-256 match
//! the file, and every record names a file that exists. The records are written by
//! `scripts/import_testdata.py`.

use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::Path;

fn walk(dir: &Path, root: &Path, out: &mut Vec<String>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            walk(&p, root, out);
        } else {
            out.push(p.strip_prefix(root).unwrap().to_string_lossy().replace('\\', "/"));
        }
    }
}

#[test]
fn every_test_data_file_has_a_matching_provenance_record() {
    let root = sinew_model::reference::testdata_dir();
    let manifest = std::fs::read_to_string(root.join("PROVENANCE.tsv")).expect("testdata/PROVENANCE.tsv is part of the repository");
    let mut lines = manifest.lines();
    let header: Vec<&str> = lines.next().unwrap().split('\t').collect();
    assert_eq!(header, ["path", "bytes", "sha256", "repository", "commit", "repository_path", "how", "credits"]);
    let mut records = BTreeMap::new();
    for (i, line) in lines.enumerate() {
        let cols: Vec<&str> = line.split('\t').collect();
        assert_eq!(cols.len(), 8, "PROVENANCE.tsv row {}: {} columns", i + 2, cols.len());
        assert!(cols.iter().all(|c| !c.is_empty()), "PROVENANCE.tsv row {}: empty field", i + 2);
        let key = cols[0].to_string();
        assert!(records.insert(key.clone(), cols).is_none(), "PROVENANCE.tsv row {}: duplicate {key}", i + 2);
    }
    let mut files = Vec::new();
    walk(&root, &root, &mut files);
    files.retain(|f| f != "PROVENANCE.tsv");
    files.sort();
    let mut bytes = 0u64;
    for f in &files {
        let rec = records.get(f).unwrap_or_else(|| panic!("testdata/{f} has no provenance record in testdata/PROVENANCE.tsv"));
        let data = std::fs::read(root.join(f)).unwrap();
        assert_eq!(rec[1], data.len().to_string(), "testdata/{f}: size differs from its record");
        let digest: String = Sha256::digest(&data).iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(rec[2], digest, "testdata/{f}: SHA-256 differs from its record");
        if rec[3] != "-" {
            assert!(rec[4].len() == 40 && rec[5] != "-", "testdata/{f}: a copied file names its commit and path");
        }
        bytes += data.len() as u64;
    }
    for name in records.keys() {
        assert!(files.binary_search(name).is_ok(), "PROVENANCE.tsv names testdata/{name}, which does not exist");
    }
    println!("{} test data files, {:.1} MB, each with its provenance record", files.len(), bytes as f64 / 1e6);
    assert!(bytes < 80_000_000, "test data must stay under 80 MB, is {bytes} bytes");
}
