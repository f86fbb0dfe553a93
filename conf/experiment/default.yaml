# One pile: `make run` (a short demo). Sweeps and presets override these.
_target_: mvp_tasks.experiment.settings.ExperimentSettings
piles: 1
pile_start: 0                 # runs piles pile_start ... pile_start + piles - 1 (a shard; report.py merges shards)
seed: 0                       # pile seeds derive from it: every configuration sees the same piles
max_attempts: null            # null: 2 x the pile's objects
max_consecutive_failures: 5
min_quality: 0.0              # a best grasp under this quality ends the pile (0: never, as in the authors' code)
max_reach_steps: 200          # 20 s of reaching at 10 Hz: a policy that never stops is cut off
grasp_depth_m: 0.01           # the TCP goes this far below the observed surface at the grasp (authors' code)
grasp_candidates: 1000         # the map's best cells checked, best first, for one the hand clears (1: the best as it is)
min_candidate_quality: 0.0    # ... after the best one, only cells of at least this quality (0: all; 0.2: GG-CNN's peak threshold)
skip_bare_cells: true         # ... and none whose observed surface is the floor or a wall's top (within 5 mm): nothing lies there (false: every cell, as the authors' best cell)
min_grip_depth_m: 0.015       # ... raised to clear walls and surface, the fingertips still reach this far below it (or the floor)
align_wrist: true             # while reaching, turn the wrist toward the best grasp's angle (authors' code)
attempt_unexecutable: true    # none executable: execute the best one anyway (the paper's protocol); false: end the pile (no_grasp)
judge_grasps: false           # true: grasp_valid against the pile's ground-truth grasps (~1 s per attempt)
record_video: false           # true: videos/pileNNN.mp4 (overview + wrist depth)
torch_threads: 1              # torch CPU threads: 1 for one job per core (sweeps); 2 is faster alone, but float32 outputs may differ in the last bits (AVX2 kernels), so a pile may diverge
recovery: none                # none: the paper's protocol; push: drag an object free when no grasp is left (beyond the paper)
push_distance_m: 0.08         # ... how far a push drags it
push_after_failures: 2        # ... also push after this many failures in a row within push_failure_radius_m of the chosen grasp
push_failure_radius_m: 0.03
grasp_missing_depth: false    # true: with no cell to pick (or none executable), grasp where the camera's depth keeps coming back invalid (an object it cannot see; beyond the paper)
