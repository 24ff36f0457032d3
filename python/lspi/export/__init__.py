"""From Python to the controller: the learnt greedy policy as dependency-free C
(:func:`export_c`) or as an FMI 2.0 co-simulation controller FMU (:func:`export_fmu`). The policy
file itself (``agent.save``) is read by the C++ library (``lspi::load``; docs/file_format.md)."""

from .c_source import export_c
from .fmu import export_fmu

__all__ = ["export_c", "export_fmu"]
