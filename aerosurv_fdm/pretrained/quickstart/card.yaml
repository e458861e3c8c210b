name: quickstart
mission: quickstart
mission_hash: e0857f62e3acf1e2b7a1b7f16b2f066e4591e2ed9a9dd8c7a80f28389810f876
learner: mappo
command: aerosurv train quickstart --learner mappo --seed 1 --out runs/pretrained-quickstart
commit: 577d3d7e2594c14932d60b55cb92411b909c1d0a
weights: mappo.pt
sha256: cd5e3953c52395873dedc98c6114c85d9f2ba5bda65001ae26be3b800a6aded6
greedy: true
evaluation:
  command: aerosurv evaluate quickstart --policy pretrained:quickstart --episodes 3000 --seed 4294967297 --json
  backend: kinematic
  seed: 4294967297
  episodes: 3000
  success:
    rate: 0.284
    wilson95:
    - 0.26815
    - 0.3004
  reached:
    rate: 0.189
    wilson95:
    - 0.17539
    - 0.2034
  escaped:
    rate: 0.527
    wilson95:
    - 0.50911
    - 0.54482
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
  mean_steps_to_detection: 7.745
training:
  wall_s: 619.5
  cpu_s: 197.3
  episodes: 200000
  seed: 1
  machine: 2 cores shared with other jobs; one torch thread (the trainer's own)
note: training seed 1 is the first and only seed tried for this team; the code was exported from the commit above and trained with the mission's own settings (mappo.episodes 200000), one team at a time
