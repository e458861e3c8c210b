# The default mission of `aerosurv run`: the paper's condition 2 (UFV + other searchers in the state,
# 7 inputs, 10^7 RBF units) in the calibrated reading of docs/calibration.md (continuous far-field
# attraction: a UFV that really evades; eta = 300 x the automatic value), with the physical
# (simultaneous) detection rule that both backends share, so what it learns carries over to JSBSim.
# Its measured learning curve and baselines are in the README's results.
schema_version: 1
name: quickstart
seed: 1
ufv:
  far_field: continuous
learner:
  eta: 207956.3
state:
  condition: 2
training:
  learner: mappo  # wins here (docs/mappo.md); PSw/EV with --learner psev uses training.episodes and learner:
  episodes: 20000
mappo:  # 16 minibatches at 3e-3: four times the gradient steps of the defaults for the same CPU (docs/mappo.md)
  lr: 0.003
  minibatches: 16
