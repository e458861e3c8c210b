# Backup searcher: the shipped JSBSim T-6 Texan II (single turboprop). See README.md.
model: t6texan2
throttle_start: 0.6
stall_guard_tas_ms: 55.0
