"""The paper's figures, drawn from a study folder's saved results (matplotlib, Agg, PNG and PDF).

Everything here reads files only (``manifest.json``, ``trials.csv``, the run files' artifacts,
``reference.json``, ``extrapolation.csv``), so ``lspi plot DIR`` redraws a finished or copied study
without running anything. The style follows the paper's: the mean over runs as a thick line and its
95 % confidence interval as a shaded band (Student t with runs - 1 degrees of freedom by default,
``[figures] ci = "normal"`` for 1.96 standard errors).

=============== ====================================================================================
study           figures
=============== ====================================================================================
pendulum        fig6_score (score (37) per trial, with the DP references), fig4_dictionary_size
                (distribution of AOLSPI's final |D|), fig5_basis_placement (OLSPI grid, coherence and
                Babel dictionaries of run 1)
car-on-hill     fig3_score (score (35) per trial)
sparsification  fig2_sparsification ((a) |D| per trial, (b) execution time per trial, (c) total
                execution time against mean |D|)
trust-radius    fig7_trust_radius (score (37) per trial for each p_e)
extrapolation   fig8_extrapolation (leave-one-out estimates of diag(A) and b against their values)
=============== ====================================================================================
"""

from __future__ import annotations

import json
import math
import os
import pathlib
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import results

__all__ = ["plot_study", "learning_curves"]

PathLike = Union[str, "os.PathLike[str]"]

_SCORE_LABEL = {"pendulum_swingup": "score $\\bar G_u$ (37)", "car_on_hill": "score $\\bar G$ (35)"}
_COLORS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:gray",
           "tab:olive", "tab:cyan"]


def _figure(ncols: int = 1, nrows: int = 1, size: Tuple[float, float] = (6.4, 4.2)) -> Tuple[Any, Any]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes


def _save(fig: Any, folder: pathlib.Path, name: str, settings: Mapping[str, Any]) -> List[str]:
    folder.mkdir(parents=True, exist_ok=True)
    files = []
    for fmt in settings.get("formats", ["png", "pdf"]):
        path = folder / f"{name}.{fmt}"
        tmp = folder / f".{name}.tmp.{fmt}"
        fig.savefig(tmp, dpi=settings.get("dpi", 150), format=fmt)
        tmp.replace(path)
        files.append(str(path))
    return files


def learning_curves(table: Mapping[str, np.ndarray], label: str, column: str = "score",
                    ci: str = "t") -> Tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """(trials, mean, CI half-width, runs) of ``column`` over the runs of variant ``label``.

    Trials where no run has a value (not evaluated) are left out.
    """
    mask = table["algorithm"] == label
    runs = np.unique(table["run"][mask])
    trials = np.unique(table["trial"][mask])
    values = np.full((runs.size, trials.size), np.nan)
    run_index = {r: i for i, r in enumerate(runs)}
    trial_index = {t: i for i, t in enumerate(trials)}
    for r, t, v in zip(table["run"][mask], table["trial"][mask], table[column][mask]):
        values[run_index[r], trial_index[t]] = v
    keep = ~np.all(np.isnan(values), axis=0)
    mean, half = [], []
    for j in np.flatnonzero(keep):
        m, h = results.mean_ci(values[:, j], ci)
        mean.append(m)
        half.append(h)
    if runs.size < 3:
        # With fewer than 3 runs a 95 % interval says nothing (Student t with 1 degree of freedom
        # spans thousands of score points and flattens the curves): draw the mean alone.
        half = [np.nan] * len(half)
    return trials[keep], np.asarray(mean), np.asarray(half), int(runs.size)


def _curve(ax: Any, x: np.ndarray, mean: np.ndarray, half: np.ndarray, color: str, label: str) -> None:
    ax.plot(x, mean, color=color, lw=2.0, label=label)
    if half.size and not np.all(np.isnan(half)):
        ax.fill_between(x, mean - half, mean + half, color=color, alpha=0.2, lw=0)


def _ci_note(ci: str) -> str:
    return "95% CI (Student t)" if ci == "t" else "95% CI (normal, 1.96 SE)"


