name: all-weather
mission: scenarios/all
mission_hash: 9de472358b87897b0f5bdbab45410a626ed3fc9c7a2d0971af64ebb6274eee0e
learner: mappo
command: aerosurv train scenarios/all-weather-training --out runs/all-weather
commit: 7525ef6ce96cdf966eea4b2a6b9d46e553789fdb
weights: mappo.pt
sha256: fc58d086c2d24feeae9b90e9057b71a308dcdb38815408a87ba6276a611b8f0c
greedy: true
evaluation:
  command: aerosurv evaluate scenarios/all --policy pretrained:all-weather --episodes 3000 --seed 4294967297 --json
  backend: kinematic
  seed: 4294967297
  episodes: 3000
  success:
    rate: 0.61967
    wilson95:
    - 0.60215
    - 0.63688
  reached:
    rate: 0.284
    wilson95:
    - 0.26815
    - 0.3004
  escaped:
    rate: 0.09633
    wilson95:
    - 0.08629
    - 0.10741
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
  mean_steps_to_detection: 4.476
training:
  wall_s: 356.2
  cpu_s: 237.0
  episodes: 400000
  seed: 1
  machine: 2 cores shared with other jobs; one torch thread (the trainer's own)
note: 'trained once (seed 1) across the nine scenarios of training.scenarios, calm included; per-preset figures beside the calm-trained team: docs/scenarios.md'
