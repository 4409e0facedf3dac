"""The bundled scenarios (installed as the package data ``assembly_sim.data.scenarios``)."""
