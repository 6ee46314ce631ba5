#!/usr/bin/env bash
# slurm-smoke.sh — prove that `sbatch --array=1-4 --wait` works on the node that
# slurm-node.sh brought up. Each task writes $SLURM_ARRAY_TASK_ID,
# $SLURM_ARRAY_TASK_COUNT and its start/end times into a file in a temporary
# folder; the script checks all 4 files and reports how many ran side by side.
# (On a real cluster the folder must be on a filesystem that all nodes share:
# set TMPDIR to one.)
set -euo pipefail

dir=$(mktemp -d "${TMPDIR:-/tmp}/slurm-smoke.XXXXXX")
cat >"$dir/task.sh" <<'EOF'
#!/bin/bash
t0=$EPOCHREALTIME
sleep 2
echo "$SLURM_ARRAY_TASK_ID $SLURM_ARRAY_TASK_COUNT $t0 $EPOCHREALTIME" >"task-$SLURM_ARRAY_TASK_ID"
EOF

start=$EPOCHREALTIME
# --wait: sbatch returns when every task has ended, with the highest exit code
#   of any task. It polls slurmctld 2 s after submitting, 8 s later, then every
#   32 s (while the finished tasks' records are younger than MinJobAge / 2), so it
#   returns up to 32 s after the last task (slurm-node.sh says why MinJobAge stays).
# --cpus-per-task=1: one core per task, so on N cores N tasks run side by side.
# --chdir: the tasks' working directory, and where the relative --output
#   slurm-%A_%a.out lands (default for both: the directory sbatch ran in).
#   The tasks get sbatch's environment (--export=ALL is the default).
rc=0
timeout 300 sbatch --array=1-4 --cpus-per-task=1 --chdir="$dir" \
  --job-name=whitted-smoke --output='slurm-%A_%a.out' --wait "$dir/task.sh" || rc=$?
[ $rc = 0 ] || { echo "smoke: sbatch --wait exited $rc (see $dir)" >&2; exit 1; }
elapsed=$(awk "BEGIN {print $EPOCHREALTIME - $start}")

for i in 1 2 3 4; do
  read -r id count _ _ <"$dir/task-$i" || { echo "smoke: task $i wrote nothing (see $dir)" >&2; exit 1; }
  [ "$id/$count" = "$i/4" ] || { echo "smoke: task $i wrote '$id/$count', want $i/4" >&2; exit 1; }
done
# Most tasks running at one moment: a start counts +1, an end -1.
overlap=$(awk '{print $3, 1; print $4, -1}' "$dir"/task-? | sort -n |
  awk '{n += $2; if (n > m) m = n} END {print m}')
[ "$overlap" -ge 2 ] || echo "smoke: warning: tasks ran one at a time (1 CPU, or node busy?)" >&2
printf 'smoke: 4/4 array tasks ok (ID/COUNT checked), up to %d side by side, %.1f s\n' "$overlap" "$elapsed"
rm -rf "$dir"
