name: flight-cond2
mission: flight-cond2
mission_hash: 6408dce324e60be82b3b22551a3be83e914ff26205af65d2caf685d2942fd902
learner: mappo
command: aerosurv train flight-cond2 --learner mappo --seed 1 --out runs/pretrained-flight-cond2
commit: 577d3d7e2594c14932d60b55cb92411b909c1d0a
weights: mappo.pt
sha256: ca01fde9d8b9a11e0c91fec9b7bfe25d1dbf134ae32ed3f3d6eaf974f1b71281
greedy: true
evaluation:
  command: aerosurv evaluate flight-cond2 --policy pretrained:flight-cond2 --episodes 3000 --seed 4294967297 --json
  backend: kinematic
  seed: 4294967297
  episodes: 3000
  success:
    rate: 0.67967
    wilson95:
    - 0.66275
    - 0.69612
  reached:
    rate: 0.22933
    wilson95:
    - 0.21464
    - 0.24472
  escaped:
    rate: 0.091
    wilson95:
    - 0.08122
    - 0.10182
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
  mean_steps_to_detection: 4.19
training:
  wall_s: 703.6
  cpu_s: 120.4
  episodes: 200000
  seed: 1
  machine: 2 cores shared with other jobs; one torch thread (the trainer's own)
note: training seed 1 is the first and only seed tried for this team; the code was exported from the commit above and trained with the mission's own settings (mappo.episodes 200000), one team at a time
