#!/usr/bin/env bash
# A real single-node Slurm cluster for the farm test: installs Debian's slurm-wlm and munge when missing,
# writes a slurm.conf for this machine, starts munged, slurmctld and slurmd, submits the documented array
# job (docs/farm/slurm-render.sbatch, `sbatch --array=0-3 --wait`) rendering scenes/reference.dope, checks
# that the union of the shards is byte-identical to a local `render`, prints both wall times, and stops
# the daemons it started. Run as root: scripts/slurm_test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
bin=${INBETWEEN:-$repo/target/release/inbetween}
[ -x "$bin" ] || cargo build --release --locked
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  echo "slurm_test: installing slurm-wlm and munge"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi

work=$(mktemp -d /tmp/inbetween-slurm.XXXXXX)
chmod 755 "$work"
started=()
cleanup() {
  set +e
  if [ -n "${SLURM_CONF:-}" ]; then scontrol shutdown >/dev/null 2>&1; fi
  sleep 1
  for pidfile in "${started[@]}"; do
    [ -f "$pidfile" ] && kill "$(cat "$pidfile")" 2>/dev/null
  done
  sleep 1
  for pidfile in "${started[@]}"; do
    [ -f "$pidfile" ] && kill -9 "$(cat "$pidfile")" 2>/dev/null
  done
  rm -rf "$work"
}
trap cleanup EXIT

# munge: this script's own daemon, key and socket, so nothing of the machine's is touched.
mkdir -p "$work/munge"
chown munge: "$work" "$work/munge" 2>/dev/null || true
chmod 700 "$work/munge"
dd if=/dev/urandom bs=1 count=1024 of="$work/munge/munge.key" status=none
chown munge: "$work/munge/munge.key" 2>/dev/null || true
chmod 400 "$work/munge/munge.key"
socket="$work/munge/munge.socket"
munged --force --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" --seed-file="$work/munge/seed"
started+=("$work/munge/munged.pid")

host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ {print int($2 / 1024) - 1024}' /proc/meminfo)
mkdir -p "$work/state" "$work/spool" "$work/log" "$work/out"
export SLURM_CONF="$work/slurm.conf"
cat >"$SLURM_CONF" <<CONF
ClusterName=inbetween
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
SchedulerParameters=sched_interval=1
MpiDefault=none
ReturnToService=2
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=farm Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld -f "$SLURM_CONF"
started+=("$work/slurmctld.pid")
slurmd -f "$SLURM_CONF"
started+=("$work/slurmd.pid")
for _ in $(seq 60); do
  state=$(sinfo -h -o %T 2>/dev/null | head -1)
  [ "$state" = idle ] && break
  sleep 1
done
if [ "${state:-}" != idle ]; then
  echo "slurm_test: the node did not come up (state: ${state:-none})" >&2
  tail -20 "$work/log/slurmctld.log" "$work/log/slurmd.log" >&2
  exit 1
fi

scene=$repo/scenes/reference.dope
start=$(date +%s%N)
sbatch --wait --quiet --chdir="$work" --output="$work/log/shard-%a.log" \
  --export="ALL,INBETWEEN=$bin,SCENE=$scene,OUT=$work/out/shards/f_####.png" \
  "$repo/docs/farm/slurm-render.sbatch"
farm=$(( ($(date +%s%N) - start) / 1000000 ))

start=$(date +%s%N)
"$bin" render "$scene" -o "$work/out/local/f_####.png" -q
local=$(( ($(date +%s%N) - start) / 1000000 ))

shards=$(ls "$work/out/shards" | grep -c '^f_' || true)
if [ "$shards" != 240 ]; then
  echo "slurm_test: the array job wrote $shards frames, not 240" >&2
  cat "$work"/log/shard-*.log >&2
  exit 1
fi
if ! diff <(cd "$work/out/local" && sha256sum f_*.png) <(cd "$work/out/shards" && sha256sum f_*.png) >/dev/null; then
  echo "slurm_test: the shards differ from a local render" >&2
  exit 1
fi
logged=$(cat "$work"/log/shard-*.log | grep -c '"event":"frame"' || true)
echo "slurm_test: 4 array tasks wrote 240 frames (${logged} JSON frame lines), byte-identical to a local render"
inside=$(cat "$work"/log/shard-*.log | awk -F'"seconds":' '/"event":"done"/ { split($2, a, ","); s += a[1] } END { printf "%.2f", s }')
echo "slurm_test: wall time: array job ${farm} ms (submit to last task done; ${inside} s of it rendering in the 4 tasks), local render ${local} ms"
