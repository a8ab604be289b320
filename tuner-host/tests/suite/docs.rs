//! The documentation says what the code is: the firmware loop shown in pid-nostd's README
//! and crate docs is the one CI builds.

use std::path::{Path, PathBuf};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn read(path: &str) -> String {
    std::fs::read_to_string(repo().join(path))
        .map_err(|e| format!("{path}: {e}"))
        .unwrap()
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

/// docs/reference/cli.md as the command line renders it: every subcommand's `--help`.
fn cli_reference() -> String {
    use clap::CommandFactory;
    let mut command = tuner_host::cli::Cli::command();
    command.build();
    let mut page = String::from(
        "# Command line\n\n\
         Every subcommand and option of `tuner-host`, as its `--help` prints them (in a build\n\
         with the `ros2` feature). Generated: a test fails when this page and `--help` differ,\n\
         and `EVOPID_BLESS=1 cargo test -p tuner-host --all-features --test suite -- docs::`\n\
         rewrites it.\n",
    );
    let mut stack = vec![command];
    while let Some(mut command) = stack.pop() {
        let name = command
            .get_bin_name()
            .unwrap_or(command.get_name())
            .to_string();
        let help = command.render_long_help().to_string();
        page.push_str(&format!(
            "\n## {name}\n\n```text\n{}\n```\n",
            help.trim_end()
        ));
        let mut subcommands: Vec<clap::Command> = command
            .get_subcommands()
            .filter(|sub| sub.get_name() != "help")
            .cloned()
            .collect();
        // Depth first, in the order `--help` lists them.
        subcommands.reverse();
        stack.extend(subcommands);
    }
    page
}

#[test]
#[cfg_attr(
    not(feature = "ros2"),
    ignore = "the reference documents the build with the ros2 feature"
)]
fn the_command_line_reference_is_what_help_prints() {
    let path = repo().join("docs/reference/cli.md");
    let page = cli_reference();
    if std::env::var_os("EVOPID_BLESS").is_some() {
        std::fs::write(&path, &page).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == page,
        "docs/reference/cli.md differs from --help: rewrite it with \
         EVOPID_BLESS=1 cargo test -p tuner-host --all-features --test suite -- docs::"
    );
}
