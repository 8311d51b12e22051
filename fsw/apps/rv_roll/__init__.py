"""Seed 000: roll control of a small reentry vehicle (bang-bang-off thrusters), flight side."""
