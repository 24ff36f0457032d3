"""The two-link arm's reference scores (docs/two_link_arm.md): the zero-torque policy, the
computed-torque PD reference, and the gain sweep the reference's gains were chosen from.

    PYTHONPATH=<site> python3 examples/python/two_link_arm_scores.py [--backend native|fmpy]

Scores are the task's (lspi._core.TwoLinkArmTask): the mean over its 15 rest starts of the return
discounted by 0.98 over 100 steps of 0.05 s, exactly as :func:`lspi.two_link_arm.score_policy`
scores any state feedback.
"""

from __future__ import annotations

import argparse

from lspi import two_link_arm as arm

#: The grid the reference's gains are chosen from: KP = wn^2, KD = 2 zeta wn.
DAMPINGS = (0.7, 1.0, 1.5)
FREQUENCIES = (1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 8.0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backend", choices=("native", "fmpy"), default="native")
    args = parser.parse_args()
    env = arm.make_arm_environment(args.backend)
    zero = arm.score_policy(env, arm.zero_torque)
    print(f"zero-torque score: {zero:.4f}")
    print("| zeta \\ wn [rad/s] | " + " | ".join(f"{w:g}" for w in FREQUENCIES) + " |")
    print("|---|" + "---|" * len(FREQUENCIES))
    best = (-float("inf"), 0.0, 0.0)
    for zeta in DAMPINGS:
        cells = []
        for wn in FREQUENCIES:
            kp, kd = wn * wn, 2.0 * zeta * wn
            s = arm.score_policy(env, arm.computed_torque_pd(kp, kd))
            best = max(best, (s, kp, kd))
            cells.append(f"{s:.2f}")
        print(f"| {zeta:g} | " + " | ".join(cells) + " |")
    print(f"best of the grid: KP = {best[1]:g}, KD = {best[2]:g}, score {best[0]:.4f}")
    reference = arm.score_policy(env, arm.computed_torque_pd())
    print(f"reference (KP = {arm.KP:g}, KD = {arm.KD:g}): {reference:.4f}")
    print(f"normalised score of the reference: {arm.normalised_score(reference, zero, reference):.1f}, "
          f"of zero torque: {arm.normalised_score(zero, zero, reference):.1f}")


if __name__ == "__main__":
    main()
