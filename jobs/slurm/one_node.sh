#!/usr/bin/env bash
# The Slurm template on a one-node Slurm cluster of this machine: what a user's cluster runs,
# checked without one.
#
# Installs Slurm and MUNGE from Debian (slurm-wlm, munge), starts munged, slurmctld and slurmd
# with a configuration of this machine alone (results/slurm/slurm.conf: one node, its cores, PMIx
# for srun), submits jobs/slurm/build_database.sbatch with sbatch --wait, builds the same database
# with mpirun -np 2, and compares the two with h5diff (the reduced tables and the modes must be
# identical). The daemons are stopped at the end, also on failure. A multi-node run needs a real
# cluster; this checks the template, srun's MPI start-up and the collective write under Slurm.
#   bash jobs/slurm/one_node.sh [INPUT.toml [--set KEY=VALUE ...]]   (default: inputs/two_link_arm.toml)
source "$(dirname "${BASH_SOURCE[0]}")/../setup.sh"
gmp_setup
command -v slurmctld > /dev/null && command -v munged > /dev/null ||
  apt-get install -y slurm-wlm munge > /dev/null

input=$(realpath "${1:-$GMP_ROOT/inputs/two_link_arm.toml}")
shift || true
out=$GMP_ROOT/results/slurm
rm -rf "$out" && mkdir -p "$out"/{state,spool,log}
node=$(hostname -s)
cores=$GMP_CORES
export SLURM_CONF=$out/slurm.conf
cat > "$SLURM_CONF" << EOF
# A one-node cluster of $node for jobs/slurm/one_node.sh (written by it).
ClusterName=gmp-one-node
SlurmctldHost=$node
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=pmix
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
StateSaveLocation=$out/state
SlurmdSpoolDir=$out/spool
SlurmctldPidFile=$out/slurmctld.pid
SlurmdPidFile=$out/slurmd.pid
SlurmctldLogFile=$out/log/slurmctld.log
SlurmdLogFile=$out/log/slurmd.log
NodeName=$node CPUs=$cores RealMemory=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024)) State=UNKNOWN
PartitionName=one Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF

# 1. The daemons: munged (the credentials), slurmctld (the controller), slurmd (the node).
mkdir -p /run/munge /var/log/munge /var/lib/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge /etc/munge/munge.key
own_munge=false
pgrep -x munged > /dev/null || { su -s /bin/sh munge -c /usr/sbin/munged && own_munge=true; }
stop() {
  for pid in "$out/slurmd.pid" "$out/slurmctld.pid"; do
    [[ -f $pid ]] && kill "$(cat "$pid")" 2> /dev/null
  done
  $own_munge && pkill -x munged
  return 0
}
trap stop EXIT
slurmctld && slurmd
for _ in $(seq 30); do
  sinfo -h -o %t 2> /dev/null | grep -q idle && break
  sleep 1
done
sinfo -h -o %t | grep -q idle || { echo "one_node: the node did not come up"; cat "$out"/log/*.log; exit 1; }
sinfo

# 2. The template, as a user submits it (the database on a file system every node sees: here
#    the one node's), and the same database from mpirun.
GMP_BIN=$GMP_BUILD/bin timeout 1800 sbatch --wait --nodes=1 --ntasks-per-node=2 --chdir="$out" \
  --output="$out/gmp-build-%j.log" "$GMP_ROOT/jobs/slurm/build_database.sbatch" "$input" "$out/slurm.h5" 1 "$@" ||
  { cat "$out"/gmp-build-*.log; exit 1; }
log=$(ls "$out"/gmp-build-*.log)
grep -q "2 ranks in 2 groups of 1" "$log" || { cat "$log"; echo "one_node: srun did not start 2 MPI ranks"; exit 1; }
mpirun -np 2 "$GMP_BUILD/bin/gmp-build" "$input" -o "$out/mpirun.h5" --force "$@" > "$out/mpirun.log" 2>&1 ||
  { cat "$out/mpirun.log"; exit 1; }

# 3. The same tables and modes, bit for bit.
for group in /reduced /modes /outputs; do
  h5diff "$out/slurm.h5" "$out/mpirun.h5" "$group" "$group" ||
    { echo "one_node: $group differs between sbatch and mpirun"; exit 1; }
done
grep -E "^gmp-build: [0-9]+ ranks|wall time" "$log" | sed "s/^/sbatch: /"
grep -E "wall time" "$out/mpirun.log" | sed "s/^/mpirun: /"
echo "one_node: the template's database equals mpirun's ($out/slurm.h5)"
