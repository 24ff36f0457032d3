"""Learns the pendulum in Python, saves the policy, runs the C++ deploy example on it, and checks
that C++ prints the score (37) Python computed (scripts/test.sh runs this).

    python examples/python/deploy_check.py build/cpp-example/deploy_policy
"""

from __future__ import annotations

import re
import subprocess
import sys
import tempfile
from pathlib import Path

import fmpy

import lspi
from lspi import plants, tasks


def main(binary: str) -> int:
    env = tasks.make_environment("pendulum_swingup")
    agent = lspi.Aolspi.from_env(env, width=0.1, seed=1, solver="sherman-morrison")
    agent.learn(env, 30, 150)
    python_score = tasks.score(agent, env)
    with tempfile.TemporaryDirectory() as tmp:
        policy = Path(tmp) / "pendulum.lspi"
        agent.save(policy)
        fmu_dir = Path(tmp) / "fmu"
        fmpy.extract(str(plants.path("dc_motor_pendulum")), str(fmu_dir))
        out = subprocess.run([binary, str(policy), str(fmu_dir)], capture_output=True, text=True, check=True).stdout
    print(out, end="")
    match = re.search(r"score \(37\): (\S+)", out)
    cpp_score = float(match.group(1)) if match else float("nan")
    print(f"Python score (37): {python_score:.12g}")
    if not abs(cpp_score - python_score) <= 1e-9 * abs(python_score):
        print("deploy_check: the C++ score differs from Python's", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
