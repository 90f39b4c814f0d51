#!/usr/bin/env bash
# Regenerates the pictures in docs/pictures/ (review the diff before committing):
#   bash docs/pictures/regenerate.sh
# Needs node, Chromium and the browser test's packages (npm ci --prefix tests/browser) for
# the viewer's screenshots; the real recording's pictures need ../shared/data.
set -euo pipefail
cd "$(dirname "$0")/../.."
fbm() { cargo run -q --release -p fbm -- "$@"; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
pics=docs/pictures
# A screenshot of a viewer page halfway through (tests/browser/view_test.mjs takes it).
shot() { node tests/browser/view_test.mjs "$1" "$out/shots" > /dev/null && cp "$out/shots/view-1.png" "$2"; }
# An SVG as PNG, through the same headless Chromium.
png() {
  chromium --headless --no-sandbox --disable-gpu --disable-background-networking --disable-component-update \
    --disable-sync --no-first-run --hide-scrollbars --window-size="$3" --screenshot="$PWD/$2" "file://$1" 2> /dev/null
}
fbm demo -o "$out/demo" > /dev/null
shot "$out/demo/human.view.html" "$pics/demo-human.view.png"
cp "$out/demo/human.skeleton.svg" "$pics/demo-human.skeleton.svg"
cp "$out/demo/human.classes.svg" "$pics/demo-human.classes.svg"
png "$out/demo/human.matrices.svg" "$pics/demo-human.matrices.png" 1328,600
tennis=../shared/data/kineticstoolkit/kinematics_tennis_serve.c3d
if [ -f "$tennis" ]; then
  fbm view "$tennis" -o "$out/tennis.view.html" -q > /dev/null
  shot "$out/tennis.view.html" "$pics/tennis.view.png"
  fbm render "$tennis" -o "$pics/tennis.skeleton.svg" -q > /dev/null
else
  echo "NOTICE: $tennis not found; the real recording's pictures were left as they are"
fi
ls -l "$pics"
