"""The plants of the paper's section 4 as FMI 2.0 co-simulation FMUs, and the harness that runs them.

The FMUs are built from ``plants/`` in the source tree and installed into the ``fmus`` folder of
this package:

``dc_motor_pendulum``
    DC-motor inverted pendulum (eq. (36)); input ``u`` (V, saturated to [-3, 3]), outputs
    ``alpha`` (wrapped to [-pi, pi)) and ``alpha_dot`` (clipped to [-15 pi, 15 pi]); initial state
    from the parameters ``alpha0``, ``alpha_dot0``; step 0.005 s.
``car_on_hill``
    Car on the hill (section 4.1); input ``u`` (N, saturated to [-4, 4]), outputs ``p``, ``p_dot``;
    initial state from ``p0``, ``p_dot0``; step 0.1 s in 10 RK4 sub-steps.
``cart_pole``
    Cart-pole with the constants of the PILCO study (Deisenroth and Rasmussen 2011); input ``u``
    (N, saturated to [-10, 10]), outputs ``x``, ``x_dot``, ``theta`` (0 upright, wrapped to
    [-pi, pi)), ``theta_dot``; initial state from ``x0``, ``x_dot0``, ``theta0``, ``theta_dot0``;
    step 0.1 s in 10 RK4 sub-steps.
``two_link_arm``
    Two-link planar manipulator after Busoniu et al. (2010), horizontal plane; two inputs ``tau1``,
    ``tau2`` (N m, saturated to [-1.5, 1.5] and [-1, 1]), outputs ``alpha1``, ``alpha1_dot``,
    ``alpha2``, ``alpha2_dot`` (angles wrapped to [-pi, pi), velocities clipped to [-2 pi, 2 pi]);
    initial state from ``alpha1_0``, ``alpha1_dot0``, ``alpha2_0``, ``alpha2_dot0``; step 0.05 s in
    10 RK4 sub-steps. See ``docs/two_link_arm.md`` for the constants' sources.

Rewards, termination and initial-state distributions are the tasks' business, not the FMUs'.

>>> from lspi.plants import FmuPlant, path
>>> with FmuPlant(path("dc_motor_pendulum")) as pendulum:      # doctest: +SKIP
...     pendulum.reset({"alpha0": -3.14159, "alpha_dot0": 0.0})
...     pendulum.step(3.0)
"""

from __future__ import annotations

import pathlib
from typing import TYPE_CHECKING, Any, Tuple

from .errors import PlantError, PlantNotFoundError, PlantValueError

if TYPE_CHECKING:  # pragma: no cover
    from .fmu import FmuPlant

__all__ = ["FmuPlant", "PlantError", "PlantNotFoundError", "PlantValueError", "NAMES", "path"]

#: Names of the FMUs that ship with lspi.
NAMES: Tuple[str, ...] = ("dc_motor_pendulum", "car_on_hill", "cart_pole", "two_link_arm")

_FMU_DIR = pathlib.Path(__file__).resolve().parent / "fmus"


def path(name: str) -> pathlib.Path:
    """Path of the installed FMU ``name``.

    Parameters
    ----------
    name : str
        One of :data:`NAMES` (``"dc_motor_pendulum"``, ``"car_on_hill"``, ``"cart_pole"``,
        ``"two_link_arm"``).

    Returns
    -------
    pathlib.Path
        ``<package>/fmus/<name>.fmu``.

    Raises
    ------
    PlantValueError
        ``name`` is not one of the known plants (the message lists them).
    PlantNotFoundError
        The plant is known but its ``.fmu`` is not installed (the package was built without the
        plants, e.g. without fmpy at build time).
    """
    if name not in NAMES:
        raise PlantValueError(f"unknown plant {name!r}; known plants: {', '.join(NAMES)}")
    fmu = _FMU_DIR / f"{name}.fmu"
    if not fmu.is_file():
        present = sorted(p.stem for p in _FMU_DIR.glob("*.fmu"))
        raise PlantNotFoundError(
            f"the FMU of plant {name!r} is not installed at {fmu} (known plants: {', '.join(NAMES)}; "
            f"installed: {', '.join(present) or 'none'}). Build the package with the plants "
            "(LSPI_BUILD_PLANTS=ON, fmpy installed at build time)."
        )
    return fmu


def __getattr__(attr: str) -> Any:
    # the harness imports fmpy (slow); load it only when it is used
    if attr == "FmuPlant":
        from . import fmu

        return fmu.FmuPlant
    raise AttributeError(f"module {__name__!r} has no attribute {attr!r}")
