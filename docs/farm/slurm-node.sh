#!/usr/bin/env bash
# slurm-node.sh — bring up a single-node Slurm "cluster" on this machine from
# Debian 12's packages (slurm-wlm 22.05 + munge), so the render-farm recipe can
# be tried as written on one machine. On a real cluster, skip this script: the
# admins' slurmctld/slurmd/munge and slurm.conf are already there.
#
# Idempotent: installs only what is missing, writes /etc/slurm/slurm.conf only
# if it is absent or was written by this script, starts only daemons that are
# not running. Runs as root. Works without systemd (daemons are started
# directly; Debian's policy-rc.d in containers/VMs blocks the packages' own
# start anyway).
set -euo pipefail

CONF=/etc/slurm/slurm.conf
MARK='# written by whitted docs/farm/slurm-node.sh'
LOGDIR=/var/log/slurm

die() {   # print the message and the tail of every daemon log, then fail
  echo "slurm-node: $*" >&2
  for f in /var/log/munge/munged.log "$LOGDIR"/slurmctld.log "$LOGDIR"/slurmd.log; do
    # Leave out the harmless PMIx lines (libpmix is only a Recommends) that each start logs.
    [ -f "$f" ] && { echo "--- tail $f" >&2; grep -v -e pmix -e 'MPI: Cannot' "$f" | tail -n 15 >&2; }
  done
  exit 1
}

[ "$(id -u)" = 0 ] || die "must run as root"

# 1. Packages. slurm-wlm pulls slurmctld, slurmd, slurm-client and munge.
pkgs=(slurm-wlm slurmctld slurmd slurm-client munge)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "slurm-node: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y --no-install-recommends "${missing[@]}" >/tmp/slurm-node-apt.log 2>&1 ||
    { apt-get update >>/tmp/slurm-node-apt.log 2>&1 &&
      apt-get install -y --no-install-recommends "${missing[@]}" >>/tmp/slurm-node-apt.log 2>&1; } ||
    { tail -n 20 /tmp/slurm-node-apt.log >&2; die "apt-get install failed"; }
fi

# 2. Munge: key (Debian's postinst usually makes one; a purge removes it) and daemon.
if [ ! -s /etc/munge/munge.key ]; then
  install -d -o munge -g munge -m 0700 /etc/munge
  runuser -u munge -- mungekey --create --keyfile=/etc/munge/munge.key
  chmod 0400 /etc/munge/munge.key
fi
if ! munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; then
  # What munge.service would do: a /run/munge owned by munge, daemon as munge.
  install -d -o munge -g munge -m 0755 /run/munge
  install -d -o munge -g munge -m 0711 /var/lib/munge
  install -d -o munge -g munge -m 0700 /var/log/munge
  runuser -u munge -- /usr/sbin/munged || die "munged failed to start"
  for _ in $(seq 20); do
    munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1 && break
    sleep 0.5
  done
  munge -n </dev/null | unmunge >/dev/null 2>&1 || die "munge does not answer"
fi

