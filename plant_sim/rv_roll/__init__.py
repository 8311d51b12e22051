"""Seed 000 plant: reentry-vehicle roll, pitch and yaw under a dynamic-pressure history."""
