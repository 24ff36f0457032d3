"""Files of the .npz format (lspi 0.1's save, still read by load()) that are valid .npz but hold an
inconsistent agent are refused by load() with a ValueError naming what is wrong (issue 8, item 1),
and the _core entry points that once crashed on wrong sizes refuse them. (The policy file format of
today's save has its own tests, test_agent_file.py.) The crash reproductions run in a subprocess, so that a regression fails the test instead
of killing the test run."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import lspi
from lspi.agents import _digest

SIGMA = [0.2, 50.0]


def legacy_save(agent, path) -> None:
    """An agent file as lspi 0.1's save wrote it: the arrays and a JSON meta record in an .npz."""
    state = agent.__getstate__()
    meta = json.dumps({"format": state["format"], "class": state["class"], "config": state["config"],
                       "history": state["history"], "sha256": _digest(state["arrays"])})
    with open(path, "wb") as handle:
        np.savez(handle, meta=np.asarray(meta), **state["arrays"])


def feed(agent, n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(n):
        s = rng.uniform([-np.pi, -47], [np.pi, 47])
        agent.update(s, agent.act(s, 0.5), -0.01 * float(s @ s), s + rng.normal(0, [0.1, 1.0]), False)


def rewrite(path, checksum: bool = True, **changes) -> None:
    """Writes the agent file at `path` back with some of its arrays replaced, and (by default) a
    matching checksum: the file a buggy writer would make, so that the checks behind the checksum
    are what refuses it."""
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    arrays.update(changes)
    if checksum:
        meta = json.loads(str(arrays["meta"]))
        meta["sha256"] = _digest({k: np.asarray(v) for k, v in arrays.items() if k != "meta"})
        arrays["meta"] = np.asarray(json.dumps(meta))
    np.savez(path, **arrays)


def run_isolated(code: str) -> subprocess.CompletedProcess:
    here = os.path.dirname(os.path.abspath(__file__))  # the isolated code may import this module
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                          timeout=120, env={**os.environ, "PYTHONPATH": here})


def test_stacked_dictionary_is_refused_not_a_heap_overflow(tmp_path):
    """The review's reproduction: AOLSPI, 300 transitions, the file's dictionary stacked on itself.
    It loaded (|D| doubled) and a few updates later the process aborted in product_features."""
    path = tmp_path / "agent.npz"
    result = run_isolated(f"""
        import numpy as np, lspi
        agent = lspi.Aolspi({SIGMA}, action_range=(-3, 3), M=2, seed=1)
        rng = np.random.default_rng(0)
        for _ in range(300):
            s = rng.uniform([-np.pi, -47], [np.pi, 47])
            agent.update(s, agent.act(s, 0.5), -0.01 * float(s @ s), s + rng.normal(0, [0.1, 1.0]), False)
        from test_corrupt_files import legacy_save
        legacy_save(agent, {str(path)!r})
        with np.load({str(path)!r}) as data:
            arrays = {{k: data[k] for k in data.files}}
        arrays["dictionary"] = np.vstack([arrays["dictionary"], arrays["dictionary"]])
        np.savez({str(path)!r}, **arrays)
        try:
            loaded = lspi.load({str(path)!r})
        except ValueError as error:
            print("refused:", error)
        else:
            for _ in range(5):
                s = rng.uniform([-np.pi, -47], [np.pi, 47])
                loaded.update(s, 0.0, 0.0, s, False)
            print("accepted")
    """)
    assert result.returncode == 0, result.stderr[-2000:]
    assert "refused:" in result.stdout, result.stdout  # by the checksum, and behind it by the size of A


def test_ald_admits_with_too_many_similarities_is_refused_not_a_segfault():
    result = run_isolated("""
        import numpy as np
        from lspi import _core
        rule = _core.make_sparsification_rule("ald", 0.5)
        try:
            rule.admits(np.ones(3))
        except ValueError as error:
            print("refused:", error)
        try:
            rule.added(np.ones(0))
        except ValueError as error:
            print("refused:", error)
    """)
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.count("refused:") == 2 and "similarities" in result.stdout, result.stdout


@pytest.mark.parametrize("kind", ["aolspi", "olspi"])
def test_a_system_of_the_wrong_size_is_refused(kind, tmp_path):
    """OLSPI once accepted a mismatched A silently (and q returned garbage)."""
    agent = (lspi.Aolspi(SIGMA, action_range=(-3, 3), M=2) if kind == "aolspi"
             else lspi.Olspi(SIGMA, grid=([-np.pi, -47], [np.pi, 47], [4, 4]), action_range=(-3, 3), M=2))
    feed(agent, 100, 1)
    path = tmp_path / "agent.npz"
    legacy_save(agent, path)
    n = agent.feature_count
    rewrite(path, A=np.eye(n + 3), b=np.zeros(n + 3), theta=np.zeros(n + 3))
    with pytest.raises(ValueError, match=rf"A: expected a {n} x {n} matrix"):
        lspi.load(path)


