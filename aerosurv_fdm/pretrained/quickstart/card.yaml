name: quickstart
mission: quickstart
mission_hash: 5986c6e9de1b66d531577b14e984b41cc7783aa5d55413c5df3db2426bb0f7ea
learner: mappo
command: aerosurv train quickstart --learner mappo --seed 1 --out runs/pretrained-quickstart
commit: 4dd3a96644c678448862b9e21b181766b914d1c8
weights: mappo.pt
sha256: 7b0fe4028ab2cbb43bccddef3ce8edbaab16eaae5cd968b542fb57b5d5c81283
greedy: true
evaluation:
  command: aerosurv evaluate quickstart --policy pretrained:quickstart --episodes 3000 --seed 4294967297 --json
  backend: kinematic
  seed: 4294967297
  episodes: 3000
  success:
    rate: 0.40767
    wilson95:
    - 0.39021
    - 0.42536
  reached:
    rate: 0.14233
    wilson95:
    - 0.13029
    - 0.15529
  escaped:
    rate: 0.45
    wilson95:
    - 0.43227
    - 0.46785
  timeout:
    rate: 0.0
    wilson95:
    - 0.0
    - 0.00128
  flight_error:
    rate: 0.0
    wilson95:
    - 0.0
    - 0.00128
  mean_steps_to_detection: 9.778
training:
  wall_s: 548.9
  cpu_s: 201.3
  episodes: 200000
  seed: 1
  machine: 2 cores shared with other jobs; one torch thread (the trainer's own)
note: 'seed 1 of tools/team_vs_rule.py quickstart --seeds 1,2,3 (docs/mappo.md); trained with the mission''s own mappo: section'