# 3. slurm.conf for one node. Addresses are pinned to 127.0.0.1 so nothing
# depends on how `hostname -s` resolves; the name must equal `hostname -s`
# because slurmd and slurmctld find their own entries by it.
NODE=$(hostname -s)
CPUS=$(nproc)
MEM=$(( $(awk '/^MemTotal:/ {print $2}' /proc/meminfo) / 1024 - 1024 ))  # MiB, 1 GiB left for the OS
new=$(cat <<EOF
$MARK
# Single-node cluster for trying the render-farm recipe; see that script.
ClusterName=whitted
SlurmctldHost=$NODE(127.0.0.1)
SlurmUser=slurm
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
# slurmctld runs as slurm, so its pid file lives in a slurm-owned dir: in /run it
# could not remove it, and a stale /run/slurmctld.pid makes Debian's prerm (scancel) fail.
SlurmctldPidFile=/run/slurm/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=$LOGDIR/slurmctld.log
SlurmdLogFile=$LOGDIR/slurmd.log
# No cgroups: linuxproc tracks a job's processes by parent pid, task/none binds nothing.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
# No accounting daemon (slurmdbd): nothing is recorded after a job ends.
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
# No mail on this machine; silences slurmctld's "MailProg is invalid".
MailProg=/bin/true
# Cores are the consumable resource (memory is not), so each 1-CPU array task
# takes one core and $CPUS of them run side by side.
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
# A node that went down (e.g. slurmd restarted) comes back by itself.
ReturnToService=2
# Many short tasks. An epilog that does nothing starts the next array task at once.
# Without one, slurmd answers the end of a job with "already complete", and slurmctld
# only queues a scheduling pass for its background loop, which runs at most once per
# batch_sched_delay (3 s): a freed CPU sat idle 2.5 s (median) between one task's end
# and the next one's start. With an epilog, slurmd sends an epilog-complete message, on
# which slurmctld schedules at once: 0.06 s. 48 tasks of 'sleep 0.5' on 2 CPUs then end
# at 13 s instead of 63-70 s, and slurm.sh's 48 render tasks at 30-31 s (median of 6)
# instead of 69 s; GNU parallel -j2 took 26-32 s for them in the same hour.
# (batch_sched_delay=0 without the epilog: 0.5 s gaps, the loop's 1 s tick; with it:
# no further gain, so it is left at its default.)
Epilog=/bin/true
# MinJobAge stays 300 s although it slows sbatch --wait: that polls after 2 s, 8 s more,
# then every 32 s (at 2, 10, 42, 74 s ...), lengthening the poll only while it is under
# MinJobAge / 2, so the arrays above return at 42 s (74 s without the epilog). At
# MinJobAge=4 it polls every 2 s (48 x 'sleep 0.5': 14 s), but a task's record is
# purged 4-14 s after it ends, and sbatch takes the exit codes, in effect, from the
# records left at its last poll (each poll stops at the first task still running): an
# array whose task 2 exited 3 at once then made sbatch --wait return 0.
# Only CPUs is given (no sockets/cores/threads), so each CPU counts as a core
# even on a hyperthreaded machine and a 1-CPU task never takes two.
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=farm Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
)
changed=0
if [ -f "$CONF" ] && ! grep -qxF "$MARK" "$CONF"; then
  echo "slurm-node: $CONF exists and was not written by this script; using it as is"
elif [ ! -f "$CONF" ] || [ "$(cat "$CONF")" != "$new" ]; then
  install -d /etc/slurm
  printf '%s\n' "$new" >"$CONF"
  changed=1
fi

install -d -o slurm -g slurm -m 0755 /var/spool/slurmctld "$LOGDIR" /run/slurm
install -d -m 0755 /var/spool/slurmd

# 4. Daemons. A config we just changed under running daemons: restart them.
running() { pgrep -x slurmctld >/dev/null || pgrep -x slurmd >/dev/null; }
if [ $changed = 1 ] && running; then
  scontrol shutdown >/dev/null 2>&1 || true
  for _ in $(seq 30); do running || break; sleep 0.5; done
fi
# Without -D both daemonize; slurmctld drops to SlurmUser itself, slurmd stays root.
pgrep -x slurmctld >/dev/null || slurmctld || die "slurmctld failed to start"
pgrep -x slurmd >/dev/null || slurmd || die "slurmd failed to start"

# 5. Wait until the node is schedulable.
state=
for _ in $(seq 60); do
  # Until slurmctld answers, sinfo fails: under pipefail that must not end the script.
  state=$(sinfo -h -n "$NODE" -o '%T' 2>/dev/null | head -n1) || state=
  case $state in idle|mixed|allocated|completing) break ;; esac
  sleep 1
done
case $state in
  idle|mixed|allocated|completing) ;;
  *) sinfo -N -l >&2 || true; die "node $NODE not up after 60 s (state '${state:-none}')" ;;
esac
echo "slurm-node: node $NODE up in partition farm with $(sinfo -h -n "$NODE" -o '%c') CPUs ($state)"
