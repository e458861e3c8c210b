# The README's leaderboard: the condition-2 missions a user meets first, one per question. paper-cond2: the
# paper's world as printed (the UFV barely evades); paper-calibrated-cond2 and quickstart (the default
# mission): a UFV that evades; flight-cond2: the mission flown in JSBSim; scenarios/all: flight-cond2 with
# every operating-condition degradation at once (docs/scenarios.md).
description: the README's leaderboard
scenarios:
  - mission: paper-cond2
  - mission: paper-calibrated-cond2
  - mission: quickstart
  - mission: flight-cond2
  - mission: scenarios/all
