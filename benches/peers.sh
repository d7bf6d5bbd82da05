#!/usr/bin/env bash
# edem-pipe and LAMMPS side by side in one go, on the kernel issue's cases P (5 x 300 bonded
# discs, 20,000 steps) and S (250 x 400, 2,000 steps): the median of three runs each, and the
# ratios of edem-pipe's loop time to LAMMPS's (one rank, one thread), with the machine's load.
#
#   bash benches/peers.sh            (LAMMPS from ../shared/peers/lammps/, or $LAMMPS_PEER)
set -euo pipefail
cd "$(dirname "$0")/.."
peer="${LAMMPS_PEER:-../shared/peers/lammps/run.sh}"
if [ ! -f "$peer" ]; then
  echo "no LAMMPS peer at $peer: set LAMMPS_PEER to its run.sh" >&2
  exit 2
fi
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
out=$(cargo bench --quiet --bench scaling -- --cases 2>/dev/null)
edem=$(grep '^edem ' <<<"$out")
isa=$(awk '/^isa / {print $2}' <<<"$out")
trips=$(awk '/^round_trip / {printf "%s%s ns", sep, $2; sep = " before, "} END {print " after"}' <<<"$out")
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
declare -A lammps
for case in P S; do
  lammps[$case]=$(bash "$peer" "$case" 3 | awk '/loop/ {print $7}' | median)
done
load_after=$(cut -d' ' -f1-3 /proc/loadavg)
elements() { if [ "$1" = P ]; then echo 1500; else echo 100000; fi; }
steps() { if [ "$1" = P ]; then echo 20000; else echo 2000; fi; }
echo "| case | threads | energy ledger | edem-pipe s | edem-pipe ns/element-step | LAMMPS s (1 rank) | LAMMPS ns/element-step | ratio | peak memory MB |"
echo "|---|---|---|---|---|---|---|---|---|"
while read -r _ case threads ledger seconds ns peak; do
  l=${lammps[$case]}
  awk -v c="$case" -v t="$threads" -v g="$ledger" -v s="$seconds" -v n="$ns" -v l="$l" \
      -v e="$(elements "$case")" -v k="$(steps "$case")" -v p="$peak" 'BEGIN {
    printf "| %s | %s | %s | %.3f | %.1f | %.3f | %.1f | %.2f | %.0f |\n",
      c, t, g, s, n, l, l / (e * k) * 1e9, s / l, p / 1e6 }'
done <<<"$edem"
echo
echo "nproc $(nproc); load before $load_before, after $load_after; edem-pipe's passes compiled for $isa"
echo "a cache line's round trip between two threads: $trips (what it decides: round_trip_ns in benches/scaling.rs)"
