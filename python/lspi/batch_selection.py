"""Basis selection for the batch learners: several candidate learners (other kernel widths, grids
or ``beta``) learn from the same data, each keeps its best iterate by the validation score
(:meth:`lspi.Lspi.learn` with ``validation=``), and the candidate whose kept iterate scores best
on the same validation starts is the result.

Why: LSPI's iterates depend sharply on the basis. On the car on the hill from 2 x 10^4 uniformly
drawn transitions, one width pair gives near-optimal iterates on most datasets and its neighbours
on others (docs/results.md, issue 16); with the validation starts apart from the score's S_0, the
choice is made without looking at S_0. Not in Lagoudakis and Parr's LSPI (nor in the paper): an
option beside it that only chooses among what the unchanged algorithm learns.
"""

from __future__ import annotations

from typing import Any, Dict, List, Sequence

from .batch import _BatchAgent
from .dataset import TransitionDataset

__all__ = ["select_learner"]


def select_learner(candidates: Sequence[_BatchAgent], data: TransitionDataset, validation: Any) -> _BatchAgent:
    """Learn a copy of every candidate on ``data`` with policy selection by ``validation`` and
    return the copy whose selected iterate has the best validation score (the first of equals).

    The candidates are templates: each is copied from its configuration (``type(c)(**c.config)``)
    and the copies learn, so a candidate is never changed, whether the selection succeeds or
    fails part-way (an error, an interrupt); an error names the candidate.

    Parameters
    ----------
    candidates : sequence of lspi.Lspi or lspi.Klspi
        The learners to choose among (trained or not), at least one.
    data : lspi.TransitionDataset
        The logged transitions, the same for every candidate.
    validation : lspi.Validation
        The validation starts, horizon and discount (apart from the score's S_0).

    Returns
    -------
    lspi.Lspi or lspi.Klspi
        A new learner, trained: the chosen candidate's copy. Its ``basis_selection`` attribute
        lists, per candidate in order, ``{"candidate": i, "config": ..., "selected": k,
        "validation": score, "chosen": bool}``.
    """
    templates = list(candidates)
    if not templates:
        raise ValueError("candidates: expected at least one lspi.Lspi or lspi.Klspi")
    for i, learner in enumerate(templates):
        if not isinstance(learner, _BatchAgent):
            raise ValueError(f"candidates[{i}]: expected an lspi.Lspi or lspi.Klspi, got {type(learner).__name__}")
    if validation is None:
        raise ValueError("validation: expected an lspi.Validation (basis selection scores on its starts)")
    copies = [type(learner)(**learner.config) for learner in templates]
    records: List[Dict[str, Any]] = []
    for i, learner in enumerate(copies):
        try:
            learner.learn(data, validation=validation)
        except ValueError as error:
            raise ValueError(f"candidates[{i}]: {error}") from error
        assert learner.selected is not None  # learn() succeeded
        kept = learner.history[learner.selected - 1]
        records.append({"candidate": i, "config": learner.config, "selected": learner.selected,
                        "validation": float(kept["validation"]), "chosen": False})
    best = max(range(len(copies)), key=lambda i: (records[i]["validation"], -i))  # first of equals
    records[best]["chosen"] = True
    chosen = copies[best]
    chosen.basis_selection = records
    return chosen