def _score_figure(table: Mapping[str, np.ndarray], labels: Sequence[str], task: str, settings: Mapping[str, Any],
                  title: str, reference: Optional[Mapping[str, Any]] = None,
                  legend_labels: Optional[Mapping[str, str]] = None) -> Any:
    fig, axes = _figure(size=(7.0, 5.6))
    ax = axes[0][0]
    ci = settings.get("ci", "t")
    for i, label in enumerate(labels):
        x, mean, half, runs = learning_curves(table, label, "score", ci)
        if x.size == 0:
            continue
        name = (legend_labels or {}).get(label, label)
        _curve(ax, x, mean, half, _COLORS[i % len(_COLORS)], f"{name} ({runs} runs)")
    if reference:
        grid = "x".join(str(n) for n in reference.get("grid", []))
        k = len(reference.get("torques", []))
        if "score_finite_horizon" in reference:
            ax.axhline(reference["score_finite_horizon"], color="black", ls=":", lw=1.5,
                       label=f"DP optimum of (37), 50-step horizon ({grid} grid, {k} torques)")
        if "score_discounted" in reference:
            ax.axhline(reference["score_discounted"], color="black", ls="--", lw=1.5,
                       label=f"DP value iteration, $\\gamma$={reference.get('gamma', 0.99):g} ({grid}, {k} torques)")
    ax.set_xlabel("trial")
    ax.set_ylabel(_SCORE_LABEL.get(task, "score"))
    ax.set_title(f"{title}\nmean over runs, shaded: {_ci_note(ci)}", fontsize=9)
    ax.grid(True, alpha=0.3)
    fig.legend(fontsize=7, loc="outside lower center", ncols=2, frameon=False)
    return fig


# ------------------------------------------------------------------------------------- loading
def _load(out: pathlib.Path) -> Tuple[Dict[str, Any], Dict[str, np.ndarray]]:
    manifest_path = out / "manifest.json"
    if not manifest_path.is_file():
        raise ValueError(f"DIR: {out} holds no study results (no manifest.json); run `lspi study NAME --out {out}`")
    manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
    trials_path = out / "trials.csv"
    if not trials_path.is_file():
        raise ValueError(f"DIR: {out} has no trials.csv (the study did not finish); run the study again to complete it")
    return manifest, results.read_table(trials_path)


def _artifacts(out: pathlib.Path, slug: str, run: int = 1) -> Dict[str, Any]:
    path = out / "runs" / slug / f"run-{run}.json"
    if not path.is_file():
        return {}
    return json.loads(path.read_text(encoding="utf-8")).get("artifacts", {})


def _first_run(table: Mapping[str, np.ndarray], label: str) -> Optional[int]:
    runs = table["run"][table["algorithm"] == label]
    return int(runs.min()) if runs.size else None


