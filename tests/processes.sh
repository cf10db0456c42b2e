# Sourced by the multi-process test scripts: a work folder, the processes the
# script starts (it appends their pids to `pids`), and one exit trap that
# kills whatever is still running, shows the tail of every log and run
# summary in the work folder when the script failed, and removes the folder.
WORK=$(mktemp -d)
pids=()
cleanup() {
  rc=$?
  if [ $rc -ne 0 ]; then
    for f in "$WORK"/*.log "$WORK"/*/*_summary.json; do [ -f "$f" ] && { echo "== $f"; tail -40 "$f"; }; done
  fi
  for p in "${pids[@]:-}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$WORK"
}
trap cleanup EXIT
