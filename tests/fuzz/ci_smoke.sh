#!/usr/bin/env bash
# ci_smoke.sh - the CI fuzz step: every harness for a short fixed time (30 s); fails on any finding.
exec bash "$(dirname "$0")/run_fuzz.sh" "${FS_FUZZ_SECONDS:-30}"
