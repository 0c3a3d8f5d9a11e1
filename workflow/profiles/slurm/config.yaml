# SLURM profile (Snakemake 7.21's built-in --slurm executor): one SLURM job per rule instance,
# each with the threads, memory and run time below (sbatch --cpus-per-task, --mem, -t).
#   snakemake --profile workflow/profiles/slurm [--configfile config/profiles/<overlay>.yaml]
# Add  default-resources: [slurm_partition=<partition>, slurm_account=<account>]  for your site
# (without them Snakemake takes the default partition and guesses the account via sacct).
# Run times (minutes) are for the paper profile at 1 engine thread per run on a ~2021 x86 core
# (docs/workflow.md); smaller profiles use a fraction of them.
slurm: true
jobs: 100                          # jobs queued at once
max-status-checks-per-second: 1    # squeue/sacct polling; more floods the controller
latency-wait: 60                   # shared file system lag after a job ends
rerun-incomplete: true             # a killed engine job resumes from its checkpoint (--resume)
keep-going: true                   # one failed run does not stop the others
printshellcmds: true
local-cores: 1                     # the small bookkeeping rules run on the submit host
default-resources:
  - mem_mb=1000
  - runtime=30
set-threads:
  - prepare=1                      # 3,611 spheres: 1 thread each; many runs side by side scale best
  - shear=1
  - prepare_validation=2           # ~14,000 spheres
  - shear_validation=2
set-resources:
  - build_engine:mem_mb=4000
  - build_engine:runtime=60
  - prepare:mem_mb=1000
  - prepare:runtime=240            # paper: 15-35 min measured; x6 margin for slower nodes
  - shear:mem_mb=2000
  - shear:runtime=2880             # paper: ~2.3 h unbreakable at 12.5 mm/s (18.7 M steps, 1 thread); 0.5x rate, crushing and the scaling-off run (time step of the smallest fragment) many times that; a killed run resumes from its checkpoint
  - prepare_validation:mem_mb=2000
  - prepare_validation:runtime=1440
  - shear_validation:mem_mb=4000
  - shear_validation:runtime=2880
  - summarise:mem_mb=2000
  - summarise:runtime=15
  - vtk:runtime=15
  - claims:runtime=15
