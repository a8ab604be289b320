#!/usr/bin/env bash
# Runs the commands of every fenced `sh` block of README.md verbatim, so a README that
# lies fails CI (`.ci/run` calls this). Each block runs in its own `bash -e` from the
# repository root, so a `cd` inside a block stays in that block; the first failing
# command fails the run, naming the block's line in README.md.
#
# Skipped, and said so:
#  - a block whose opening fence is directly preceded by a line
#      <!-- readme-ci: skip (why) -->
#    (for commands too long for CI, such as benches; the reason is printed);
#  - the test command under `# the tests`: .ci/run's tests step already runs that line.
#
# The blocks write what they write when a user runs them (gains.rs, runs/ at the root;
# both are .gitignored). Usage: scripts/readme-commands.sh [README.md]
set -euo pipefail
cd "$(dirname "$0")/.."
readme=${1:-README.md}
tests_line=$(grep -A1 '^# the tests' "$readme" | tail -n 1)
blocks=$(mktemp -d)
trap 'rm -rf "$blocks"' EXIT

# One file per `sh` block, named by the line of its opening fence; `.skip` beside it
# holds the reason when the block is marked.
awk -v dir="$blocks" '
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
' "$readme"

ran=0
skipped=0
for block in "$blocks"/*.sh; do
    line=$((10#$(basename "$block" .sh)))
    if [ -f "$block.skip" ]; then
        echo "=== README.md:$line: skipped $(cat "$block.skip")"
        skipped=$((skipped + 1))
        continue
    fi
    # The test command is the tests step's; everything else runs as written.
    grep -vxF -- "$tests_line" "$block" >"$block.run" || true
    echo "=== README.md:$line"
    sed -e '/^[[:space:]]*#/d' -e '/^[[:space:]]*$/d' -e 's/^/+ /' "$block.run"
    if ! bash -e -o pipefail "$block.run"; then
        echo "README.md:$line: a command of this block failed (run from the repository root)" >&2
        exit 1
    fi
    ran=$((ran + 1))
done
echo "README commands: $ran blocks run, $skipped skipped"
