# The paper's condition 3, calibrated: condition 2 with transfer (1000 episodes in a 200 km area, then
# 19 000 in the 300 km area; only the weights W carry over).
# Same as missions/paper-cond3.yaml except two fields, chosen by the calibration study (docs/calibration.md,
# tools/calibrate.py) as the reading closest to the paper's published table:
#  - ufv.far_field: continuous. Eq. 6 as printed jumps from 30 to 210 at dth1 and its 210 always beats the
#    three repulsions (<= 180): an untrained team then detects ~28 % of UFVs, the paper ~1.5 %. Reading the
#    far field as the continuous a1*dth1 + b1 = 30 gives ~1.3 %.
#  - learner.eta: 300 x the automatic 1 / median sum phi^2 (693.19 for this grid). eta is not given in the
#    paper; with the automatic value the 7-input network barely moves in 20 000 episodes (T = 90 dwarfs W).
# Everything else keeps the pinned defaults of docs/interpretation.md. It does NOT match the whole table: see
# docs/calibration.md for where it fails (transfer, reached rates, optimal-approach baseline).
schema_version: 1
name: paper-calibrated-cond3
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
  curriculum:
    - {radius_km: 200, episodes: 1000}
    - {radius_km: 300, episodes: 19000}
