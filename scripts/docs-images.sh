#!/usr/bin/env bash
# scripts/docs-images.sh DEMO_DIR
# Copies the demo's figures that README.md and docs/*.md show into docs/images/, as docs/images/SOURCES.txt lists
# them (`make docs-images` runs the demo first). The demo's outputs are byte-identical for the same code, so the
# images in git are exactly what `make demo` draws.
set -euo pipefail
demo=${1:?usage: docs-images.sh DEMO_DIR}
src=$(cd "$(dirname "$0")/.." && pwd)
dst="$src/docs/images"
shopt -s nullglob
status=0
while read -r name from; do
  [[ -z "$name" || "$name" == \#* ]] && continue
  matches=( "$demo"/$from )
  if (( ${#matches[@]} == 0 )); then
    echo "docs-images: $demo/$from: no such file in the demo's output (docs/images/SOURCES.txt, $name)" >&2
    status=1
    continue
  fi
  cp "${matches[0]}" "$dst/$name.tmp-$$" && mv "$dst/$name.tmp-$$" "$dst/$name"
  echo "docs/images/$name <- ${matches[0]#"$demo"/}"
done < "$dst/SOURCES.txt"
exit $status
