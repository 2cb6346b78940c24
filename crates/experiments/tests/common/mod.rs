//! Helpers shared by the integration tests.

/// `text` without the git commit that built it: the provenance's `"git": { ... }` block of a
/// pretty-printed JSON file and the `- built from git commit` line of a REPORT.md. The
/// committed results name the commit that made them, which is never the one under test;
/// everything else must stay byte for byte the same.
pub fn without_git(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut in_block = false;
    for line in text.split_inclusive('\n') {
        let t = line.trim_start();
        if in_block {
            in_block = !t.starts_with('}');
        } else if t.starts_with("\"git\": {") {
            in_block = true;
        } else if !t.starts_with("- built from git commit") {
            out.push_str(line);
        }
    }
    out
}
