#!/usr/bin/env bash
# Regenerates the bundled sample from the project's own generator (tests check that it still matches).
set -euo pipefail
cd "$(dirname "$0")/.."
build/focustool --samplescene -o samples/scene.exr
