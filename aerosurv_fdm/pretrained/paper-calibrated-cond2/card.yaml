name: paper-calibrated-cond2
mission: paper-calibrated-cond2
mission_hash: 6aa409f70a328ce53422b1ba9ab0563d7ed62b5189311a9a8eb72b96aeb319b9
learner: mappo
command: aerosurv train paper-calibrated-cond2 --learner mappo --seed 1 --out runs/pretrained-paper-calibrated-cond2
commit: 577d3d7e2594c14932d60b55cb92411b909c1d0a
weights: mappo.pt
sha256: 27b09739a1dcf8ee6db69b59bacf03674a2b110c6ad406cbf7a0c6977fff6150
greedy: true
evaluation:
  command: aerosurv evaluate paper-calibrated-cond2 --policy pretrained:paper-calibrated-cond2 --episodes 3000 --seed 4294967297 --json
  backend: kinematic
  seed: 4294967297
  episodes: 3000
  success:
    rate: 0.44233
    wilson95:
    - 0.42465
    - 0.46017
  reached:
    rate: 0.139
    wilson95:
    - 0.12708
    - 0.15184
  escaped:
    rate: 0.41867
    wilson95:
    - 0.40113
    - 0.43641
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
  mean_steps_to_detection: 7.532
training:
  wall_s: 547.4
  cpu_s: 156.7
  episodes: 200000
  seed: 1
  machine: 2 cores shared with other jobs; one torch thread (the trainer's own)
note: training seed 1 is the first and only seed tried for this team; the code was exported from the commit above and trained with the mission's own settings (mappo.episodes 200000), one team at a time
