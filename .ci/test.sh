#!/usr/bin/env bash
# Set up, build twice (plain, and AddressSanitizer + UndefinedBehaviorSanitizer), run every test in
# both. Vulkan runs on lavapipe with the validation layers on (tests/CMakeLists.txt sets the env).
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/setup.sh build
ctest --test-dir build --output-on-failure -j 2 --timeout 900
bash .ci/setup.sh build-asan -DFS_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug
ctest --test-dir build-asan --output-on-failure -j 2 --timeout 1800
bash tests/fuzz/ci_smoke.sh   # libFuzzer harnesses, 30 s each, in build-fuzz/ (docs/hardening.md)
echo "all tests passed (plain and sanitized) and the fuzz smoke runs found nothing"
