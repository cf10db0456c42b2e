#!/usr/bin/env bash
# The include graph between stabnet's top-level source folders.
#   scripts/include-graph.sh [ROOT]          prints "folder -> folder (N includes)" edges,
#                                            then any cycle; exit 1 if there is one
#   scripts/include-graph.sh --dot [ROOT]    the same graph for Graphviz
# A folder that includes a folder that includes it back (directly or through
# others) is a cycle: the layers are then one layer in disguise.
set -euo pipefail
dot=0
if [ "${1:-}" = "--dot" ]; then dot=1; shift; fi
root="${1:-$(cd "$(dirname "$0")/.." && pwd)}"
cd "$root"
folders=(common control plant analysis stabilizers config idl services orchestrator app bench fuzz tests)

edges=$(for f in "${folders[@]}"; do
  [ -d "$f" ] || continue
  grep -rhoE '^#include "[a-z_]+/' "$f" --include='*.h' --include='*.cpp' --include='*.c' 2>/dev/null |
    sed -E 's/^#include "([a-z_]+)\//\1/' | while read -r to; do
      [ "$to" != "$f" ] && [ -d "$to" ] && echo "$f $to"
    done
done | sort | uniq -c | awk '{print $2, $3, $1}')

if [ $dot -eq 1 ]; then
  echo "digraph stabnet_includes {"
  echo "$edges" | awk 'NF==3 {printf "  \"%s\" -> \"%s\" [label=%s];\n", $1, $2, $3}'
  echo "}"
  exit 0
fi
echo "$edges" | awk 'NF==3 {printf "%-13s -> %-13s (%s includes)\n", $1, $2, $3}'

# Cycle search: depth-first from every folder over the edges (tests and
# bench may include anything; nothing may include them, so they cannot be on
# a cycle, but they are searched like the rest).
cycle=$(echo "$edges" | awk '
  NF==3 { adj[$1] = adj[$1] " " $2; nodes[$1]; nodes[$2] }
  function dfs(n, path,   i, k, parts) {
    if (n in onpath) { print path " -> " n; found = 1; return }
    if (n in done) return
    onpath[n] = 1
    k = split(adj[n], parts, " ")
    for (i = 1; i <= k && !found; i++) dfs(parts[i], path == "" ? n : path " -> " n)
    delete onpath[n]; done[n] = 1
  }
  END { for (n in nodes) if (!found) dfs(n, "") }')
if [ -n "$cycle" ]; then
  echo "include cycle: $cycle" >&2
  exit 1
fi
echo "no include cycle between folders"
