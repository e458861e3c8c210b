# Every operating-condition preset of missions/scenarios/ (wind, gusts, radar noise, lost commands,
# attrition), found when the bench runs: a suite with no presets there has no scenarios.
description: the operating-condition presets of missions/scenarios/
scenarios:
  - mission: scenarios/*
