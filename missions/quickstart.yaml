# The default mission of `aerosurv run`: the paper's condition 3 (transfer learning), the
# printed force law, a shorter training so the whole job takes about a minute.
schema_version: 1
name: quickstart
seed: 1
state:
  condition: 2
training:
  curriculum:
    - {radius_km: 200, episodes: 1000}
    - {radius_km: 300, episodes: 9000}
