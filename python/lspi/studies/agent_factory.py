"""The agent of a study variant: the one place where a variant's parameters become an lspi agent.

Its own module so that both the configuration (which builds each variant once to validate it) and
the runner use it without importing each other.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # only for the annotation: config imports this module
    from .config import Variant

__all__ = ["make_agent"]


def make_agent(variant: Variant, seed: int) -> Any:
    """The agent of ``variant`` (an :class:`lspi.Olspi`, :class:`lspi.Oklspi` or :class:`lspi.Aolspi`)."""
    import lspi

    p = dict(variant.params)
    if "action_range" in p:
        p["action_range"] = tuple(p["action_range"])
    if variant.agent == "olspi":
        grid = p.pop("grid", None)
        if grid is not None:
            p["grid"] = (grid["low"], grid["high"], grid["counts"])
        return lspi.Olspi(seed=int(seed), **p)
    if variant.agent == "oklspi":
        return lspi.Oklspi(seed=int(seed), **p)
    if variant.agent == "aolspi":
        return lspi.Aolspi(seed=int(seed), **p)
    raise ValueError(f"agent: expected 'olspi', 'oklspi' or 'aolspi', got {variant.agent!r}")
