//! Records the git commit the tool is built from, for the provenance of every output file.
//!
//! `GAITOPT_GIT_COMMIT` is the commit's full hash and `GAITOPT_GIT_DIRTY` is `true` when the
//! sources the build compiles (each crate's `src/`, `assets/`, `build.rs` and `Cargo.toml`, the
//! workspace's `Cargo.toml` and `Cargo.lock`) differ from it. Neither
//! is set where there is no git or no repository (a source archive, an sdist): the provenance
//! then has no commit.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let Some(top) = git(&["rev-parse", "--show-toplevel"]) else {
        return;
    };
    let Some(commit) = git(&["rev-parse", "HEAD"]) else {
        return;
    };
    // The build reruns when a commit, a checkout or `git add` writes HEAD or the index, and when
    // a compiled source changes (cargo scans a folder's files).
    let git_dir = git(&["rev-parse", "--absolute-git-dir"]).unwrap_or_else(|| format!("{top}/.git"));
    for path in [format!("{git_dir}/HEAD"), format!("{git_dir}/index")] {
        println!("cargo:rerun-if-changed={path}");
    }
    // Not the whole of `crates/`: the Python crate's own target folder lives there.
    let mut sources = vec!["Cargo.toml".to_string(), "Cargo.lock".to_string()];
    for krate in ["model", "optim", "experiments", "python"] {
        for part in ["src", "assets", "build.rs", "Cargo.toml"] {
            sources.push(format!("crates/{krate}/{part}"));
        }
    }
    sources.retain(|s| std::path::Path::new(&top).join(s).exists());
    for s in &sources {
        println!("cargo:rerun-if-changed={top}/{s}");
    }
    let mut status = vec!["-C", &top, "status", "--porcelain", "--untracked-files=no", "--"];
    status.extend(sources.iter().map(String::as_str));
    let dirty = git(&status).is_none_or(|s| !s.is_empty());
    println!("cargo:rustc-env=GAITOPT_GIT_COMMIT={commit}");
    println!("cargo:rustc-env=GAITOPT_GIT_DIRTY={dirty}");
}
