#!/usr/bin/env bash
# Set up, build, and render the default demo level headless; prints the image path.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup.sh build
mkdir -p out
LEVEL=${1:-content/levels/house3_4d.json}
./build/foldspace render "$LEVEL" --size 960x540 -o out/demo.png
echo "rendered: $(pwd)/out/demo.png"
