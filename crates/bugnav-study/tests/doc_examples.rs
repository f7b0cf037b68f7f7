//! The study files shown in the README and in docs/study-file.md are valid study files:
//! a reader who copies one gets a study that runs.

use std::path::Path;

use bugnav_study::study::Study;

/// The ```toml blocks of a Markdown file that are study files (they have an `[[experiment]]`).
fn study_blocks(markdown: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut block: Option<String> = None;
    for line in markdown.lines() {
        match (&mut block, line.trim_start()) {
            (None, "```toml") => block = Some(String::new()),
            (Some(b), "```") => {
                if b.contains("[[experiment]]") {
                    out.push(b.clone());
                }
                block = None;
            }
            (Some(b), _) => {
                b.push_str(line);
                b.push('\n');
            }
            (None, _) => {}
        }
    }
    out
}

#[test]
fn the_documented_study_files_are_valid() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = std::env::temp_dir().join(format!("bugnav-doc-studies-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    // The examples' `folder = "maps/"` is relative to the study file: give it two maps.
    std::fs::create_dir_all(dir.join("maps")).unwrap();
    for m in ["room_box.toml", "reversal.toml"] {
        std::fs::copy(root.join("examples/maps").join(m), dir.join("maps").join(m)).unwrap();
    }
    let mut checked = 0;
    for doc in ["README.md", "docs/study-file.md"] {
        let text = std::fs::read_to_string(root.join(doc)).unwrap();
        let blocks = study_blocks(&text);
        assert!(!blocks.is_empty(), "{doc} shows no study file");
        for (k, b) in blocks.iter().enumerate() {
            let path = dir.join(format!("{}-{k}.toml", doc.replace('/', "-")));
            std::fs::write(&path, b).unwrap();
            let s = Study::load(&path).unwrap_or_else(|e| panic!("{doc}, study block {k}: {e}"));
            assert!(s.episodes() > 0);
            checked += 1;
        }
    }
    assert!(checked >= 2);
    std::fs::remove_dir_all(&dir).unwrap();
}
