name: paper-calibrated-cond2
mission: paper-calibrated-cond2
mission_hash: e154022ca0e577695103dcf369c431446a1b82c8cd1fcb07978683645db4735a
learner: mappo
command: aerosurv train paper-calibrated-cond2 --learner mappo --seed 1 --out runs/pretrained-paper-calibrated-cond2
commit: 4dd3a96644c678448862b9e21b181766b914d1c8
weights: mappo.pt
sha256: 64f7aea6c609c308548e7123600f0932c57f392ae8a4f9711baa446890b4a9e7
greedy: true
evaluation:
  command: aerosurv evaluate paper-calibrated-cond2 --policy pretrained:paper-calibrated-cond2 --episodes 3000 --seed 4294967297 --json
  backend: kinematic
  seed: 4294967297
  episodes: 3000
  success:
    rate: 0.56633
    wilson95:
    - 0.54853
    - 0.58397
  reached:
    rate: 0.11567
    wilson95:
    - 0.10471
    - 0.12761
  escaped:
    rate: 0.318
    wilson95:
    - 0.30158
    - 0.33489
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
  mean_steps_to_detection: 8.367
training:
  wall_s: 1272.0
  cpu_s: 369.4
  episodes: 409600
  seed: 1
  machine: 2 cores shared with other jobs; one torch thread (the trainer's own)
note: 'seed 1 of tools/team_vs_rule.py paper-calibrated-cond2 --seeds 1,2,3 (docs/mappo.md); trained with the mission''s own mappo: section'
