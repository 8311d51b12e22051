"""Seed 001 tools: summary, plots, loop analysis, controller design and table generation."""
