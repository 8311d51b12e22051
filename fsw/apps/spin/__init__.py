"""Flight software of seed 002: two- and three-loop acceleration autopilots of a spinning symmetric airframe."""
