#!/bin/bash
# A phi x e sweep of the default scene on a Slurm cluster, one run per MPI rank at a time
# (granular sweep: compare/sweep.hpp). Submit with
#     sbatch data/examples/slurm_sweep.sh
# and, after a time limit or a lost node, submit the same script again: it runs only the points
# without a result, continues the runs that Slurm's SIGTERM stopped from their checkpoints, and
# reports each run that was killed outright (host, rank, pid). Outside Slurm it runs
# on this machine with 2 ranks; `--quick` makes the runs tiny (seconds; a smoke test).
#
#SBATCH --job-name=granular-sweep
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=16
#SBATCH --cpus-per-task=1
#SBATCH --time=06:00:00
#SBATCH --output=granular-sweep-%j.log
set -euo pipefail

# The output directory must be on a file system that every node sees (rank 0 writes the
# records; each rank writes the runs it is given).
OUT=${OUT:-$PWD/sweep-phi-e}
GRANULAR=${GRANULAR:-granular}                  # the installed program, or build/release/granular
SCENE=${SCENE:-$(dirname "$(command -v "$GRANULAR")")/../share/granular/data/scenes/default.toml}
RANKS=${SLURM_NTASKS:-2}

# 6 solid fractions x 3 restitutions x 2 seeds = 36 runs of 4000 grains, 20 + 100 strain units
# (about 1-5 minutes each on one core; the densest start first).
SIZE=(--set particles.count=4000 --set run.equilibration_strain=20 --set run.duration_strain=100)
if [[ "${1:-}" == "--quick" ]]; then
  SIZE=(--set particles.count=300 --set run.equilibration_strain=1 --set run.duration_strain=3)
fi

# mpirun inside the allocation takes its ranks and nodes from Slurm. --enable-recovery lets the
# other ranks go on when one dies (its run goes to another rank after --rank-timeout seconds of
# silence); without it the job ends and the next submission finishes the rest. With Slurm's own
# launcher: srun --mpi=pmix --no-kill "$GRANULAR" sweep ...
export OMPI_MCA_btl_vader_single_copy_mechanism=${OMPI_MCA_btl_vader_single_copy_mechanism:-none}
if [[ -z "${SLURM_JOB_ID:-}" && "$(id -u)" == 0 ]]; then   # a container on a workstation
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
mpirun --oversubscribe --enable-recovery -np "$RANKS" "$GRANULAR" sweep "$SCENE" "${SIZE[@]}" \
  --vary particles.solid_fraction=0.1:0.5:6 --vary collision.e0=0.84,0.93,0.97 --vary seed=1,2 \
  --out "$OUT" --rank-timeout 300 --progress 120

# Results: $OUT/sweep.csv (one row per point: the varied keys, T*, its error, the stresses, ...)
# and $OUT/sweep.json; each run's files are in $OUT/runs/<point>/.
