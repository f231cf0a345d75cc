#!/usr/bin/env bash
# Set up, build twice (plain, and AddressSanitizer + UndefinedBehaviorSanitizer), run every test in
# both. Vulkan runs on lavapipe with the validation layers on (tests/CMakeLists.txt sets the env).
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup.sh build
bash .ci/format_check.sh   # one C layout (.clang-format; docs/style.md rule 11)
ctest --test-dir build --output-on-failure -j 2 --timeout 900
# The installed library as a user gets it: install to a temporary prefix, build examples/ out of
# tree against it with find_package(foldspace), render a level with it.
fs_prefix=$(mktemp -d)
cmake --install build --prefix "$fs_prefix/prefix"
cmake -S examples -B "$fs_prefix/examples" -G Ninja -DCMAKE_PREFIX_PATH="$fs_prefix/prefix"
cmake --build "$fs_prefix/examples"
VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json \
  "$fs_prefix/examples/render_level" content/levels/red_blue.json "$fs_prefix/red_blue.png" 320 180
"$fs_prefix/examples/walk_rooms" content/levels/red_blue.json f3
rm -rf "$fs_prefix"
bash .ci/setup.sh build-asan -DFS_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug
ctest --test-dir build-asan --output-on-failure -j 2 --timeout 1800
bash tests/fuzz/ci_smoke.sh   # libFuzzer harnesses, 30 s each, in build-fuzz/ (docs/hardening.md)
echo "all tests passed (plain and sanitized) and the fuzz smoke runs found nothing"