@pytest.mark.parametrize("change,argument", [
    (lambda a: {"b": a["b"][:-1]}, "b"),
    (lambda a: {"theta": np.r_[a["theta"], 0.0]}, "theta"),
    (lambda a: {"steps": np.asarray(-4)}, "steps"),
    (lambda a: {"rng_state": np.zeros(4, dtype=np.uint64)}, "rng_state"),
    (lambda a: {"A": np.full_like(a["A"], np.nan)}, "finite"),
    (lambda a: {"dictionary": a["dictionary"][:, :1]}, "dictionary"),
    (lambda a: {"dictionary": a["dictionary"][:-2]}, "A: expected"),  # |D| P no longer matches A
    # The hostile review found these converted silently: a wrapped RNG state, 3.7 steps as 3, an
    # imaginary part dropped, a step counter that overflows on the next update.
    (lambda a: {"rng_state": np.array([-1, -2, -3, -4])}, "rng_state"),
    (lambda a: {"rng_state": a["rng_state"].astype(np.float64)}, "rng_state"),
    (lambda a: {"steps": np.asarray(3.7)}, "steps"),
    (lambda a: {"b": a["b"].astype(np.complex128)}, "b"),
    (lambda a: {"steps": np.asarray(2**63 - 1)}, "steps"),
    (lambda a: {"extra": np.zeros(2)}, "unexpected extra"),
])
def test_inconsistent_files_are_refused_with_the_reason(change, argument, tmp_path):
    agent = lspi.Aolspi(SIGMA, action_range=(-3, 3), M=2)
    feed(agent, 200, 2)
    path = tmp_path / "agent.npz"
    legacy_save(agent, path)
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    rewrite(path, **change(arrays))
    with pytest.raises(ValueError, match="not a valid lspi agent file") as error:
        lspi.load(path)
    assert argument in str(error.value)


def test_a_sherman_morrison_file_with_a_bad_pending_term_is_refused(tmp_path):
    agent = lspi.Aolspi(SIGMA, action_range=(-3, 3), M=2, solver="sherman-morrison")
    feed(agent, 100, 3)
    path = tmp_path / "agent.npz"
    legacy_save(agent, path)
    rewrite(path, sm_d=np.asarray(0.0), sm_pending=np.asarray(True))
    with pytest.raises(ValueError, match="pending"):
        lspi.load(path)
    legacy_save(agent, path)
    rewrite(path, sm_z=np.zeros(3), sm_pending=np.asarray(True))
    with pytest.raises(ValueError, match="pending z"):
        lspi.load(path)


def test_a_refused_restore_changes_nothing():
    """_core level: a restore with the wrong size leaves the agent exactly as it was."""
    agent = lspi.Aolspi(SIGMA, action_range=(-3, 3), M=2)
    feed(agent, 150, 4)
    core = agent._agent
    before = (core.A, core.b, core.theta, core.steps, core.dictionary)
    n = core.feature_count
    with pytest.raises(ValueError, match="A: expected"):
        core.restore_system(np.eye(n - 3), np.zeros(n - 3), np.zeros(n - 3), 1)
    with pytest.raises(ValueError, match="dictionary"):
        core.restore_dictionary(core.dictionary[:, :1])
    for x, y in zip(before, (core.A, core.b, core.theta, core.steps, core.dictionary)):
        np.testing.assert_array_equal(x, y)


def test_update_batch_is_refused_whole_for_one_bad_row():
    """Issue 8, item 4: a bad action in row 3 raised after 3 updates had been applied."""
    agent = lspi.Aolspi(SIGMA, action_range=(-3, 3), M=2)
    rng = np.random.default_rng(5)
    states = rng.uniform([-np.pi, -47], [np.pi, 47], size=(6, 2))
    actions = np.zeros(6)
    actions[3] = 9.0
    with pytest.raises(ValueError, match="row 3"):
        agent._agent.update_batch(states, actions, np.ones(6), states, [False] * 6)
    assert agent.steps == 0 and agent.dictionary_size == 0
    actions[3] = 1.0
    agent._agent.update_batch(states, actions, np.ones(6), states, [False] * 6)
    assert agent.steps == 6


def test_arrays_changed_after_the_save_are_refused_by_the_checksum(tmp_path):
    """Values that pass every other check (a negated A_diagonal, a scaled b) are caught by the
    SHA-256 written with the arrays; a file without a checksum (earlier versions) still loads."""
    agent = lspi.Aolspi(SIGMA, action_range=(-3, 3), M=2, solver="sherman-morrison")
    feed(agent, 100, 6)
    path = tmp_path / "agent.npz"
    legacy_save(agent, path)
    with np.load(path) as data:
        diagonal, b = data["A_diagonal"], data["b"]
    rewrite(path, checksum=False, A_diagonal=-diagonal)
    with pytest.raises(ValueError, match="checksum"):
        lspi.load(path)
    legacy_save(agent, path)
    rewrite(path, checksum=False, b=2 * b)
    with pytest.raises(ValueError, match="checksum"):
        lspi.load(path)
    legacy_save(agent, path)
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    meta = json.loads(str(arrays["meta"]))
    del meta["sha256"]
    arrays["meta"] = np.asarray(json.dumps(meta))
    np.savez(path, **arrays)
    np.testing.assert_array_equal(lspi.load(path).theta, agent.theta)


def test_missing_config_keys_and_bad_history_are_refused(tmp_path):
    agent = lspi.Aolspi(SIGMA, action_range=(-3, 3), M=2, gamma=0.5, sparsification="babel", mu0=0.3)
    feed(agent, 30, 8)
    path = tmp_path / "agent.npz"
    for edit, argument in ((lambda m: m["config"].pop("gamma"), "missing gamma"),
                           (lambda m: m.__setitem__("history", "abc"), "history")):
        legacy_save(agent, path)
        with np.load(path) as data:
            arrays = {k: data[k] for k in data.files}
        meta = json.loads(str(arrays["meta"]))
        edit(meta)
        arrays["meta"] = np.asarray(json.dumps(meta))
        np.savez(path, **arrays)
        with pytest.raises(ValueError, match=argument):
            lspi.load(path)
