# The paper's condition 2 (UFV state plus (d_sj, theta_sj) of the two other searchers), calibrated.
# Same as missions/paper-cond2.yaml except two fields, chosen by the calibration study (docs/calibration.md,
# tools/calibrate.py) as the reading closest to the paper's published table:
#  - ufv.far_field: continuous. Eq. 6 as printed jumps from 30 to 210 at dth1 and its 210 always beats the
#    three repulsions (<= 180): an untrained team then detects ~28 % of UFVs, the paper ~1.5 %. Reading the
#    far field as the continuous a1*dth1 + b1 = 30 gives ~1.3 %.
#  - learner.eta: 300 x the automatic 1 / median sum phi^2 (693.19 for this grid). eta is not given in the
#    paper; with the automatic value the 7-input network barely moves in 20 000 episodes (T = 90 dwarfs W).
# Everything else keeps the pinned defaults of docs/interpretation.md. It does NOT match the whole table: see
# docs/calibration.md for where it fails (transfer, reached rates, optimal-approach baseline).
schema_version: 1
name: paper-calibrated-cond2
seed: 1
detection:
  rule: paper  # the paper's discrete check; see docs/sim-to-sim.md for the simultaneous rule
ufv:
  far_field: continuous
learner:
  eta: 207956.3
state:
  condition: 2
training:
  episodes: 20000
mappo:  # for --learner mappo: 16 minibatches at 3e-3 over 409 600 episodes (100 rollouts) (docs/mappo.md, tuning)
  lr: 0.003
  minibatches: 16
  episodes: 409600
