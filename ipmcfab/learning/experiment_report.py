"""Write the hypothesis results: a Markdown table, JSON, and figures like the paper's Fig. 6/9.

Files (written into a temporary folder, then moved into ``out_dir`` only when complete; other
files already in ``out_dir`` are kept):

- ``hypotheses.md``: the design, the optimum, the summary table and the verdicts with their
  intervals;
- ``hypotheses.json``: the same numbers plus every run's per-evaluation scores, and the
  versions (numpy, scipy, ipmcfab) and machine they were measured with;
- ``fig6_convergence.png``: noise-free speed of the recommended gait against evaluation, one
  panel per method (rows) and noise level (columns), every run thin and the median thick;
- ``fig9_plant.png``: measured speed per evaluation on the plant for both priors.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ipmcfab.io import atomic_directory
from ipmcfab.learning.experiment_stats import (
    CONFIDENCE,
    N_BOOTSTRAP,
    Criterion,
    Interval,
    format_count,
)
from ipmcfab.learning.experiments import (
    BO_BEST,
    BO_KNOWN,
    BO_SIM_PRIOR,
    BO_UNIFORM,
    PG,
    HypothesisResults,
    SummaryRow,
    Verdict,
    summarize,
    verdicts,
)

__all__ = [
    "results_to_dict",
    "results_to_markdown",
    "write_results",
    "summary_table",
    "verdict_table",
]


def _ci(interval: Interval | None, budget: int) -> str:
    if interval is None:
        return ""
    return f" [{format_count(interval.low, budget)}, {format_count(interval.high, budget)}]"


def _share(count: int, n: int, interval: Interval | None) -> str:
    text = f"{count}/{n}"
    if interval is not None:
        text += f" [{100 * interval.low:.0f}-{100 * interval.high:.0f} %]"
    return text


def summary_table(rows: list[SummaryRow]) -> str:
    """The Markdown table per method and noise: median evaluations to 90 % and 95 % with their
    95 % bootstrap intervals, and the runs reaching each level with the interval of the
    fraction."""
    lines = [
        "| part | method | noise | runs | budget | to 90 %: median [95 % CI] | reached [CI] | "
        "to 95 %: median [95 % CI] | reached [CI] | final / optimum |",
        "|---|---|---|---:|---:|---|---|---|---|---:|",
    ]
    for r in rows:
        b = r.budget
        lines.append(
            f"| {r.part} | {r.method} | {r.noise} | {r.n_runs} | {b} | "
            f"{format_count(r.median_90, b)}{_ci(r.median_90_ci, b)} | "
            f"{_share(r.reached_90, r.n_runs, r.reached_90_ci)} | "
            f"{format_count(r.median_95, b)}{_ci(r.median_95_ci, b)} | "
            f"{_share(r.reached_95, r.n_runs, r.reached_95_ci)} | "
            f"{r.final_fraction_median:.3f} |"
        )
    return "\n".join(lines)


def _num(value: float) -> str:
    return f"{value:+.3g}"


def _criterion_cells(c: Criterion, budgets: tuple[int, int]) -> tuple[str, str]:
    if c.name.startswith("median"):
        return (
            f"{format_count(c.a.point, budgets[0])}{_ci(c.a, budgets[0])}",
            f"{format_count(c.b.point, budgets[1])}{_ci(c.b, budgets[1])}",
        )
    return (
        f"{c.a.point:.3f} [{c.a.low:.3f}, {c.a.high:.3f}]",
        f"{c.b.point:.3f} [{c.b.low:.3f}, {c.b.high:.3f}]",
    )


def verdict_table(found: list[Verdict], budgets: dict[str, int]) -> str:
    """Every comparison behind the verdicts: A and B with their intervals, the difference
    (claim: below 0) with its 95 % interval, and each criterion's outcome."""
    lines = [
        "| hypothesis | case | criterion | A [95 % CI] | B [95 % CI] | difference [95 % CI] | "
        "outcome |",
        "|---|---|---|---|---|---|---|",
    ]
    for v in found:
        for comp in v.comparisons:
            pair = (budgets.get(comp.method_a, 0), budgets.get(comp.method_b, 0))
            for c in comp.criteria:
                a, b = _criterion_cells(c, pair)
                d = c.difference
                lines.append(
                    f"| {v.name}: {comp.method_a} vs {comp.method_b} | {comp.noise} | {c.name} | "
                    f"{a} | {b} | {_num(d.point)} [{_num(d.low)}, {_num(d.high)}] | "
                    f"{c.outcome} |"
                )
    return "\n".join(lines)


def _interval_dict(i: Interval | None) -> dict[str, float] | None:
    return None if i is None else {"point": i.point, "low": i.low, "high": i.high}


