"""The pretrained teams shipped with the package, one folder each: the weights and their card.yaml.

Why a package: the wheel ships its data (pyproject's package-data), and `importlib.resources` finds it
wherever the package is installed. The code that reads the folders is `aerosurv_fdm.policies.pretrained`.
"""
