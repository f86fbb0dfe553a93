# Objects from folders of .obj / .stl / .ply meshes, in metres (times `scale`).
# python scripts/run.py objects=mesh_dir objects.adversarial_dir=/data/adv objects.household_dir=/data/hh
_target_: mvp_tasks.objects.mesh_dir.MeshDirObjectSet
adversarial_dir: ???
household_dir: ???
scale: 1.0
density_kg_m3: 500.0
on_bad_mesh: error         # unreadable, empty, flat or slivers-only meshes: error | skip
cache_dir: null            # null: $MVP_TASKS_CACHE or ~/.cache/mvp_tasks
decomposition: {}          # CoACD knobs: threshold, max_convex_hull, resolution, ...