# ------------------------------------------------------------------------------------ studies
def _pendulum(out: pathlib.Path, cfg: Mapping[str, Any], table: Mapping[str, np.ndarray],
              settings: Mapping[str, Any], folder: pathlib.Path) -> List[str]:
    variants = cfg["variants"]
    labels = [v["label"] for v in variants]
    ref_path = out / "reference.json"
    reference = json.loads(ref_path.read_text(encoding="utf-8")) if ref_path.is_file() else None
    files = _save(_score_figure(table, labels, cfg["task"], settings, "Fig. 6: learning curves on the pendulum",
                                reference), folder, "fig6_score", settings)

    # Fig. 4: distribution of the final |D| of the AOLSPI (coherence) variants.
    from matplotlib.ticker import MaxNLocator

    fig, axes = _figure()
    ax = axes[0][0]
    shown = 0
    for i, v in enumerate(variants):
        if v["agent"] != "aolspi" or v["params"].get("sparsification", "coherence") != "coherence":
            continue
        mask = table["algorithm"] == v["label"]
        if not mask.any():
            continue
        final = []
        for run in np.unique(table["run"][mask]):
            m = mask & (table["run"] == run)
            final.append(int(table["dictionary_size"][m][np.argmax(table["trial"][m])]))
        final_a = np.asarray(final)
        bins = np.arange(final_a.min() - 0.5, final_a.max() + 1.5, max(1, int(math.ceil((np.ptp(final_a) + 1) / 20))))
        ax.hist(final_a, bins=bins, color=_COLORS[i % len(_COLORS)], histtype="step", lw=2.0,
                label=f"{v['label']}: mean |D| = {final_a.mean():.2f} ({final_a.size} runs)")
        ax.axvline(final_a.mean(), color=_COLORS[i % len(_COLORS)], ls="--", lw=1.5)
        shown += 1
    if shown:
        trials = int(table["trial"].max())
        ax.set_xlabel(f"dictionary size |D| after trial {trials}")
        ax.set_ylabel("number of runs")
        ax.set_title("Fig. 4: distribution of the dictionary size built by AOLSPI\n(dashed: mean)", fontsize=9)
        ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        ax.grid(True, alpha=0.3)
        fig.legend(fontsize=7, loc="outside lower center", frameon=False)
        files += _save(fig, folder, "fig4_dictionary_size", settings)

    # Fig. 5: placement of the basis functions (run 1): OLSPI grid, coherence and Babel dictionaries.
    fig, axes = _figure(size=(6.4, 5.4))
    ax = axes[0][0]
    seen = set()
    # Markers by rule; colours by the variant's place in the config, as Fig. 4 and Fig. 6 give them,
    # so that an algorithm has one colour in every figure whatever lines a config adds.
    styles = {"olspi": dict(marker="x", s=40, lw=1.5),
              "coherence": dict(marker="o", facecolors="none", s=30, lw=1.2),
              "babel": dict(marker="^", s=22),
              "ald": dict(marker="s", facecolors="none", s=26, lw=1.2)}
    for index, v in enumerate(variants):
        kind = "olspi" if v["agent"] == "olspi" else v["params"].get("sparsification", "coherence")
        colour = _COLORS[index % len(_COLORS)]
        if v["agent"] == "oklspi" or kind in seen:
            continue
        run = _first_run(table, v["label"])
        if run is None:
            continue
        art = _artifacts(out, v["slug"], run)
        points = np.asarray(art.get("centers") or art.get("dictionary") or [], dtype=np.float64)
        if points.size == 0:
            continue
        seen.add(kind)
        style = dict(styles[kind], **({"edgecolors": colour} if "facecolors" in styles[kind] else {"color": colour}))
        ax.scatter(points[:, 0], points[:, 1], label=f"{v['label']} (|D| = {len(points)}, run {run})", **style)
    ax.set_xlim(-math.pi * 1.05, math.pi * 1.05)
    ax.set_ylim(-15 * math.pi * 1.05, 15 * math.pi * 1.05)
    ax.set_xlabel("angle $\\alpha$ (rad)")
    ax.set_ylabel("angular velocity $\\dot\\alpha$ (rad/s)")
    ax.set_title("Fig. 5: placement of the basis functions over $S_p$", fontsize=9)
    ax.grid(True, alpha=0.3)
    fig.legend(fontsize=7, loc="outside lower center", ncols=2, frameon=False)
    if seen:
        files += _save(fig, folder, "fig5_basis_placement", settings)
    return files


def _car(out: pathlib.Path, cfg: Mapping[str, Any], table: Mapping[str, np.ndarray], settings: Mapping[str, Any],
         folder: pathlib.Path) -> List[str]:
    labels = [v["label"] for v in cfg["variants"]]
    names = {v["label"]: f"{v['label']} ($\\mu_0$={v['params'].get('mu0', 0):g}, $p_e$={v['params'].get('p_e', 1):g})"
             for v in cfg["variants"]}
    fig = _score_figure(table, labels, cfg["task"], settings, "Fig. 3: OKLSPI on the car on the hill",
                        legend_labels=names)
    return _save(fig, folder, "fig3_score", settings)


def _trust_radius(out: pathlib.Path, cfg: Mapping[str, Any], table: Mapping[str, np.ndarray],
                  settings: Mapping[str, Any], folder: pathlib.Path) -> List[str]:
    labels = [v["label"] for v in cfg["variants"]]
    fig = _score_figure(table, labels, cfg["task"], settings, "Fig. 7: effect of the trust radius $p_e$ on AOLSPI")
    return _save(fig, folder, "fig7_trust_radius", settings)


