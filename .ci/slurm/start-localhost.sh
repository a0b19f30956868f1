#!/usr/bin/env bash
# Brings up a throw-away single-node Slurm cluster on localhost for CI tests
# (Debian bookworm container, run as root, no systemd, no cgroup delegation).
# Idempotent: installs what is missing, (re)writes the config, starts only the
# daemons that are not running (restarts Slurm if its config changed), then
# waits until the node is idle. Exit 0 = the cluster accepts jobs.
# Stop it with stop-localhost.sh.
set -euo pipefail

host=$(hostname -s)
conf=/etc/slurm/slurm.conf
logdir=/var/log/slurm
t0=$SECONDS

fail() {  # print why, plus the tail of every log, and give up
  echo "start-localhost: $*" >&2
  for f in "$logdir"/slurmctld.log "$logdir"/slurmd.log /var/log/munge/munged.log; do
    [[ -f $f ]] && { echo "--- tail $f" >&2; tail -n 15 "$f" >&2; }
  done
  exit 1
}

# --- 1. packages (Debian's own Slurm 22.05 + MUNGE) ---------------------------
pkgs=(slurmctld slurmd munge slurm-client)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "start-localhost: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  # Postinst scripts try to start services through invoke-rc.d; without
  # systemd/sysvinit that fails or is blocked by policy-rc.d (exit 101).
  # Either way is harmless: we start the daemons ourselves below.
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  echo "start-localhost: apt install took $((SECONDS - t0)) s"
fi
t1=$SECONDS

# --- 2. MUNGE (Slurm's authentication) ----------------------------------------
# No systemd-tmpfiles here, so the runtime dirs may be missing: create them.
install -d -o munge -g munge -m 0700 /etc/munge /var/lib/munge /var/log/munge
install -d -o munge -g munge -m 0755 /run/munge
if [[ ! -s /etc/munge/munge.key ]]; then   # the munge postinst usually made one
  mungekey --create --keyfile=/etc/munge/munge.key
fi
chown munge:munge /etc/munge/munge.key
chmod 0400 /etc/munge/munge.key
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  # --force: never let a socket/lock left by a crashed munged block the start.
  runuser -u munge -- /usr/sbin/munged --force
  for _ in $(seq 20); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.25; done
  munge -n | unmunge >/dev/null || fail "munged does not answer (munge -n | unmunge)"
fi

# --- 3. slurm.conf --------------------------------------------------------------
cpus=$(nproc)
mem_total=$(free -m | awk '/^Mem:/ {print $2}')
# slurmd drains a node whose RealMemory exceeds what it detects, and free -m
# can be a few MiB off what slurmd sees: keep a margin (5 %, at least 256 MiB).
margin=$(( mem_total / 20 > 256 ? mem_total / 20 : 256 ))
realmem=$(( mem_total - margin ))
# A job without --mem would otherwise be given the whole node (CR_*_Memory),
# serialising array tasks: default to an even share per CPU instead.
defmem=$(( realmem / cpus ))

install -d -m 0755 /etc/slurm "$logdir" /var/spool/slurmctld /var/spool/slurmd
new=$(cat <<EOF
# Written by .ci/slurm/start-localhost.sh: single-node test cluster.
ClusterName=localci
# Controller and the only compute node are this machine, reached over loopback
# (host(addr) spares us relying on the container's hostname resolution).
SlurmctldHost=${host}(127.0.0.1)
# Root runs everything: no slurm user/permission setup for a throw-away cluster.
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=${logdir}/slurmctld.log
SlurmdLogFile=${logdir}/slurmd.log
# A node that comes back after a restart (or was DOWN) returns to service.
ReturnToService=2
# Schedule cores and memory, so --cpus-per-task/--mem are honoured when packing.
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=${defmem}
# No cgroups: track job processes via /proc and bind nothing. With these
# two no cgroup plugin is loaded, so cgroup.conf is not needed.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
# No slurmdbd: accounting, job-completion logging and sampling all off.
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
# sbatch --wait polls every 2, 8, 32, 32... s, but stops growing the interval
# once it reaches MinJobAge/2: 16 caps it at 8 s (the default 300 lets a short
# job's sbatch --wait idle up to 32 s). Finished jobs stay visible to
# scontrol/squeue -j for >= 16 s, then squeue -j says "Invalid job id" (rc 1).
MinJobAge=16
# No mail in a container (silences "Configured MailProg is invalid").
MailProg=/bin/true
NodeName=${host} NodeAddr=127.0.0.1 CPUs=${cpus} RealMemory=${realmem} State=UNKNOWN
PartitionName=debug Nodes=${host} Default=YES MaxTime=INFINITE State=UP
EOF
)
changed=0
if [[ ! -f $conf ]] || [[ "$(cat "$conf")" != "$new" ]]; then
  printf '%s\n' "$new" > "$conf"
  changed=1
fi

# --- 4. daemons ---------------------------------------------------------------
running() { pgrep -x "$1" >/dev/null; }
if ((changed)) && { running slurmctld || running slurmd; }; then
  echo "start-localhost: slurm.conf changed, restarting Slurm daemons"
  pkill -x slurmd || true
  pkill -x slurmctld || true
  for _ in $(seq 40); do running slurmd || running slurmctld || break; sleep 0.25; done
fi
# Both daemonise by default and log to the files named in slurm.conf.
running slurmctld || slurmctld || fail "slurmctld failed to start"
running slurmd || slurmd || fail "slurmd failed to start"

# --- 5. wait until the node takes jobs ----------------------------------------
state=""
for _ in $(seq 60); do
  state=$(sinfo -h -n "$host" -o %T 2>/dev/null | head -n1 || true)
  case $state in
    idle|mixed|allocated|completing) break ;;
    down*|drain*|fail*) scontrol update nodename="$host" state=resume 2>/dev/null || true ;;
  esac
  running slurmctld || fail "slurmctld died"
  running slurmd || fail "slurmd died"
  sleep 1
done
case $state in
  idle|mixed|allocated|completing) ;;
  *) scontrol show node "$host" >&2 || true
     fail "node $host is '${state:-unknown}' after 60 s" ;;
esac
echo "start-localhost: node $host $state (CPUs=$cpus RealMemory=${realmem}M);" \
     "daemons up in $((SECONDS - t1)) s"
