# A JSBSim subset: flight-cond2 (the mission trained to be flown) on 50 episodes per cell. A JSBSim episode
# costs 1-2 s of CPU (docs/bench.md), so four policies x 3 seeds (600 episodes) take about 14 CPU-minutes:
# well inside 30 minutes on 2 cores.
description: flight-cond2 flown in JSBSim
backend: jsbsim
episodes: 50
scenarios:
  - mission: flight-cond2
