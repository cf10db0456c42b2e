#!/usr/bin/env bash
# A scenario file too large for RunControl.scenario_yaml (262,144 bytes):
# over DDS the controller refuses to send it, naming the file, its size and
# the bound, before any service is asked; --mode direct (no DDS) runs it.
set -euo pipefail
STABNET=$1
SCENARIO=$2
source "$(dirname "$0")/../processes.sh"  # WORK, pids, the exit trap
big="$WORK/too_large.yaml"
python3 - "$SCENARIO" "$big" <<'PY'
import sys
text = open(sys.argv[1]).read()
open(sys.argv[2], "w").write(text + "\n#" + "x" * (262144 - len(text) + 100) + "\n")
PY
size=$(stat -c %s "$big")
if timeout 60 "$STABNET" run "$big" --mode embedded --domain 65 --partition "too-large-$$" --out "$WORK/embedded" > "$WORK/embedded.log" 2>&1; then
  echo "a $size-byte scenario was run over DDS"; exit 1
fi
grep -q "too_large.yaml: $size bytes, more than run_control.scenario_yaml's bound of 262144" "$WORK/embedded.log" \
  || { cat "$WORK/embedded.log"; exit 1; }
timeout 60 "$STABNET" run "$big" --mode direct --out "$WORK/direct" > /dev/null
echo "a $size-byte scenario: refused over DDS ($(grep -o 'more than[^:]*' "$WORK/embedded.log" | head -1)), run directly"
