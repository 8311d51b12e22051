"""INS / IMU / air-data outputs of the seed 003 plant, quantised to their declared LSBs.

What the controller of the document reads (section 4.2 and 5): body rates p, q, r (IMU); body
velocity u, v, w and the direction cosines c31, c32, c33 of C_b^n (strapdown INS: "the
transformation is naturally computed by strapdown inertial navigation systems"); altitude,
vertical speed and horizontal speed (INS, for the guidance); dynamic pressure (air data, for
the qbar S L of (5-6) and the schedule (7-1)); and the INS heading psi (telemetry only: no law
reads it). Each output is ``round(value / LSB)`` with the LSB of
:class:`~plant_sim.mrv.params.SensorScales`, saturated to signed 32 bit (the heading wrapped
to 16 bits instead: [0, 2 pi)); the bench then clamps each to its DBC range, full scale
(:mod:`plant_sim.mrv.io`); white noise of :class:`~plant_sim.mrv.params.SensorNoise` is
added first when enabled (seeded numpy
generator, so a run is repeatable).
"""

from __future__ import annotations

import numpy as np

from plant_sim.mrv.model import Truth
from plant_sim.mrv.params import SENSOR_NOISE, SENSOR_SCALES, SensorNoise, SensorScales

#: Output name -> (Truth attribute or (row, col) of C_b^n, scale attribute, noise attribute).
SIGNALS = (
    ("p_rad_s", "p_rad_s", "rate_rad_s", "rate_rad_s"),
    ("q_rad_s", "q_rad_s", "rate_rad_s", "rate_rad_s"),
    ("r_rad_s", "r_rad_s", "rate_rad_s", "rate_rad_s"),
    ("u_fps", "u_fps", "vel_fps", "vel_fps"),
    ("v_fps", "v_fps", "vel_fps", "vel_fps"),
    ("w_fps", "w_fps", "vel_fps", "vel_fps"),
    ("c31", (2, 0), "dcm", "dcm"),
    ("c32", (2, 1), "dcm", "dcm"),
    ("c33", (2, 2), "dcm", "dcm"),
    ("h_ft", "h_ft", "h_ft", "h_ft"),
    ("hdot_fps", "hdot_fps", "hdot_fps", "hdot_fps"),
    ("vh_fps", "vh_fps", "vel_fps", "vel_fps"),
    ("qbar_psf", "qbar_psf", "qbar_psf", None),
    ("psi", "psi_rad", "heading_rad", "dcm"),
)
#: outputs that wrap (modulus of the raw integer): the heading, a 16-bit angle in [0, 2 pi)
WRAPPED = {"psi": 1 << 16}

_I32 = 2**31 - 1


class Sensors:
    """Quantising (optionally noisy) measurement of a :class:`~plant_sim.mrv.model.Truth`."""

    def __init__(self, noise: bool = False, seed: int = 3, scales: SensorScales = SENSOR_SCALES,
                 sigma: SensorNoise = SENSOR_NOISE) -> None:
        self.noise = noise
        self.scales = scales
        self.sigma = sigma
        self._rng = np.random.default_rng(seed)
        # per output: (name, Truth attribute or None, C_b^n row, col, LSB, noise attribute,
        # modulus of a wrapping output or 0)
        self._plan = tuple((name, None if isinstance(src, tuple) else src,
                            *(src if isinstance(src, tuple) else (0, 0)),
                            getattr(scales, scale), noise, WRAPPED.get(name, 0))
                           for name, src, scale, noise in SIGNALS)

    def lsb(self, name: str) -> float:
        """LSB (physical units per count) of output ``name``."""
        for n, _, scale, _ in SIGNALS:
            if n == name:
                return getattr(self.scales, scale)
        raise KeyError(name)

    def measure(self, truth: Truth) -> dict[str, int]:
        """Raw integer outputs, one per :data:`SIGNALS` name."""
        out = {}
        c_bn = truth.c_bn
        for name, attr, row, col, lsb, noise, modulus in self._plan:
            value = c_bn[row][col] if attr is None else getattr(truth, attr)
            if self.noise:
                sd = value * self.sigma.qbar_frac if noise is None else getattr(self.sigma, noise)
                value += float(self._rng.normal(0.0, abs(sd)))
            raw = round(value / lsb)
            out[name] = raw % modulus if modulus else max(-_I32 - 1, min(_I32, raw))
        return out

    def decode(self, raw: dict[str, int]) -> dict[str, float]:
        """Physical values of raw outputs (value = raw x LSB)."""
        return {name: raw[name] * self.lsb(name) for name in raw}
