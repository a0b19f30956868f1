#!/usr/bin/env bash
# Stops the localhost Slurm test cluster started by start-localhost.sh:
# slurmd, slurmctld, then munged. Idempotent (no-op if nothing runs).
# Job/node state under /var/spool/slurm* is kept; the next start reuses it.
set -euo pipefail

stop() {  # SIGTERM, wait up to 10 s for a clean exit, then SIGKILL
  local name=$1
  pgrep -x "$name" >/dev/null || return 0
  pkill -TERM -x "$name" || true
  for _ in $(seq 40); do pgrep -x "$name" >/dev/null || return 0; sleep 0.25; done
  echo "stop-localhost: $name ignored SIGTERM, killing it" >&2
  pkill -KILL -x "$name" || true
}

# slurmd first so that it does not spin retrying a vanished controller;
# munged last because both Slurm daemons authenticate through it.
stop slurmd
stop slurmstepd   # per-job helpers outlive slurmd; end any orphaned job
stop slurmctld
stop munged
echo "stop-localhost: stopped"
