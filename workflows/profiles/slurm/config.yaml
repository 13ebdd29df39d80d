# A Snakemake profile for Slurm clusters (Snakemake 7.19+'s built-in Slurm support, --slurm):
#   snakemake -s workflows/Snakefile --configfile my.yaml --profile workflows/profiles/slurm
# Each tree's job is submitted with sbatch, asking for the memory (mem_mb) and time (runtime,
# minutes) the Snakefile computes from the tree's size, and `threads` CPUs.
# Edit the account and partition below (or give them with --default-resources on the command line).
slurm: true
jobs: 100                    # jobs queued or running at once
latency-wait: 60             # seconds to wait for outputs on a shared file system
keep-going: true             # the other trees go on when one job fails
rerun-incomplete: true
printshellcmds: true
default-resources:
  - slurm_account=myaccount
  - slurm_partition=compute
  - mem_mb=2000
  - runtime=30
# A tree that ran out of memory or time is submitted again once, with twice the memory and time
# (Snakemake passes the attempt number to the resource functions: see workflows/README.md).
restart-times: 1
