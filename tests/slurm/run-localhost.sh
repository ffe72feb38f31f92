#!/bin/sh
# The opt-in Slurm test of the cluster executor (tests/test_cluster.py, test_a_case_through_
# a_real_slurm) against a slurmctld and a slurmd started here on localhost, as root, from
# Debian's slurm-wlm package (apt-get install slurm-wlm; munge comes with it). Run it from
# the repository root: sh tests/slurm/run-localhost.sh [PYTHON]. It writes its own
# slurm.conf into a temporary folder, starts munged, slurmctld and slurmd, runs the test
# and stops the three daemons again.
set -eu
python=${1:-python}
here=$(mktemp -d)
host=$(hostname -s)
cpus=$(nproc)
cat > "$here/slurm.conf" <<CONF
ClusterName=granheat-test
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
KillWait=5
OverTimeLimit=0
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmctldPidFile=$here/slurmctld.pid
SlurmdPidFile=$here/slurmd.pid
SlurmdSpoolDir=$here/slurmd
StateSaveLocation=$here/state
SlurmctldLogFile=$here/slurmctld.log
SlurmdLogFile=$here/slurmd.log
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
mkdir -p "$here/slurmd" "$here/state" /run/munge
export SLURM_CONF="$here/slurm.conf"
munged --force
slurmctld
slurmd
stop() {
    for pidfile in "$here/slurmd.pid" "$here/slurmctld.pid" /run/munge/munged.pid; do
        [ -f "$pidfile" ] && kill "$(cat "$pidfile")" 2>/dev/null || true
    done
}
trap stop EXIT
i=0
until sinfo -h -o %T 2>/dev/null | grep -q idle; do
    i=$((i + 1)); [ $i -le 60 ] || { echo "slurm did not come up; see $here/*.log"; exit 1; }
    sleep 1
done
GRANHEAT_SLURM_TEST=1 PYTHONPATH="$PWD/src${PYTHONPATH:+:$PYTHONPATH}" \
    "$python" -m pytest -q tests/test_cluster.py -k real_slurm -rs