def _sparsification(out: pathlib.Path, cfg: Mapping[str, Any], table: Mapping[str, np.ndarray],
                    settings: Mapping[str, Any], folder: pathlib.Path) -> List[str]:
    from matplotlib import colormaps
    from matplotlib.lines import Line2D

    variants = cfg["variants"]
    groups = list(dict.fromkeys(v["group"] for v in variants))
    maps = ["Reds", "Blues", "Greens", "Purples", "Oranges"]
    fig, axes = _figure(ncols=3, size=(13.0, 4.4))
    ax_d, ax_t, ax_total = axes[0]
    shown = _comparable_members(table, variants, groups)
    handles = []
    for g_index, group in enumerate(groups):
        members = [v for v in variants if v["group"] == group]
        cmap = colormaps[maps[g_index % len(maps)]]
        totals, means = [], []
        for m_index, v in enumerate(members):
            color = cmap(0.35 + 0.6 * (m_index / max(1, len(members) - 1)))
            mask = table["algorithm"] == v["label"]
            for run in np.unique(table["run"][mask]):
                m = mask & (table["run"] == run)
                order = np.argsort(table["trial"][m])
                trial = table["trial"][m][order]
                if v["label"] in shown:
                    ax_d.plot(trial, table["dictionary_size"][m][order], color=color, lw=1.2)
                    ax_t.plot(trial, table["learn_seconds"][m][order] * 1e3, color=color, lw=1.0)
                totals.append(float(np.sum(table["learn_seconds"][m])))
                means.append(float(np.mean(table["dictionary_size"][m])))
        marker = "o" if g_index == 0 else "s" if g_index == 1 else "^"
        ax_total.scatter(means, totals, color=cmap(0.75), marker=marker, s=28, label=group, edgecolors="black",
                         linewidths=0.4)
        threshold = "$\\delta_0$" if members and members[0]["params"].get("sparsification") == "ald" else "$\\mu_0$"
        values = [v["params"].get("mu0") for v in members]
        handles.append(Line2D([], [], color=cmap(0.75), lw=2,
                              label=f"{group}: {threshold} in [{min(values):.3g}, {max(values):.3g}], "
                                    f"{len(members)} values (darker = larger)"))
    ax_d.set_xlabel("trial")
    ax_d.set_ylabel("dictionary size |D|")
    selected = "" if len(shown) == len(variants) else f", {len(shown)} thresholds of similar |D|"
    ax_d.set_title(f"(a) dictionary growth{selected}", fontsize=9)
    ax_t.set_xlabel("trial")
    ax_t.set_ylabel("execution time of the trial $t_{exec}$ (ms)")
    ax_t.set_title(f"(b) execution time per trial (learning only){selected}", fontsize=9)
    ax_total.set_xlabel("mean dictionary size $\\bar D$ over the trials")
    ax_total.set_ylabel("total execution time $t_{total}$ (s)")
    ax_total.set_title("(c) total time against mean |D| (one point per run)", fontsize=9)
    ax_total.legend(fontsize=8)
    for ax in (ax_d, ax_t, ax_total):
        ax.grid(True, alpha=0.3)
    ax_d.legend(handles=handles, fontsize=7, loc="upper left")
    fig.suptitle("Fig. 2: OKLSPI on the car on the hill, ALD against coherence sparsification", fontsize=10)
    return _save(fig, folder, "fig2_sparsification", settings)


