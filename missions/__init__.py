"""Mission presets (`*.yaml`), installed as the data package `aerosurv_fdm.missions`."""
