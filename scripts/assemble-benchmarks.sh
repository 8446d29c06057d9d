#!/usr/bin/env bash
# Assembles docs/BENCHMARKS.md from the per-area notes in docs/benchmarks/ (each written by
# the benchmark's owner next to the command that produced it).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$root/docs/BENCHMARKS.md"
{
    cat "$root/docs/benchmarks/README.md"
    for f in "$root"/docs/benchmarks/*.md; do
        [[ "$(basename "$f")" == README.md ]] && continue
        echo
        # Demote each note's headings by one level so they nest under this page's title.
        sed -e 's/^#/##/' "$f"
    done
} >"$out"
echo "wrote $out"
