"""The coefficient tables of an app's flight image, at design time: generate, check, per run.

Each app with designed controllers has ``tools.<app>.design`` with ``DESIGN_PARAMS`` (the fsw
parameter ids its tables depend on, ``apply=DESIGN`` in the app's PARAMS) and
``generate(design) -> str`` (the text of ``fsw/apps/<app>/coefficients.py``). A run whose
design parameters differ from the checked-in tables' gets tables designed for it, written
into its run directory and handed to the fsw process (``--coefficients``).
"""

from __future__ import annotations

import importlib
import importlib.util
from pathlib import Path
from types import ModuleType

ROOT = Path(__file__).resolve().parent.parent


def design_module(app: str) -> ModuleType | None:
    """``tools.<app>.design`` when the app has designed tables, else None."""
    name = f"tools.{app}.design"
    if importlib.util.find_spec(f"tools.{app}") is None or importlib.util.find_spec(name) is None:
        return None
    module = importlib.import_module(name)
    return module if hasattr(module, "generate") else None


def checked_in_path(app: str) -> Path:
    return ROOT / "fsw" / "apps" / app / "coefficients.py"


def _needs_design(app: str, fsw_params: dict[str, float]):
    """(design module, design values) when the checked-in tables do not fit, else (None, None)."""
    design = design_module(app)
    if design is None:
        return None, None
    from fsw.main import load_coefficients
    wanted = {k: float(fsw_params[k]) for k in design.DESIGN_PARAMS}
    if load_coefficients(app).DESIGN == wanted:
        return None, None
    return design, wanted


def for_run(app: str, fsw_params: dict[str, float], out_dir: Path) -> Path | None:
    """Tables for a run: None when the checked-in ones were made for ``fsw_params``' design
    values, else the path of tables designed for them (written into ``out_dir``)."""
    design, wanted = _needs_design(app, fsw_params)
    if design is None:
        return None
    path = out_dir / "coefficients.py"
    path.write_text(design.generate(wanted))
    return path


def module_for(app: str, fsw_params: dict[str, float]) -> ModuleType | None:
    """As :func:`for_run`, for a run in this process: the tables as a module (None: the
    checked-in ones fit)."""
    design, wanted = _needs_design(app, fsw_params)
    if design is None:
        return None
    module = ModuleType(f"fsw_coefficients_{app}_run")
    exec(compile(design.generate(wanted), f"<{app} coefficients for this run>", "exec"), module.__dict__)
    return module
