"""The gains the spin fsw flies, read back from the integer tables it loads (not a fresh design).

A run's fsw builds its laws from one coefficient module: the checked-in
``fsw.apps.spin.coefficients`` when its ``DESIGN`` fits the run's design parameters, else tables
generated for the run (:func:`tools.coefficients.module_for`, the choice both the in-process and
the two-process bench make). The app reports the tables it built with (``fsw_stats.json``
``app.gains``: name -> ``[value, frac]``); :func:`flown_gains` turns those back into real gains
(``value * 2**-frac``; the integrator gains per tick divided by the tick), the gains the LTI
prediction of a run must use.
"""

from __future__ import annotations

from fsw.apps.spin import app as spin_app
from fsw.apps.spin.laws import GAIN_NAMES
from plant_sim.spin.params import DT_S
from tools.spin.gains import Gains


def loaded_tables(settings: dict):
    """The coefficient module the fsw loads for a run with these scenario settings."""
    from fsw.main import load_coefficients
    from tools.coefficients import module_for

    params = {pid: settings[key] for key, pid in spin_app.SCENARIO_KEYS.items() if key in settings}
    return module_for(spin_app.APP, params) or load_coefficients(spin_app.APP)


def gains_of_tables(tables: dict[str, tuple[int, int]], dt_s: float = DT_S) -> Gains:
    """Real gains of integer tables ``name -> (value, frac)`` (see :data:`fsw.apps.spin.laws.GAIN_NAMES`)."""
    r = {name: tables[name][0] * 2.0 ** -tables[name][1] for name in GAIN_NAMES}
    return Gains(r["TWO_LOOP_K_A"], r["TWO_LOOP_K_Q"], r["TWO_LOOP_K_SS"], r["THREE_LOOP_K_IA_T"] / dt_s,
                 r["THREE_LOOP_K_THETA_T"] / dt_s, r["THREE_LOOP_K_Q"], r["THREE_LOOP_K_SS"], source="flown")


def flown_gains(settings: dict, fsw_stats: dict | None = None) -> Gains:
    """The gains a run's fsw flew: those it reported (``fsw_stats.json``, as :mod:`fsw.main`
    writes it: ``fsw_stats["app"]["gains"]``), else those of the tables it loads for
    ``settings`` (:func:`loaded_tables`)."""
    reported = (fsw_stats or {}).get("app", {}).get("gains")
    if reported:
        return gains_of_tables({k: tuple(v) for k, v in reported.items()})
    module = loaded_tables(settings)
    return gains_of_tables({name: getattr(module, name) for name in GAIN_NAMES})
