name: quickstart
mission: quickstart
mission_hash: e0857f62e3acf1e2b7a1b7f16b2f066e4591e2ed9a9dd8c7a80f28389810f876
learner: mappo
command: aerosurv train quickstart --learner mappo --episodes 800000 --seed 1 --out runs/pretrained-quickstart
commit: 209d627e83931d614c9b4953cd79c42f76debdd2
weights: mappo.pt
sha256: e25c87a05cde88a9ddb1621c2d6583cb8cb507524d74d09d0d7e3bd2d6789af4
greedy: true
evaluation:
  command: aerosurv evaluate quickstart --policy pretrained:quickstart --episodes 3000 --seed 4294967297 --json
  backend: kinematic
  seed: 4294967297
  episodes: 3000
  success:
    rate: 0.44933
    wilson95:
    - 0.43161
    - 0.46719
  reached:
    rate: 0.183
    wilson95:
    - 0.16957
    - 0.19724
  escaped:
    rate: 0.36767
    wilson95:
    - 0.35059
    - 0.38508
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
  mean_steps_to_detection: 7.704
training:
  wall_s: 575.6
  cpu_s: 558.9
  episodes: 800000
  seed: 1
  machine: 2 cores shared with other jobs; one torch thread (the trainer's own)
note: 800 000 episodes (4x MAPPO's default budget for this mission); the 200 000-episode team of seed 1 reached 28.40 % [26.82, 30.04] on the same episodes. Seed 1 was the only training seed tried.
