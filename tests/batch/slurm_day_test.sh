#!/usr/bin/env bash
# A simulated day through Slurm and GNU parallel: starts munge and a
# single-node Slurm (slurmctld + slurmd on 127.0.0.1, ports of its own, state
# in a temporary folder) for the test and stops them after it, simulates a day
# of visible disks (24 images 40 min apart, lit to 92 % unlit, the noon image
# failing: the Sun behind the satellite lights the whole limb at grazing
# incidence), runs it three ways and checks they agree:
#   one process (limbus batch), a 3-task Slurm array + merge job
#   (resources/batch/submit-slurm), 3 GNU parallel processes (run-parallel).
# The merged summaries must equal the single run's byte for byte, and every
# image must be in exactly one shard.
#
#   tests/batch/slurm_day_test.sh LIMBUS SOURCE_DIR WORK_DIR
# Exit 77 (ctest: skipped) when Slurm, munge or GNU parallel are not installed.
set -euo pipefail

limbus=$(realpath "$1")
src=$(realpath "$2")
work=$3
for p in slurmctld slurmd sbatch squeue sinfo scontrol munged munge parallel python3; do
  if ! command -v "$p" >/dev/null 2>&1; then
    echo "SKIP: $p is not installed (scripts/setup-deps installs slurm-wlm, munge and parallel)"
    exit 77
  fi
done
rm -rf "$work"
mkdir -p "$work"
work=$(realpath "$work")
export LIMBUS=$limbus

# --- a single-node Slurm of the test's own --------------------------------------
run=$(mktemp -d /tmp/limbus-slurm.XXXXXX)  # short: the munge socket path has a length limit
chmod 755 "$run"
stop() {
  scontrol shutdown >/dev/null 2>&1 || true
  sleep 1
  for f in slurmd.pid slurmctld.pid; do [ -f "$run/$f" ] && kill "$(cat "$run/$f")" 2>/dev/null || true; done
  munged -s --socket="$run/munge.sock" >/dev/null 2>&1 || true
  [ -n "${KEEP_SLURM_LOGS:-}" ] || rm -rf "$run"
}
trap stop EXIT
mkdir -p "$run/state" "$run/spool"
head -c 1024 /dev/urandom >"$run/munge.key"
chmod 600 "$run/munge.key"
munged -f --socket="$run/munge.sock" --key-file="$run/munge.key" --log-file="$run/munged.log" \
  --pid-file="$run/munged.pid" --seed-file="$run/munged.seed"
read -r port_ctld port_d < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
user=$(id -un)
cat >"$run/slurm.conf" <<CONF
ClusterName=limbustest
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$run/munge.sock
CredType=cred/munge
SlurmctldPort=$port_ctld
SlurmdPort=$port_d
StateSaveLocation=$run/state
SlurmdSpoolDir=$run/spool
SlurmctldPidFile=$run/slurmctld.pid
SlurmdPidFile=$run/slurmd.pid
SlurmctldLogFile=$run/slurmctld.log
SlurmdLogFile=$run/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
MpiDefault=none
ReturnToService=2
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=limbus Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$run/slurm.conf
slurmctld -i
slurmd -N localhost
for _ in $(seq 60); do
  [ "$(sinfo -h -o %T 2>/dev/null)" = idle ] && break
  sleep 0.5
done
if [ "$(sinfo -h -o %T 2>/dev/null)" != idle ]; then
  echo "FAIL: the test's Slurm node did not come up; logs:"
  tail -n 20 "$run"/slurmctld.log "$run"/slurmd.log || true
  exit 1
fi
echo "slurm: node idle on ports $port_ctld/$port_d"

# --- the day ----------------------------------------------------------------------
"$limbus" simulate-day --scenario "$src/tests/data/scenarios/day_visible_464.json" --out "$work/day" \
  --images 24 --interval-min 40 --start 2024-03-20T06:00:00Z \
  --pitch-drift 2 --roll-drift -1.5 --yaw-drift 5 --epsilon-drift 2e-6 2>/dev/null

