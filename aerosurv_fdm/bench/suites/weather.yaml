# Every operating-condition preset of missions/scenarios/ (wind, gusts, radar noise, lost commands,
# attrition), found when the bench runs, beside calm air (flight-cond2, the presets' base mission); training
# mixtures (all-weather-training) are not scenarios.
description: the operating-condition presets of missions/scenarios/
scenarios:
  - mission: flight-cond2
    name: calm
  - mission: scenarios/*