def _verdict_dict(v: Verdict) -> dict[str, Any]:
    return {
        "name": v.name,
        "statement": v.statement,
        "outcome": v.outcome,
        "holds": v.holds,
        "detail": v.detail,
        "comparisons": [
            {
                "noise": c.noise,
                "a": c.method_a,
                "b": c.method_b,
                "outcome": c.outcome,
                "criteria": [
                    {
                        "name": k.name,
                        "a": _interval_dict(k.a),
                        "b": _interval_dict(k.b),
                        "difference": _interval_dict(k.difference),
                        "strict": k.strict,
                        "outcome": k.outcome,
                    }
                    for k in c.criteria
                ],
            }
            for c in v.comparisons
        ],
    }


def results_to_dict(
    results: HypothesisResults,
    summary: list[SummaryRow] | None = None,
    found: list[Verdict] | None = None,
) -> dict[str, Any]:
    """Everything as JSON-ready data (per-run scores included); ``summary`` and ``found`` are
    ``summarize(results)`` and ``verdicts(results)`` if already computed (they bootstrap)."""
    summary = summarize(results) if summary is None else summary
    found = verdicts(results) if found is None else found
    d = results.design
    return {
        "robot": results.robot,
        "interrupted": results.interrupted,
        "seconds": results.seconds,
        "jobs": results.jobs,
        "cpu_seconds": results.cpu_seconds,
        "environment": results.environment,
        "design": {
            "seeds": d.seeds,
            "plant_seeds": d.plant_seeds,
            "snrs": [None if np.isinf(s) else s for s in d.snrs],
            "initial_gaits_deg": [list(g) for g in d.initial_gaits_deg],
            "bo_evaluations": d.bo_evaluations,
            "pg_evaluations": d.pg_evaluations,
            "plant_evaluations": d.plant_evaluations,
            "known_fraction": d.known_fraction,
            "grid_step_deg": d.grid_step_deg,
        },
        "optimum": {
            "phases_deg": results.optimum.phases_deg.tolist(),
            "speed_cm_min": results.optimum.speed_cm_min,
            "grid_evaluations": results.optimum.n_evaluations,
        },
        "plant_optimum": None
        if results.plant_optimum is None
        else {
            "phases_deg": results.plant_optimum.phases_deg.tolist(),
            "speed_cm_min": results.plant_optimum.speed_cm_min,
            "grid_step_deg": results.plant_optimum.grid_step_deg,
        },
        "summary": [
            {
                "part": r.part,
                "method": r.method,
                "noise": r.noise,
                "runs": r.n_runs,
                "budget": r.budget,
                "reached_90": r.reached_90,
                "reached_95": r.reached_95,
                "median_90": r.median_90,
                "iqr_90": list(r.iqr_90),
                "median_95": r.median_95,
                "iqr_95": list(r.iqr_95),
                "final_fraction_median": r.final_fraction_median,
                "median_90_ci": _interval_dict(r.median_90_ci),
                "median_95_ci": _interval_dict(r.median_95_ci),
                "reached_90_ci": _interval_dict(r.reached_90_ci),
                "reached_95_ci": _interval_dict(r.reached_95_ci),
            }
            for r in summary
        ],
        "verdicts": [_verdict_dict(v) for v in found],
        "runs": [
            {
                "part": run.part,
                "method": run.method,
                "noise": run.noise,
                "initial": run.initial,
                "seed": run.seed,
                "seconds": run.result.seconds,
                "score_cm_min": run.result.score.tolist(),
                "observed_cm_min": run.result.observed.tolist(),
                "final_gait_deg": run.result.recommended[-1].tolist(),
            }
            for run in results.runs
        ],
    }


def results_to_markdown(
    results: HypothesisResults,
    summary: list[SummaryRow] | None = None,
    found: list[Verdict] | None = None,
) -> str:
    """The report: design, optimum, table, verdicts (``summary`` and ``found`` as in
    :func:`results_to_dict`)."""
    d = results.design
    opt = results.optimum
    snrs = ", ".join("none" if np.isinf(s) else f"SNR {s:g}" for s in d.snrs)
    lines = [
        f"# Hypotheses on {results.robot}",
        "",
        f"- Optimum (dense {d.grid_step_deg:g} deg grid, refined): free phases "
        f"{np.round(opt.phases_deg, 1).tolist()} deg, {opt.speed_cm_min:.4f} cm/min.",
        f"- Noise: {snrs}; noise std = optimum speed / SNR. Seeds: {d.seeds} on the model, "
        f"{d.plant_seeds} on the plant; initial gaits {[list(g) for g in d.initial_gaits_deg]} "
        "deg.",
        f"- Budgets: BO {d.bo_evaluations}, PG {d.pg_evaluations}, plant {d.plant_evaluations} "
        "evaluations. A run that never reaches a level counts as budget + 1 (shown as >budget).",
        "- Scored on the noise-free speed of the gait each method recommends after each "
        "evaluation.",
    ]
    if results.plant_optimum is not None:
        po = results.plant_optimum
        lines.append(
            f"- Plant (one simulated robot: stiction, scatter, degradation, noise): levels are "
            f"fractions of the fresh plant's noise-free optimum ({po.grid_step_deg:g} deg grid, "
            f"refined) {np.round(po.phases_deg, 1).tolist()} deg, {po.speed_cm_min:.4f} cm/min."
        )
    env = results.environment
    lines.append(
        f"- Wall time: {results.seconds:.0f} s with {results.jobs} worker(s) "
        f"({results.cpu_seconds:.0f} s of CPU in all); numpy "
        f"{env.get('numpy')}, scipy {env.get('scipy')}, ipmcfab {env.get('ipmcfab')}, "
        f"{env.get('platform')}, {env.get('cpu_count')} CPUs."
    )
    lines.append(
        f"- Intervals: {100 * CONFIDENCE:g} % paired bootstrap over runs ({N_BOOTSTRAP} "
        "resamples, fixed seed); censored "
        "runs bound a median from below only. A criterion holds when its whole interval is on "
        "the claim's side, does not hold when none of it is, and is undecided otherwise."
    )
    if results.interrupted:
        lines.append("- **Interrupted**: only the runs that finished are included.")
    summary = summarize(results) if summary is None else summary
    found = verdicts(results) if found is None else found
    lines += ["", summary_table(summary), "", "## Verdicts", ""]
    for v in found:
        lines.append(f"- **{v.name}** ({v.outcome}): {v.statement}.")
    budgets = {r.method: r.budget for r in results.runs}
    lines += ["", verdict_table(found, budgets)]
    return "\n".join(lines) + "\n"


