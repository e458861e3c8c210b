# The paper's condition 2: state of condition 1 plus (d_sj, theta_sj) of the two other searchers.
schema_version: 1
name: paper-cond2
seed: 1
state:
  condition: 2
training:
  episodes: 20000
