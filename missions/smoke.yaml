# Tiny mission for tests: a coarse grid (4 centres per input) and a few hundred episodes.
schema_version: 1
name: smoke
seed: 7
state:
  condition: 2
learner:
  centres_per_input: 4
training:
  block: 100
  curriculum:
    - {radius_km: 200, episodes: 100}
    - {radius_km: 300, episodes: 200}
