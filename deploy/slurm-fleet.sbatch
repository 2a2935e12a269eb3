#!/usr/bin/env bash
# A fleet on a Slurm allocation: the first node runs the Discovery Server and srmt_learner
# (and srmt_monitor), every other node ACTORS_PER_NODE srmt_actor processes, through
# deploy/launch-fleet.sh with `srun` as the way to run a command on a node.
#   sbatch --nodes=3 deploy/slurm-fleet.sbatch [launch-fleet.sh options, e.g. --max-seconds 3600]
# Environment: ACTORS_PER_NODE (default 2), ENVS_PER_ACTOR (default 32), SRMT_BUILD_DIR.
# The checkout must be on a file system every node sees (runs/ is written there).
#SBATCH --job-name=srmt-fleet
#SBATCH --nodes=3
#SBATCH --ntasks-per-node=1
#SBATCH --exclusive
# A node lost mid-run costs its actors, not the job: the learner trains on with the others.
#SBATCH --no-kill
#SBATCH --time=02:00:00
#SBATCH --output=srmt-fleet-%j.out
set -euo pipefail
root=${SLURM_SUBMIT_DIR:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$root"
mapfile -t nodes < <(scontrol show hostnames "$SLURM_JOB_NODELIST")
[[ ${#nodes[@]} -ge 2 ]] || { echo "slurm-fleet: needs at least 2 nodes" >&2; exit 2; }
# The hosts file of launch-fleet.sh, which keeps a copy in the run folder.
hosts="${TMPDIR:-/tmp}/srmt-slurm-$SLURM_JOB_ID.hosts"
# The learner node's address as Slurm knows it (NodeAddr, which is the node name unless
# slurm.conf sets it).
# The Discovery Server listens on an IPv4 address, so a NodeAddr that is a name is resolved.
learner_ip=$(scontrol show node -o "${nodes[0]}" | sed -n 's/.*NodeAddr=\([^ ]*\).*/\1/p')
if [[ ! "$learner_ip" =~ ^[0-9]+\.[0-9]+\.[0-9]+\.[0-9]+$ ]]; then
  learner_ip=$(getent ahostsv4 "${learner_ip:-${nodes[0]}}" | awk '{print $1; exit}')
fi
echo "${nodes[0]} learner 1 0 ${learner_ip:-${nodes[0]}}" > "$hosts"
for n in "${nodes[@]:1}"; do
  echo "$n actor ${ACTORS_PER_NODE:-2} ${ENVS_PER_ACTOR:-32}" >> "$hosts"
done
# One job step per process, sharing the allocation (--overlap), pinned to its node (-w).
export SRMT_FLEET_RUN_ON="srun --nodes=1 --ntasks=1 --overlap --kill-on-bad-exit=0 -w"
exec deploy/launch-fleet.sh "$hosts" --name "slurm-$SLURM_JOB_ID" --monitor "$@"
