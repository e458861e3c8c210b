# Missions whose UFV really evades (the continuous far-field attraction of the calibrated reading).
description: missions with an evading UFV
scenarios:
  - mission: paper-calibrated-cond2
  - mission: quickstart
