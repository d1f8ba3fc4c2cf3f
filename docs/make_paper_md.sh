#!/usr/bin/env bash
# Writes docs/paper.md from docs/paper.md.in and the output of the table programs, so that every
# number in the report's tables is generated, none typed. Markers in the template, each alone on
# its line:
#   @SUMMARY@                  a Markdown table of the programs' --summary counts
#   @OUTPUT tableN@            the program's whole output, fenced
#   @GREP tableN REGEX@        the output lines matching REGEX (grep -E), fenced
#   @CONSISTENT tableN REGEX@  the same, within the consistent setting's list of deviations only
# Usage: bash docs/make_paper_md.sh [BUILD_DIR]   (default: build; the programs must be built)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
bin="$build/examples"
template="$here/docs/paper.md.in"
out="$here/docs/paper.md"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

for n in 7 8 9 10 11 12; do
  if [ ! -x "$bin/table$n" ]; then
    echo "make_paper_md: $bin/table$n not found; build the examples first" >&2
    exit 1
  fi
  "$bin/table$n" > "$tmp/table$n.txt"
  "$bin/table$n" --summary | tail -n +2 > "$tmp/summary$n.csv"
done

summary() {
  echo "| Table | values | published | as_published reproduces | E | D | N | other | consistent reproduces |"
  echo "|---|---|---:|---:|---:|---:|---:|---:|---:|"
  cat "$tmp"/summary7.csv "$tmp"/summary8.csv "$tmp"/summary9.csv "$tmp"/summary10.csv \
      "$tmp"/summary11.csv "$tmp"/summary12.csv |
    awk -F, '{ printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", $1, ($2 == "text" ? "text" : "table cells"), $3, $5, $6, $8, $7, $9, $4 }'
}

fenced() {
  echo '```text'
  cat
  echo '```'
}

while IFS= read -r line || [ -n "$line" ]; do
  case "$line" in
    "@SUMMARY@")
      summary ;;
    "@OUTPUT table"*"@")
      name="${line#@OUTPUT }"; name="${name%@}"
      fenced < "$tmp/$name.txt" ;;
    "@GREP table"*"@")
      rest="${line#@GREP }"; rest="${rest%@}"; name="${rest%% *}"; regex="${rest#* }"
      grep -E -- "$regex" "$tmp/$name.txt" | sed 's/^ *//' | fenced ;;
    "@CONSISTENT table"*"@")
      rest="${line#@CONSISTENT }"; rest="${rest%@}"; name="${rest%% *}"; regex="${rest#* }"
      sed -n '/^--- consistent/,/^--- as_published/p' "$tmp/$name.txt" | grep -E -- "$regex" |
        sed 's/^ *//' | fenced ;;
    *)
      printf '%s\n' "$line" ;;
  esac
done < "$template" > "$out"
echo "wrote $out"
