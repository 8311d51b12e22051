"""Seed 003 plant: the maneuvering reentry vehicle (cone, cruciform strakes, four elevons)."""
