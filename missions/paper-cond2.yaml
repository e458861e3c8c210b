# The paper's condition 2: state of condition 1 plus (d_sj, theta_sj) of the two other searchers.
schema_version: 1
name: paper-cond2
seed: 1
detection:
  rule: paper  # the paper's discrete check; see docs/sim-to-sim.md for the simultaneous rule
state:
  condition: 2
training:
  episodes: 20000
