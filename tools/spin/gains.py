"""The continuous gains of the two- and three-loop autopilots of seed 002 (document symbols).

Two-loop (section VII.C): ``delta = K_A (K_SS A_c - A) + K_q q``. Three-loop (VII.A):
``delta = K_IA int(K_SS A_c - A) + K_theta int(q) + K_q q``. Units: accelerations in G,
rates in rad/s, fins in rad.
"""

from __future__ import annotations

from dataclasses import dataclass

TOPOLOGIES = ("2B", "2R", "3B", "3R")  # two/three loop, in body axes / the roll-stabilized frame


@dataclass(frozen=True)
class Gains:
    """One gain set for both autopilot families; ``source`` says where it came from."""

    K_A: float  # rad/G, two-loop acceleration gain
    K_q2: float  # rad/(rad/s), two-loop rate gain
    K_SS2: float  # -, two-loop command prescale (unity DC gain at zero roll)
    K_IA: float  # rad/(G s), three-loop integral acceleration gain
    K_theta: float  # rad/rad, three-loop integral rate gain
    K_q3: float  # rad/(rad/s), three-loop rate gain
    K_SS3: float  # -, three-loop command prescale
    source: str = ""
