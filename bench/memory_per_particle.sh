#!/usr/bin/env bash
# Peak resident memory of short runs of shipped cases at two spacings each, for the bytes per
# particle of app/footprint.hpp (docs/reliability.md, "Limits"). One thread, output in a
# scratch folder. Prints: case, particles, peak RSS [kB], steps, exit code. (The dam break at
# dx 1 mm, also measured for docs/reliability.md, stops in step 9 at the PPE's max_iterations.)
#
# Usage: bench/memory_per_particle.sh [POROSPH_BINARY]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/bin/porosph}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sed "s/^  dx: .*/  dx: 0.002/" cases/dambreak.yaml > "$tmp/dambreak_dx002.yaml"
sed "s/^  dx: 0.1$/  dx: 0.05/" cases/flume60_b12_n050.yaml > "$tmp/flume60_b12_n050_dx005.yaml"
while read -r case t; do
  out="$tmp/out_$(basename "$case" .yaml)"
  n=$("$bin" check "$case" 2>/dev/null | awk '/fluid particles:/{f=$3} /wall particles:/{w=$3} END{print f+w}')
  rc=0
  /usr/bin/time -o "$tmp/time.txt" -v "$bin" run "$case" --out "$out" --end-time "$t" --quiet \
    --threads 1 > /dev/null 2>&1 || rc=$?
  rss=$(awk '/Maximum resident/{print $6}' "$tmp/time.txt")
  steps=$(grep -o '"steps": [0-9]*' "$out/summary.json" | head -1 | awk '{print $2}')
  echo "$(basename "$case") $n $rss $steps exit $rc"
done <<LIST
cases/dambreak.yaml 0.02
cases/dambreak_fine.yaml 0.02
$tmp/dambreak_dx002.yaml 0.02
cases/porous_dambreak_liu1999.yaml 0.02
cases/porous_dambreak_liu1999_fine.yaml 0.01
cases/flume60_b12_n050.yaml 0.2
$tmp/flume60_b12_n050_dx005.yaml 0.1
cases/flume60_b12_n025.yaml 0.2
cases/standing_wave.yaml 0.04
LIST
