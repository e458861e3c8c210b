# A JSBSim subset: flight-cond2 (the mission trained to be flown) on 50 episodes per cell; four policies
# x 3 seeds take about 12 minutes on 2 cores with --workers 2 (about 1 s per JSBSim episode).
description: flight-cond2 flown in JSBSim
backend: jsbsim
episodes: 50
scenarios:
  - mission: flight-cond2
