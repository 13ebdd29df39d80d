# arbormesh workflow configuration (workflows/Snakefile). Copy it, edit it, run
#   snakemake -s workflows/Snakefile --configfile my.yaml -j 2
# Relative paths are relative to snakemake's working folder (--directory, default: where it runs).

# The arbormesh executable (a path, or a name on PATH).
arbormesh: arbormesh
# Where the trees' folders (<input>_<K>/), plan.json and summary.csv go.
outdir: meshes
# Inputs, as `arbormesh batch` takes them: tree files, folders, manifests (*.manifest: one input
# per line, then its own options). Every tree of a multi-tree file is a job.
inputs:
  - trees/
# Mesh options for every tree (those of `arbormesh mesh --help`; not -o, --tree, --report).
options: []
#  - --segments-per-circumference
#  - "24"
# The per-tree stages `snakemake` (rule all) makes: skeleton (.swc), surface, volume, deck (.inp).
stages: [volume]
# Formats of the volume stage (msh, vtu) and of the surface stage (ply, obj, stl, off).
volume_formats: [msh]
surface_format: ply
# Options of the solver deck only (e.g. [--order, "2", --materials, wood.json]).
deck_options: []
# Threads per job (arbormesh --threads) and the resources each job asks for, from the tree's size:
# mem_mb = the plan's estimate (as `arbormesh batch` makes it) x memory_factor;
# runtime (minutes) = runtime_base_min + runtime_per_joint_s x joints / 60.
threads: 1
memory_factor: 1.0
runtime_base_min: 10
runtime_per_joint_s: 0.5
# false: a failing tree is recorded (status JSON, summary) and the others go on;
# true: its job fails (Snakemake then stops, or goes on with --keep-going).
fail_on_tree_error: false
