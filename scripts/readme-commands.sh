#!/usr/bin/env bash
# Runs the commands of every fenced `sh` block of README.md, and of the guide's pages
# (docs/), verbatim, so documentation that lies fails CI (`.ci/run` calls this). Each
# block runs in its own `bash -e` from the repository root, so a `cd` inside a block stays
# in that block; the first failing command fails the run, naming the file and the line of
# the block.
#
# Skipped, and said so:
#  - a block whose opening fence is directly preceded by a line
#      <!-- readme-ci: skip (why) -->
#    (for commands too long for CI, such as benches, or that need a live robot; the
#    reason is printed);
#  - the test command under `# the tests` in README.md: .ci/run's tests step already runs
#    that line, wherever it is repeated.
#
# The blocks write what they write when a user runs them (gains.rs, runs/ at the root;
# both are .gitignored). Files run in the order given, blocks in the order they appear.
# Usage: scripts/readme-commands.sh [FILE.md ...]   (default: README.md)
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -gt 0 ] || set -- README.md
tests_line=$(grep -A1 '^# the tests' README.md | tail -n 1)
blocks=$(mktemp -d)
trap 'rm -rf "$blocks"' EXIT

ran=0
skipped=0
for doc in "$@"; do
    dir="$blocks/$(echo "$doc" | tr '/' '_')"
    mkdir -p "$dir"
    # One file per `sh` block, named by the line of its opening fence; `.skip` beside it
    # holds the reason when the block is marked.
    awk -v dir="$dir" '
        /^```/ && inblock { inblock = 0; close(file); next }
        /^```sh[[:space:]]*$/ {
            inblock = 1; file = sprintf("%s/%05d.sh", dir, NR)
            printf "" > file
            if (prev ~ /^<!-- readme-ci: skip/) {
                why = prev; sub(/^<!-- readme-ci: skip */, "", why); sub(/ *-->.*$/, "", why)
                print why > (file ".skip"); close(file ".skip")
            }
            next
        }
        inblock { print > file }
        { prev = $0 }
    ' "$doc"
    for block in "$dir"/*.sh; do
        [ -e "$block" ] || continue
        line=$((10#$(basename "$block" .sh)))
        if [ -f "$block.skip" ]; then
            echo "=== $doc:$line: skipped $(cat "$block.skip")"
            skipped=$((skipped + 1))
            continue
        fi
        # The test command is the tests step's; everything else runs as written.
        grep -vxF -- "$tests_line" "$block" >"$block.run" || true
        echo "=== $doc:$line"
        sed -e '/^[[:space:]]*#/d' -e '/^[[:space:]]*$/d' -e 's/^/+ /' "$block.run"
        if ! bash -e -o pipefail "$block.run"; then
            echo "$doc:$line: a command of this block failed (run from the repository root)" >&2
            exit 1
        fi
        ran=$((ran + 1))
    done
done
echo "documentation commands: $ran blocks run, $skipped skipped ($# files)"
