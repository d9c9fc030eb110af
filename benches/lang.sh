#!/usr/bin/env bash
# Language speed against the peers, in one run: see benches/lang.py.
set -euo pipefail
exec python3 "$(dirname "$0")/lang.py" "$@"