status=0
"$limbus" batch "$work/day" --out "$work/single" --threads 2 2>/dev/null || status=$?
[ "$status" = 3 ] || { echo "FAIL: single run exit $status, expected 3 (the noon image fails)"; exit 1; }

status=0
"$src/resources/batch/submit-slurm" --wait "$work/slurm" 3 "$work/day" || status=$?
[ "$status" = 3 ] || { echo "FAIL: the Slurm merge job exited $status, expected 3; logs:"; cat "$work"/slurm/logs/*; exit 1; }

status=0
"$src/resources/batch/run-parallel" "$work/parallel" 3 "$work/day" 2>/dev/null || status=$?
[ "$status" = 3 ] || { echo "FAIL: run-parallel exited $status, expected 3"; exit 1; }

# Hostile file names (issue 39, S1) reach limbus as file names through both
# scripts: no shell runs them, spaces do not split them, a leading '-' is no
# option, {} is not replaced.
evil=$work/evil
mkdir -p "$evil"
names=('x;touch PWNED;' '$(touch PWNED)' 'a b' '-n' 'c{}d')
for name in "${names[@]}"; do
  cp "$work/day/day-001.png" "$evil/$name.png"
  cp "$work/day/day-001.meta.json" "$evil/$name.meta.json"
done
evil_inputs=()
for name in "${names[@]}"; do evil_inputs+=("$evil/$name.png"); done
status=0
(cd "$evil" && "$src/resources/batch/run-parallel" "$work/evil-parallel" 2 "${evil_inputs[@]}" 2>/dev/null) || status=$?
[ "$status" = 0 ] || { echo "FAIL: run-parallel on hostile names exited $status, expected 0"; exit 1; }
status=0
(cd "$evil" && "$src/resources/batch/submit-slurm" --wait "$work/evil-slurm" 2 "${evil_inputs[@]}" >/dev/null) ||
  status=$?
[ "$status" = 0 ] || { echo "FAIL: submit-slurm on hostile names exited $status; logs:"; cat "$work"/evil-slurm/logs/*; exit 1; }
if find "$work" "$evil" /tmp -maxdepth 1 -name PWNED | grep -q .; then
  echo "FAIL: a file name was run as a command (PWNED exists)"
  exit 1
fi
for way in evil-parallel evil-slurm; do
  rows=$(($(wc -l <"$work/$way/merged/summary.csv") - 1))
  [ "$rows" = 5 ] || { echo "FAIL: $way: $rows rows for 5 images"; cat "$work/$way/merged/summary.csv"; exit 1; }
done
status=0
"$src/resources/batch/submit-slurm" --partition 2>/dev/null || status=$?
[ "$status" = 2 ] || { echo "FAIL: submit-slurm --partition without a name exited $status, expected 2"; exit 1; }
echo "PASS: hostile file names ran as images through run-parallel and submit-slurm, nothing else ran"

fail=0
for way in slurm parallel; do
  if ! cmp -s "$work/single/summary.csv" "$work/$way/merged/summary.csv"; then
    echo "FAIL: the $way summary differs from the single run's:"
    diff "$work/single/summary.csv" "$work/$way/merged/summary.csv" | head -20
    fail=1
  fi
  # Every image in exactly one shard.
  for i in $(seq -f "%03g" 1 24); do
    c=0
    for f in "$work/$way"/shard-*/day-"$i".png.{report.json,failed.txt}; do [ -e "$f" ] && c=$((c + 1)); done
    [ "$c" = 1 ] || { echo "FAIL: $way: day-$i is in $c shard outputs"; fail=1; }
  done
done
rows=$(($(wc -l <"$work/single/summary.csv") - 1))
[ "$rows" = 24 ] || { echo "FAIL: the summary has $rows rows, expected 24"; fail=1; }
grep -q "day-010.png,failed,.*grazing incidence" "$work/single/summary.csv" ||
  { echo "FAIL: the noon image's failure and its reason are not in the summary"; fail=1; }
[ $fail = 0 ] && echo "PASS: single, Slurm array (3 tasks) and GNU parallel (3) summaries agree: $rows images"
exit $fail
