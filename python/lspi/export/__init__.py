"""From Python to the controller: the learnt greedy policy as dependency-free C
(:func:`export_c`). The policy file itself (``agent.save``) is read by the C++ library
(``lspi::load``); see docs/file_format.md."""

from .c_source import export_c

__all__ = ["export_c"]
