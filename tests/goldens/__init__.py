"""Golden final poses (installed as the package data ``assembly_sim.data.goldens``)."""