def _comparable_members(table: Mapping[str, np.ndarray], variants: Sequence[Mapping[str, Any]],
                        groups: Sequence[str], per_group: int = 4) -> set:
    """Labels to draw in Fig. 2 (a)-(b): all of them when few, else (as the paper) a few thresholds
    per rule whose final |D| lie in the range both rules reach, spread over it."""
    if len(variants) <= 2 * per_group or len(groups) < 2:
        return {v["label"] for v in variants}
    final: Dict[str, Dict[str, float]] = {g: {} for g in groups}
    for v in variants:
        mask = table["algorithm"] == v["label"]
        if mask.any():
            final[v["group"]][v["label"]] = float(np.mean(table["dictionary_size"][mask][
                table["trial"][mask] == table["trial"][mask].max()]))
    ranges = [(min(f.values()), max(f.values())) for f in final.values() if f]
    low, high = max(r[0] for r in ranges), min(r[1] for r in ranges)
    if not ranges or low >= high:
        low, high = min(r[0] for r in ranges), max(r[1] for r in ranges)
    chosen = set()
    for sizes in final.values():
        for target in np.linspace(low + 0.1 * (high - low), high, per_group):
            remaining = {k: d for k, d in sizes.items() if k not in chosen}
            if remaining:
                chosen.add(min(remaining, key=lambda k: abs(remaining[k] - target)))
    return chosen


def _extrapolation(out: pathlib.Path, cfg: Mapping[str, Any], table: Mapping[str, np.ndarray],
                   settings: Mapping[str, Any], folder: pathlib.Path) -> List[str]:
    path = out / "extrapolation.csv"
    if not path.is_file():
        return []
    ext = results.read_table(path, results.EXTRAPOLATION_COLUMNS)
    if ext["run"].size == 0:
        return []
    run = int(ext["run"].min())
    label = str(ext["algorithm"][0])
    m = (ext["run"] == run) & (ext["algorithm"] == label)
    index = np.arange(int(m.sum()))
    fig, axes = _figure(ncols=2, nrows=2, size=(11.0, 7.5))
    n_entries = int(ext["entry"][m].max())
    p = int(ext["term"][m].max()) + 1
    steps = int(table["steps"][table["run"] == run].sum()) if table["run"].size else 0
    for col, (name, math_name) in enumerate((("A", "diag($A$)"), ("b", "$b$"))):
        true, est = ext[f"{name}_true"][m], ext[f"{name}_est"][m]
        ax = axes[0][col]
        ax.plot(index, true, color="black", lw=1.0, label="value")
        ax.plot(index, est, color="tab:red", lw=1.0, ls="--", label="leave-one-out estimate (31)-(32)")
        ax.set_xlabel(f"row $i = l P + j$ (entry $l$ of {n_entries}, action term $j$ of {p})")
        ax.set_ylabel(f"{math_name} entry")
        ax.set_title(f"{math_name} after {steps} steps (run {run})", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        ax = axes[1][col]
        for j in range(p):
            t = ext["term"][m] == j
            ax.scatter(true[t], est[t], s=12, alpha=0.8, color=_COLORS[j % len(_COLORS)],
                       label=f"action term j = {j}")
        lo = float(min(np.min(true), np.min(est)))
        hi = float(max(np.max(true), np.max(est)))
        ax.plot([lo, hi], [lo, hi], color="gray", lw=1, ls=":", label="estimate = value")
        r = float(np.corrcoef(true, est)[0, 1]) if true.size > 1 and np.std(true) > 0 and np.std(est) > 0 else math.nan
        ax.set_xlabel(f"{math_name} entry: value")
        ax.set_ylabel(f"{math_name} entry: estimate")
        ax.set_title(f"estimate against value (correlation {r:.3f})", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"Fig. 8: a-posteriori check of the extrapolation, {label}, p_e = "
                 f"{cfg.get('analysis', {}).get('p_e', 1.0):g}", fontsize=10)
    return _save(fig, folder, "fig8_extrapolation", settings)


_PLOTTERS = {"pendulum": _pendulum, "car-on-hill": _car, "sparsification": _sparsification,
             "trust-radius": _trust_radius, "extrapolation": _extrapolation}


def plot_study(out: PathLike) -> List[str]:
    """(Re)draw the figures of the study saved in ``out``; returns the files written.

    Raises
    ------
    ValueError
        ``out`` holds no finished study.
    """
    folder = pathlib.Path(out)
    manifest, table = _load(folder)
    cfg = manifest["config"]
    name = cfg["name"]
    if name not in _PLOTTERS:
        raise ValueError(f"DIR: {folder} holds an unknown study {name!r}")
    settings = cfg.get("figures", {})
    return _PLOTTERS[name](folder, cfg, table, settings, folder / "figures")
