# The paper's condition 1: state (d_s, theta_s, phi_s), no transfer, 20 000 episodes.
# Every field not written here takes the pinned default of docs/interpretation.md (see `aerosurv check`).
schema_version: 1
name: paper-cond1
seed: 1
detection:
  rule: paper  # the paper's discrete check; see docs/sim-to-sim.md for the simultaneous rule
state:
  condition: 1
training:
  episodes: 20000
