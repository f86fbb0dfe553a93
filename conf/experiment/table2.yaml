# @package _global_
# The paper's Table II grid (Morrison et al. 2019): MVP over gamma and the four baselines,
# every row on the same piles.  python scripts/run.py experiment=table2 [experiment.piles=N]
# then: python scripts/report.py source=multirun/<date>/<time>
defaults:
  - default@experiment
  - override /hydra/launcher: local_parallel

experiment:
  piles: 5

hydra:
  mode: MULTIRUN
  sweeper:
    params:
      # longest first (the most views per pick), so that the parallel jobs end together rather
      # than one long row running alone at the end; report.py orders the rows as the paper
      variant: mvp_g010,mvp_g005,mvp_g020,mvp_g000,mvp_g050,mvp_g030,mvp_g040,fixed_50,mvp_g070,mvp_g060,no_exploration,fixed_25,single_view
