# The paper's missions: its three state conditions in the printed reading, the calibrated reading
# (docs/calibration.md), and condition 2 made flyable (physical detection rule, arc turns).
description: the paper's missions, printed and calibrated readings
scenarios:
  - mission: paper-cond1
  - mission: paper-cond2
  - mission: paper-cond3
  - mission: paper-calibrated-cond1
  - mission: paper-calibrated-cond2
  - mission: paper-calibrated-cond3
  - mission: flight-cond2
