//! The documentation says what the code is: the firmware loop shown in pid-nostd's README
//! and crate docs is the one CI builds.

use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn read(path: &str) -> String {
    std::fs::read_to_string(repo().join(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The `rust,ignore` blocks of a markdown file, each without its fences.
fn ignore_blocks(markdown: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut block: Option<String> = None;
    for line in markdown.lines() {
        match block.as_mut() {
            Some(text) if line == "```" => {
                blocks.push(std::mem::take(text));
                block = None;
            }
            Some(text) => {
                text.push_str(line);
                text.push('\n');
            }
            None if line == "```rust,ignore" => block = Some(String::new()),
            None => {}
        }
    }
    blocks
}

#[test]
fn the_firmware_loop_in_pid_nostd_docs_is_the_one_ci_builds() {
    let source = read("examples/firmware/src/bin/control_loop.rs");
    for doc in ["pid-nostd/README.md", "pid-nostd/doc/firmware.md"] {
        let blocks = ignore_blocks(&read(doc));
        assert!(
            blocks.contains(&source),
            "{doc} has no `rust,ignore` block equal to examples/firmware/src/bin/control_loop.rs: \
             copy the file into it"
        );
    }
    // The crate docs are the file above (rustdoc renders what lib.rs includes).
    assert!(read("pid-nostd/src/lib.rs").contains("include_str!(\"../doc/firmware.md\")"));
}
