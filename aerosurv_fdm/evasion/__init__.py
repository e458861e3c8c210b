"""The learned evader: the UFV as an agent that flies a chosen heading instead of the paper's force law.

`view` is what it observes and what it may do (no torch), `world` flies a trained evader inside any world
(`EvadedWorld`); the learner and its checkpoints are in `learn/evader*.py`.
"""
