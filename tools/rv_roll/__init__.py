"""Seed 000 tools: summary, plots, design calculator, in-process simulation, phase plane."""
