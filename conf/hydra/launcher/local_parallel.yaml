# Runs of a sweep in parallel on this machine (hydra-joblib-launcher). Each run renders and
# simulates on the CPU: one run per core (n_jobs -1: joblib's count of this machine's cores).
# python scripts/run.py -m hydra/launcher=local_parallel controller=single_view,mvp
defaults:
  - joblib

n_jobs: -1
backend: loky
prefer: processes
