"""Seed 003 flight app: dynamic inversion with trim-table lookup for a maneuvering reentry vehicle."""
