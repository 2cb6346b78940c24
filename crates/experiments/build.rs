//! Records what the tool is built from: the git commit, for the provenance of every output file,
//! and a hash of the compiled sources, which keys the sweep's resumable point files.
//!
//! - `GAITOPT_GIT_COMMIT` is the commit's full hash and `GAITOPT_GIT_DIRTY` is `true` when the
//!   sources the build compiles differ from it. Neither is set where there is no git or no
//!   repository (a source archive, an sdist): the provenance then has no commit.
//! - `GAITOPT_SOURCE_HASH` (always set) is FNV-1a over those sources' paths and bytes, the
//!   compiler's `rustc -vV` and the target. Unlike a hash of the running executable it is the
//!   same whether the code runs as the `gait` binary or inside the Python extension (where the
//!   executable is the interpreter), and it changes with every edit, committed or not.
//!
//! The sources: each crate's `src/`, `assets/`, `build.rs` and `Cargo.toml` (model, optim,
//! experiments, python) and the workspace's `Cargo.toml` and `Cargo.lock`.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs git without its optional locks, so that a build never writes the repository: `git
/// status` would otherwise refresh the index (after a fresh clone it does), and a git command of
/// the user's running at the same time could find it locked.
fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .env("GIT_OPTIONAL_LOCKS", "0")
        .args(args)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// The compiled sources that exist, relative to the workspace root, in a fixed order.
fn sources(top: &Path) -> Vec<String> {
    // Not the whole of `crates/`: a target folder of the Python crate's own, from before it joined
    // the workspace, may live there.
    let mut sources = vec!["Cargo.toml".to_string(), "Cargo.lock".to_string()];
    for krate in ["model", "optim", "experiments", "python"] {
        for part in ["src", "assets", "build.rs", "Cargo.toml"] {
            sources.push(format!("crates/{krate}/{part}"));
        }
    }
    sources.retain(|s| top.join(s).exists());
    sources
}

/// Every file under `path` (or `path` itself), sorted, so that the hash does not depend on the
/// order a directory lists its entries.
fn files(path: &Path, out: &mut Vec<PathBuf>) {
    if path.is_dir() {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(path)
            .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
            .unwrap_or_default();
        entries.sort();
        for e in entries {
            files(&e, out);
        }
    } else {
        out.push(path.to_path_buf());
    }
}

/// FNV-1a, 64 bit, continued from `h` over `bytes` (the hash `output::fnv1a` computes).
fn fnv1a(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

fn source_hash(top: &Path, sources: &[String]) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for s in sources {
        let mut all = Vec::new();
        files(&top.join(s), &mut all);
        for f in all {
            let relative = f.strip_prefix(top).unwrap_or(&f).to_string_lossy().into_owned();
            h = fnv1a(h, relative.as_bytes());
            h = fnv1a(h, &std::fs::read(&f).unwrap_or_default());
        }
    }
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let version = Command::new(rustc)
        .arg("-vV")
        .output()
        .map(|o| o.stdout)
        .unwrap_or_default();
    h = fnv1a(h, &version);
    h = fnv1a(h, std::env::var("TARGET").unwrap_or_default().as_bytes());
    format!("{h:016x}")
}

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    // This crate is `crates/experiments` of the workspace.
    let top = manifest.join("../..");
    let sources = sources(&top);
    // Cargo scans a folder's files: the build reruns when a compiled source changes.
    for s in &sources {
        println!("cargo:rerun-if-changed={}", top.join(s).display());
    }
    println!("cargo:rustc-env=GAITOPT_SOURCE_HASH={}", source_hash(&top, &sources));
    let Some(repo) = git(&["-C", &top.to_string_lossy(), "rev-parse", "--show-toplevel"]) else {
        return;
    };
    // The build reruns when the commit changes: a checkout writes HEAD; a commit, a reset or a
    // pull writes the branch's ref, a file under refs/heads (cargo scans a folder's files, new
    // ones too) or, right after a clone or a gc, a line of packed-refs. Not the index, which any
    // `git status` refreshes: the user's own would recompile this crate. An edit of a source
    // reruns it through the source's own path above, so the dirty flag follows as well.
    let git_dir = git(&["-C", &repo, "rev-parse", "--absolute-git-dir"]).unwrap_or_else(|| format!("{repo}/.git"));
    // A worktree's refs are the main repository's (git 2.31 has `--path-format`).
    let common = git(&["-C", &repo, "rev-parse", "--path-format=absolute", "--git-common-dir"])
        .unwrap_or_else(|| git_dir.clone());
    let mut watched = vec![format!("{git_dir}/HEAD"), format!("{common}/refs/heads")];
    // A watched path that does not exist would rerun the script at every build.
    let packed = format!("{common}/packed-refs");
    if Path::new(&packed).exists() {
        watched.push(packed);
    }
    for path in watched {
        println!("cargo:rerun-if-changed={path}");
    }
    let Some(commit) = git(&["-C", &repo, "rev-parse", "HEAD"]) else {
        return;
    };
    // Pathspecs relative to this workspace's root, wherever the repository's top is.
    let top = top.to_string_lossy();
    let mut status = vec!["-C", &top, "status", "--porcelain", "--untracked-files=no", "--"];
    status.extend(sources.iter().map(String::as_str));
    let dirty = git(&status).is_none_or(|s| !s.is_empty());
    println!("cargo:rustc-env=GAITOPT_GIT_COMMIT={commit}");
    println!("cargo:rustc-env=GAITOPT_GIT_DIRTY={dirty}");
}
