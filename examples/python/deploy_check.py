"""Learns the pendulum in Python, saves the policy, and checks the C++ programs on that file
(scripts/test.sh runs this):

- deploy_policy runs it greedily on the pendulum FMU through the native host: C++ must print the
  score (37) Python computed;
- policy_check computes the greedy actions of 10^4 states and learns from 500 transitions: the
  actions and the resulting theta must equal Python's bit for bit.

    python examples/python/deploy_check.py build/cpp-example
"""

from __future__ import annotations

import re
import subprocess

import numpy as np
import sys
import tempfile
from pathlib import Path

import fmpy

import lspi
from lspi import plants, tasks


def main(folder: str) -> int:
    env = tasks.make_environment("pendulum_swingup")
    agent = lspi.Aolspi.from_env(env, width=0.1, seed=1, solver="sherman-morrison")
    agent.learn(env, 30, 150)
    python_score = tasks.score(agent, env)
    rng = np.random.default_rng(7)
    states = rng.uniform([-np.pi, -47], [np.pi, 47], size=(10_000, 2))
    s, s2 = rng.uniform([-np.pi, -47], [np.pi, 47], size=(2, 500, 2))
    transitions = np.column_stack([s, rng.uniform(-3, 3, 500), -np.sum(s * s, axis=1), s2, np.zeros(500)])
    with tempfile.TemporaryDirectory() as tmp:
        policy = Path(tmp) / "pendulum.lspi"
        agent.save(policy)
        fmu_dir = Path(tmp) / "fmu"
        fmpy.extract(str(plants.path("dc_motor_pendulum")), str(fmu_dir))
        out = subprocess.run([str(Path(folder) / "deploy_policy"), str(policy), str(fmu_dir)], capture_output=True,
                             text=True, check=True).stdout
        states.astype("<f8").tofile(Path(tmp) / "states.bin")
        transitions.astype("<f8").tofile(Path(tmp) / "transitions.bin")
        subprocess.run([str(Path(folder) / "policy_check"), str(policy), str(Path(tmp) / "states.bin"),
                        str(Path(tmp) / "transitions.bin"), str(Path(tmp) / "out.bin")], check=True)
        cpp = np.fromfile(Path(tmp) / "out.bin", dtype="<f8")
    print(out, end="")
    match = re.search(r"score \(37\): (\S+)", out)
    cpp_score = float(match.group(1)) if match else float("nan")
    print(f"Python score (37): {python_score:.12g}")
    failures = []
    if not abs(cpp_score - python_score) <= 1e-9 * abs(python_score):
        failures.append("the C++ score differs from Python's")
    python_actions = np.array([agent.greedy(x) for x in states])
    for row in transitions:
        agent.update(row[:2], row[2], row[3], row[4:6], bool(row[6]))
    if not np.array_equal(cpp[: len(states)], python_actions):
        failures.append(f"{int(np.sum(cpp[:len(states)] != python_actions))} of 10^4 greedy actions differ")
    if not np.array_equal(cpp[len(states):], agent.theta):
        failures.append("theta after the same 500 transitions differs")
    if failures:
        print("deploy_check: " + "; ".join(failures), file=sys.stderr)
        return 1
    print("C++ and Python: the same score, bit-identical greedy actions on 10^4 states and theta after 500 updates")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