def _figure(size: tuple[float, float]) -> Figure:
    """A figure with its own Agg canvas: no pyplot, so the caller's backend is left alone."""
    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    return fig


def _fig6(results: HypothesisResults, path: Path) -> None:
    methods = [PG, BO_BEST, BO_KNOWN]
    noises = list(dict.fromkeys(r.noise for r in results.runs if r.part == "model"))
    if not noises:
        return
    best = results.optimum.speed_cm_min
    fig = _figure((4 * len(noises), 9))
    axes = fig.subplots(len(methods), len(noises), squeeze=False, sharey=True)
    for i, method in enumerate(methods):
        for j, noise in enumerate(noises):
            ax = axes[i][j]
            group = [
                r
                for r in results.runs
                if r.part == "model" and r.method == method and r.noise == noise
            ]
            for r in group:
                ax.plot(
                    np.arange(1, len(r.result.score) + 1),
                    r.result.score,
                    color="C0" if r.initial == 0 else "C1",
                    alpha=0.3,
                    lw=0.8,
                )
            if group:
                n = min(len(r.result.score) for r in group)
                med = np.median([r.result.score[:n] for r in group], axis=0)
                ax.plot(np.arange(1, n + 1), med, color="k", lw=2, label="median")
            ax.axhline(0.95 * best, color="r", ls="--", lw=1, label="95 % of optimum")
            ax.set_title(f"{method}\nnoise: {noise}", fontsize=9)
            ax.set_xlabel("evaluation")
            if j == 0:
                ax.set_ylabel("speed of recommended gait (cm/min)")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def _fig9(results: HypothesisResults, path: Path) -> None:
    plant = [r for r in results.runs if r.part == "plant"]
    if not plant:
        return
    fig = _figure((11, 4))
    axes = fig.subplots(1, 2, sharey=True)
    for ax, method, color in ((axes[0], BO_UNIFORM, "C0"), (axes[1], BO_SIM_PRIOR, "C2")):
        group = [r for r in plant if r.method == method]
        for r in group:
            ax.plot(
                np.arange(1, len(r.result.observed) + 1),
                r.result.observed,
                "o",
                ms=2,
                color=color,
                alpha=0.35,
            )
        if group:
            n = min(len(r.result.score) for r in group)
            ax.plot(
                np.arange(1, n + 1),
                np.median([r.result.observed[:n] for r in group], 0),
                color="k",
                lw=1.5,
                label="median measured",
            )
            ax.plot(
                np.arange(1, n + 1),
                np.median([r.result.score[:n] for r in group], 0),
                color="r",
                lw=1.5,
                label="median fresh speed of recommendation",
            )
        ax.set_title(method, fontsize=9)
        ax.set_xlabel("evaluation")
        ax.legend(fontsize=8)
    axes[0].set_ylabel("speed (cm/min)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def write_results(
    results: HypothesisResults,
    out_dir: str | Path,
    summary: list[SummaryRow] | None = None,
    found: list[Verdict] | None = None,
) -> Path:
    """Write the Markdown, JSON and figures into ``out_dir`` (atomically); returns the folder.
    ``summary`` and ``found`` as in :func:`results_to_dict` (computed once here if not given)."""
    summary = summarize(results) if summary is None else summary
    found = verdicts(results) if found is None else found
    # merge: -o may name a folder that also holds the user's other files; keep them.
    with atomic_directory(out_dir, merge=True) as tmp:
        (tmp / "hypotheses.md").write_text(
            results_to_markdown(results, summary, found), encoding="utf-8"
        )
        (tmp / "hypotheses.json").write_text(
            json.dumps(results_to_dict(results, summary, found), indent=1), encoding="utf-8"
        )
        _fig6(results, tmp / "fig6_convergence.png")
        _fig9(results, tmp / "fig9_plant.png")
    return Path(out_dir)
