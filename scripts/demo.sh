#!/usr/bin/env bash
# Install what is missing, then run the main job: Jimmy and Jenny on simulated hardware,
# Jimmy learning from Jenny. Extra arguments go to `playmates demo` (see --help).
set -euo pipefail
top="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$top/scripts/bootstrap.sh"
cd "$top"
exec .venv/bin/playmates demo "$@"
