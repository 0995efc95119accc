#!/bin/sh
# A data set on a Slurm cluster: every scan of scans.tsv (docs/cli.md, "batch") dealt
# out to 64 ranks of 4 threads each, largest mesh first. Submit with
#   sbatch examples/slurm/batch.sbatch
# from a folder on the cluster's shared file system holding scans.tsv and the meshes
# it names; results/ must be on that file system too, since every rank writes there.
# Submitted again after a time limit or a node failure, the same script skips every
# scan already done (its done.tsv and outputs check) and does the rest.
#SBATCH --job-name=geobound-batch
#SBATCH --nodes=16
#SBATCH --ntasks-per-node=4
#SBATCH --cpus-per-task=4
#SBATCH --mem-per-cpu=1G
#SBATCH --time=04:00:00
#SBATCH --output=geobound-batch-%j.log
set -eu
# one OpenMP team per rank, the size Slurm gave it; OpenBLAS follows --threads
export OMP_NUM_THREADS="$SLURM_CPUS_PER_TASK"
srun geobound_mpi batch scans.tsv -o results --samples 3707 --threads "$SLURM_CPUS_PER_TASK"
# srun's status is the batch's: 0 none failed, 1..100 that many, 101 more, 255 no batch
