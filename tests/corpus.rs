//! The malformed-file corpus (tests/corpus): every file gets the error (or, for what is
//! handled, the note) written for it in tests/corpus/EXPECTED, naming the file, and nothing
//! panics.

use std::path::{Path, PathBuf};
use std::time::Instant;

use zweibein::mesh::{self, prepare::prepare_with, repair};
use zweibein::pipeline::Pipeline;
use zweibein::progress::Silent;

/// The whole way in, as `zweibein compute` goes (with `--strict` when `strict`): read,
/// prepare, topology. Returns the notes.
fn load(path: &Path, strict: bool) -> Result<Vec<String>, String> {
    let soup = mesh::read(path).map_err(|e| e.to_string())?;
    let options = repair::Options {
        strict,
        weld_tolerance: None,
    };
    let prepared = prepare_with(soup, path, &options).map_err(|e| e.to_string())?;
    let mut pipeline = Pipeline::for_prepared(&prepared, path).map_err(|e| e.to_string())?;
    let topology = pipeline
        .topology(&Silent, &mut Default::default())
        .map_err(|e| e.to_string())?;
    let mut notes = prepared.notes;
    notes.extend(topology.notes.iter().cloned());
    Ok(notes)
}

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus")
}

/// The entries of tests/corpus/EXPECTED: (file, kind, text).
fn expected() -> Vec<(String, String, String)> {
    let text = std::fs::read_to_string(corpus().join("EXPECTED")).unwrap();
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|line| {
            let mut parts = line.splitn(3, " | ").map(|p| p.trim().to_string());
            let mut next = || parts.next().unwrap();
            (next(), next(), next())
        })
        .collect()
}

#[test]
fn every_corpus_file_gets_its_expected_message() {
    let mut listed = Vec::new();
    let mut failures = Vec::new();
    for (name, kind, text) in &expected() {
        let (name, kind, text) = (name.as_str(), kind.as_str(), text.as_str());
        listed.push(name.to_string());
        let path = corpus().join(name);
        let t0 = Instant::now();
        let result = load(&path, kind == "strict");
        let seconds = t0.elapsed().as_secs_f64();
        let ok = match (kind, &result) {
            ("error" | "strict", Err(e)) => e.contains(text) && e.contains(name),
            ("note", Ok(notes)) => notes.iter().any(|n| n.contains(text)),
            ("ok", Ok(_)) => true,
            _ => false,
        };
        if !ok {
            failures.push(format!("{name}: expected {kind} {text:?}, got {result:?}"));
        }
        // Fails fast: hostile counts are caught before anything of their size exists.
        if seconds > 20.0 {
            failures.push(format!("{name}: took {seconds:.1} s"));
        }
    }
    // Every file in the corpus is listed.
    for entry in std::fs::read_dir(corpus()).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        if name != "EXPECTED" && !listed.contains(&name) {
            failures.push(format!("{name}: not listed in EXPECTED"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The corpus through the binary, as a user meets it: `zweibein compute FILE` exits 1 with
/// the expected error on stderr for what is refused, 0 for what is handled, and never
/// prints a panic (a caught panic still prints "panicked" before the error line).
#[test]
fn the_binary_reads_the_corpus_without_panicking() {
    let mut failures = Vec::new();
    for (name, kind, text) in &expected() {
        let (name, kind, text) = (name.as_str(), kind.as_str(), text.as_str());
        let path = corpus().join(name);
        let mut args = vec!["compute", path.to_str().unwrap()];
        if kind == "strict" {
            args.push("--strict");
        }
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_zweibein"))
            .args(&args)
            .output()
            .expect("run zweibein");
        let stderr = String::from_utf8_lossy(&out.stderr);
        let code = out.status.code();
        let ok = match kind {
            "error" | "strict" => code == Some(1) && stderr.contains(text) && stderr.contains(name),
            _ => code == Some(0),
        };
        if !ok || stderr.contains("panicked") {
            failures.push(format!("{name} ({kind}): exit {code:?}, stderr {stderr}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
