# The default mission of `aerosurv run`: the paper's condition 2 (UFV + other searchers in the state,
# 7 inputs, 10^7 RBF units) in the calibrated reading of docs/calibration.md (continuous far-field
# attraction, eta = 300 x the automatic value), so a user sees the team learn within seconds:
# about 1 % success in the first 1000 episodes, about 18 % after 20 000 (seed spread in docs/reproduction.md).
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
  episodes: 20000
