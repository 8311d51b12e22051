"""Seed 003 tools: design-time trim tables, analysis and float reference of the maneuvering reentry vehicle."""
