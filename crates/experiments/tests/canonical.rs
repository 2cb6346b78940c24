//! The committed canonical results are what the code produces today.

use std::path::Path;
use std::process::Command;

#[test]
fn committed_optimal_gait_summary_is_reproduced() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = std::env::temp_dir().join(format!("gaitopt-canonical-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let status = Command::new(env!("CARGO_BIN_EXE_gait"))
        .current_dir(&repo)
        .args(["sweep", "experiments/optimal-gait.json", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
    for file in ["summary.json", "points.csv"] {
        let fresh = std::fs::read_to_string(out.join(file)).unwrap();
        let committed = std::fs::read_to_string(repo.join("results/optimal-gait").join(file)).unwrap();
        assert!(
            fresh == committed,
            "results/optimal-gait/{file} is stale: run `make optimal-gait` and commit it"
        );
    }
    let _ = std::fs::remove_dir_all(&out);
}
