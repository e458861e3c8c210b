# The paper's condition 3: condition 2 with transfer learning, 1000 episodes in a 200 km
# area, then 19 000 in the 300 km area (only the weights W carry over).
schema_version: 1
name: paper-cond3
seed: 1
detection:
  rule: paper  # the paper's discrete check; see docs/sim-to-sim.md for the simultaneous rule
state:
  condition: 2
training:
  curriculum:
    - {radius_km: 200, episodes: 1000}
    - {radius_km: 300, episodes: 19000}
