# @package _global_
# python scripts/prepare_objects.py 'folders=[DIR,DIR]' [scale=1.0] [jobs=-1] [strict=true]
folders: ???               # folders of .obj / .stl / .ply meshes (metres)
scale: 1.0                 # the runs' objects.scale: the cache is keyed by the scaled mesh
cache_dir: null            # null: $MVP_TASKS_CACHE or ~/.cache/mvp_tasks
jobs: -1                   # worker processes; -1: one per core
decomposition: null        # CoACD knobs, as objects.decomposition: decomposition={threshold:0.05}; null: the defaults
strict: false              # exit 1 if any mesh is bad
