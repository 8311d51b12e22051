"""Seed 001: directional control of a landing roll-out (brakes, steering, rudder), flight side."""
