"""``DIR/report.md`` and its PNGs, from ``DIR/results.parquet`` and the campaign file.

Only the rows the campaign file as it is now flies are reported (:func:`_of_this_file`).
Contents: the pass fraction with its 95 % Wilson and Clopper-Pearson intervals; each population
criterion with its value and the runs it left out for lack of a value; the classes; for each numeric collected key a histogram and the
empirical CDF with the limits of the criteria on it; the worst runs (failed first, then by the
criteria's keys, a run without a value worst) with their re-fly command; for each two-axis sweep a map of the runs' classes
(with the analytic boundaries when the sweep names them); for Monte Carlo campaigns the
sensitivity ranking (Spearman rho, and Sobol' indices when sampled for them); wall time and
runs per second; for fault campaigns the fault x outcome table (:func:`tools.campaign.faults.report_table`).
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from tools.campaign import faults, population, provenance, results, sensitivity
from tools.campaign.spec import Campaign
from tools.errors import UsageError

WORST = 10


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _evaluate(c: Campaign, rows: list[dict]) -> dict[str, tuple[float | None, bool, int]]:
    """Population criterion text -> (value, holds, runs left out of it for lack of a value)."""
    out = {}
    for cr in c.criteria:
        column = [r["passed"] for r in rows] if cr.key == "pass" else [r.get(cr.key) for r in rows]
        value, missing = cr.value(column)
        out[cr.text] = (value, cr.holds(value), missing)
    return out


def _of_this_file(c: Campaign, rows: list[dict]) -> tuple[list[dict], list[str]]:
    """(the rows of the table that the campaign file as it is now flies, a note on the others).

    A ``--resume`` with an edited file leaves the rows of the earlier version in the table
    (rows are matched by run_id): they are left out, or the population would mix two
    campaigns. A table none of whose rows is of the file (another version of the bench, whose
    run ids differ) is reported as it is, and said."""
    from tools.campaign import runlist

    ids = {r.run_id for r in runlist.build(c)}
    mine = [r for r in rows if r["run_id"] in ids]
    if len(mine) == len(rows):
        return rows, []
    if not mine:
        return rows, [f"**None of the {len(rows)} rows of the table is a row of {c.name} as the file is now** "
                      "(its run list has changed since they were flown): they are reported as they are.", ""]
    return mine, [f"{len(rows) - len(mine)} rows of the table are not rows of {c.name} as the file is now "
                  "(flown by an earlier version of it, before a `--resume`): left out of this report.", ""]


def _numeric_keys(c: Campaign, rows: list[dict]) -> list[str]:
    keys = []
    for key in c.collect:
        vals = [r.get(key) for r in rows if r.get(key) is not None]
        if vals and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
            keys.append(key)
    return keys


def _limits(c: Campaign, key: str) -> list[tuple[str, float]]:
    out = [(cr.text, cr.limit) for cr in c.criteria if cr.key == key and cr.stat not in population.FRACTIONS]
    want = c.run_criteria.get(key)
    if isinstance(want, list) and len(want) == 2:
        out += [(f"run criterion {key} >= {want[0]:g}", want[0]), (f"run criterion {key} <= {want[1]:g}", want[1])]
    return [(t, v) for t, v in out if math.isfinite(v) and abs(v) < 1e8]


def _hist(c: Campaign, rows: list[dict], key: str, out: Path) -> str:
    plt = _plt()
    vals = np.array([float(r[key]) for r in rows if r.get(key) is not None])
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.6))
    ax1.hist(vals, bins=min(40, max(5, int(math.sqrt(len(vals))) * 2)), color="tab:blue", alpha=0.8)
    ax1.set_xlabel(key)
    ax1.set_ylabel("runs")
    xs = np.sort(vals)
    ax2.step(xs, np.arange(1, len(xs) + 1) / len(xs), where="post")
    ax2.set_xlabel(key)
    ax2.set_ylabel("fraction of runs <= x")
    for text, limit in _limits(c, key):
        for ax in (ax1, ax2):
            ax.axvline(limit, color="tab:red", ls="--")
        ax2.annotate(text, (limit, 0.05), rotation=90, fontsize=7, color="tab:red", ha="right")
    fig.suptitle(f"{c.name}: {key} over {len(vals)} runs")
    fig.tight_layout()
    name = f"hist_{key}.png"
    fig.savefig(out / name, dpi=90)
    plt.close(fig)
    return name


def _map(c: Campaign, sweep, rows: list[dict], out: Path) -> str | None:
    axes = list(sweep.axes)
    if len(axes) != 2:
        return None
    plt = _plt()
    mine = [r for r in rows if r["sweep"] == sweep.name]
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    labels = sorted({r["class"] or ("pass" if r["passed"] else "fail") for r in mine})
    colours = dict(zip(labels, plt.get_cmap("tab10").colors))
    for label in labels:
        pts = [r for r in mine if (r["class"] or ("pass" if r["passed"] else "fail")) == label]
        ax.scatter([r[f"set.{axes[0]}"] for r in pts], [r[f"set.{axes[1]}"] for r in pts], s=70,
                   color=colours[label], label=label, edgecolor="k", zorder=3)
    if sweep.boundaries == "rv_roll":
        _rv_roll_boundaries(c, sweep, axes, ax)
    ax.set_xlabel(axes[0])
    ax.set_ylabel(axes[1])
    ax.set_title(f"{c.name}: sweep {sweep.name} ({len(mine)} runs)")
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    name = f"map_{sweep.name}.png"
    fig.savefig(out / name, dpi=90)
    plt.close(fig)
    return name


def _rv_roll_boundaries(c: Campaign, sweep, axes: list[str], ax) -> None:
    from tools import scenario as scenarios
    from tools.campaign import rv_roll_boundaries as rb
    from tools.campaign.execute import setting_text
    from tools.campaign.runlist import point_settings

    fixed = {k: setting_text(v) for k, v in {**c.fixed, **sweep.fixed}.items()}
    base = scenarios.load(c.scenario, fixed).all_settings()
    x0, x1 = min(sweep.axes[axes[0]]), max(sweep.axes[axes[0]])
    y0, y1 = min(sweep.axes[axes[1]]), max(sweep.axes[axes[1]])
    xs, ys = np.linspace(x0, x1, 121), np.linspace(y0, y1, 121)
    fields = rb.fields(base, lambda x, y: point_settings(c, sweep, {axes[0]: x, axes[1]: y}), xs, ys)
    styles = {"eq28": ("k", "-"), "eq32": ("tab:purple", ":"), "eq54": ("tab:red", "--"), "eq61": ("tab:orange", "-.")}
    for key, field in fields.items():
        if 0.0 < field.mean() < 1.0:
            colour, ls = styles[key]
            ax.contour(xs, ys, field, levels=[0.5], colors=colour, linestyles=ls)
            ax.plot([], [], color=colour, ls=ls, label=rb.LABELS[key])


def _boundary_table(c: Campaign, rows: list[dict]) -> list[str]:
    """Each analytic predicate at each run of a sweep with boundaries, against the run's class."""
    from tools import scenario as scenarios
    from tools.campaign import rv_roll_boundaries as rb
    from tools.campaign.execute import setting_text

    names = [s.name for s in c.sweeps if s.boundaries == "rv_roll"]
    mine = [r for r in rows if r["sweep"] in names]
    base = scenarios.load(c.scenario, {k: setting_text(v) for k, v in c.fixed.items()}).all_settings()
    counts: dict[tuple[str, bool], dict[str, int]] = {}
    for r in mine:
        for key, holds in rb.predicates({**base, **json.loads(r["settings_json"])}).items():
            cell = counts.setdefault((key, bool(holds)), {})
            cell[r["class"] or "-"] = cell.get(r["class"] or "-", 0) + 1
    lines = ["| boundary | predicts | runs | their classes |", "|---|---|---|---|"]
    for key in rb.LABELS:
        for holds in (True, False):
            cell = counts.get((key, holds), {})
            lines.append(f"| {key} | {'yes' if holds else 'no'} | {sum(cell.values())} | "
                         + ", ".join(f"{k} {v}" for k, v in sorted(cell.items())) + " |")
    return lines + [""]


def write(c: Campaign, out: Path) -> dict[str, tuple[float | None, bool, int]]:
    """Write ``out/report.md`` and its PNGs; returns population criterion text -> (value, holds,
    runs left out of it for lack of a value).
    A UsageError (one line) when rows of the file were judged by another version of it
    (:func:`tools.campaign.provenance.stale_verdicts`); rows of several builds are noted."""
    rows, note = _of_this_file(c, sorted(results.read(out), key=lambda r: r["index"]))
    why = provenance.stale_verdicts(c, rows)
    if why:
        raise UsageError(f"{out}: {why}")
    mixed = provenance.builds_note(rows)
    if mixed:
        note += [f"**Note**: {mixed}.", ""]
    old = provenance.unrecorded(rows)
    if old:
        note += [f"{old} rows do not record what judged them (flown before the judged_by column): their verdicts "
                 "are taken as they are.", ""]
    n = len(rows)
    k = sum(1 for r in rows if r["passed"])
    wl, wh = population.wilson_interval(k, n)
    cl, ch = population.clopper_pearson_interval(k, n)
    v = _evaluate(c, rows)
    lines = [f"# Campaign {c.name}", "", c.description, "",
             f"Scenario `{c.scenario}`, {n} runs in the table.", "", *note,
             "## Pass fraction", "",
             f"{k} of {n} runs passed: **{k / n if n else 0:.4f}**; 95 % interval Wilson [{wl:.4f}, {wh:.4f}], "
             f"Clopper-Pearson [{cl:.4f}, {ch:.4f}]. A criterion `fraction(pass) >= X` judges the point "
             f"estimate, not the interval (`wilson_lo(pass) >= X` judges the interval's lower end).", ""]
    if c.criteria:
        lines += ["## Population criteria", "", "A run without a value for the key (it failed before it had "
                  "one; `fault_detect_ms` of a fault nothing detected, `fault_recover_ms` of a run not back by "
                  "its end) is left out of the statistic and counted here.", "",
                  "| criterion | value | holds | runs without a value |", "|---|---|---|---|"]
        lines += [f"| `{t}` | {'-' if val is None else f'{val:.6g}'} | {'yes' if ok else '**no**'} | "
                  f"{missing} of {n} |" for t, (val, ok, missing) in v.items()]
        lines.append("")
    classes = {}
    for r in rows:
        classes[r["class"] or "-"] = classes.get(r["class"] or "-", 0) + 1
    if c.classify:
        lines += ["## Classes", "", "| class | rule | runs |", "|---|---|---|"]
        rules = {name: text for name, text, _ in c.classify}
        lines += [f"| {name} | `{rules.get(name, '')}` | {count} |" for name, count in sorted(classes.items())]
        lines.append("")
        failed = [r for r in rows if r.get("class_errors")]
        if failed:
            lines += [f"{len(failed)} runs had a rule that could not be evaluated for them (its arithmetic "
                      f"failed; it did not hold, the next rule classified them): e.g. "
                      f"{failed[0]['run_id']}: {failed[0]['class_errors']} (column class_errors).", ""]
    walls = [r["wall_s"] for r in rows if r["wall_s"] is not None]
    meta = _read_meta(out)
    lines += ["## Cost", "", f"Run wall time: mean {np.mean(walls) if walls else 0:.3f} s, max "
              f"{max(walls) if walls else 0:.3f} s per run; how: "
              + ", ".join(f"{h} {sum(1 for r in rows if r['how'] == h)}" for h in sorted({r["how"] for r in rows}))
              + (f". Last invocation that flew runs: {meta['finished']} runs in {meta['wall_s']:.1f} s on "
                 f"{meta['workers']} workers = {meta['runs_per_s']:.3f} runs/s" if meta and "finished" in meta else "")
              + (f"; the whole campaign: {meta['total_finished']} runs in {meta['total_wall_s']:.1f} s over "
                 f"{meta['flights']} invocations" if meta and "flights" in meta else "")
              + _killed(meta) + ".", ""]
    maps = [m for m in (_map(c, s, rows, out) for s in c.sweeps) if m]
    if maps:
        lines += ["## Maps", ""] + [f"![{m}]({m})" for m in maps] + [""]
        if any(s.boundaries == "rv_roll" for s in c.sweeps):
            from tools.campaign import rv_roll_boundaries as rb
            lines += ["Boundaries drawn: " + "; ".join(rb.LABELS.values())
                      + " (tools/campaign/rv_roll_boundaries.py; each drawn where it crosses the map).", ""]
            lines += _boundary_table(c, rows)
    keys = _numeric_keys(c, rows)
    if keys:
        lines += ["## Collected keys", "", "| key | runs | min | median | p99 | max |", "|---|---|---|---|---|---|"]
        for key in keys:
            a = np.array([float(r[key]) for r in rows if r.get(key) is not None])
            lines.append(f"| {key} | {len(a)} | {a.min():.6g} | {np.median(a):.6g} | {np.percentile(a, 99):.6g} | "
                         f"{a.max():.6g} |")
        lines.append("")
        lines += [f"![{key}]({_hist(c, rows, key, out)})" for key in keys] + [""]
    lines += faults.report_table(c, rows)
    lines += _worst(c, rows, out)
    lines += _sensitivity(c, rows, keys)
    (out / "report.md").write_text("\n".join(lines) + "\n")
    return v


def _worst(c: Campaign, rows: list[dict], out: Path) -> list[str]:
    order_keys = [(cr.key, cr.op) for cr in c.criteria if cr.key != "pass" and cr.stat not in population.FRACTIONS]

    def badness(r):  # a run without a value (a fault never detected) is worse than any value
        score = [0 if r["passed"] else 1]
        for key, op in order_keys:
            val = r.get(key)
            missing = val is None or (isinstance(val, float) and math.isnan(val))
            score.append(math.inf if missing else (val if op.startswith("<") else -val))
        return tuple(score)

    worst = sorted(rows, key=badness, reverse=True)[:WORST]
    shown = [key for key, _ in order_keys][:4]
    lines = ["## Worst runs", "", "| run_id | passed | class | failed criteria | "
             + " | ".join(shown) + (" | " if shown else "") + "re-fly |",
             "|---|---|---|---|" + "---|" * len(shown) + "---|"]
    for r in worst:
        vals = " | ".join("-" if r.get(k) is None else f"{r[k]:.6g}" for k in shown)
        lines.append(f"| {r['run_id']} | {'yes' if r['passed'] else '**no**'} | {r['class'] or '-'} | "
                     f"{r['failed_criteria'] or r['failure'] or '-'} | {vals}{' | ' if shown else ''}"
                     f"`hil campaign refly {out} {r['run_id']}` |")
    return lines + [""]


def _sensitivity(c: Campaign, rows: list[dict], keys: list[str]) -> list[str]:
    inputs = [d.key for d in c.dispersions]
    if not inputs or len(rows) < 3:
        return []
    lines = ["## Sensitivity", "", "Spearman rank correlation of each collected key with each dispersed setting "
             "x or its distance from its median abs(x - median) (the larger; |rho| ranked; p the two-sided "
             "p-value of rho = 0 of the form shown, doubled (Bonferroni) for having chosen it of two; per test: "
             f"with {len(inputs)} settings ranked per key, a family-wise 5 % needs p < "
             f"{0.05 / len(inputs):.2g}).", "",
             "| collected key | rank | setting | of | rho | p | runs |", "|---|---|---|---|---|---|---|"]
    rank, last = 0, None
    for e in sensitivity.spearman(rows, inputs, keys):
        rank = rank + 1 if e["output"] == last else 1
        last = e["output"]
        lines.append(f"| {e['output']} | {rank} | {e['input']} | {e['form']} | {e['rho']:+.3f} | {e['p']:.2g} | {e['n']} |")
    lines.append("")
    text = [k for k in inputs if any(isinstance(r.get(f"set.{k}"), str) for r in rows)]
    if text:
        lines += [f"Not ranked (text values, no order for a rank correlation): {', '.join(text)}.", ""]
    if c.sobol:
        from tools.campaign.runlist import sobol_problem
        entries, notes = sensitivity.sobol(rows, sobol_problem(c), keys)
        lines += ["Sobol' indices (SALib, first order S1 and total ST, 95 % confidence half-widths):", "",
                  "| collected key | setting | S1 | ST |", "|---|---|---|---|"]
        lines += [f"| {e['output']} | {e['input']} | {e['S1']:.3f} +- {e['S1_conf']:.3f} | "
                  f"{e['ST']:.3f} +- {e['ST_conf']:.3f} |" for e in entries]
        lines += [""] + [f"* {n}" for n in notes] + [""]
    return lines


def _killed(meta: dict | None) -> str:
    """The cost line's words on invocations that were killed (:func:`start_meta`)."""
    if not meta or not meta.get("killed"):
        return ""
    untimed = f", {meta['untimed']} of their runs untimed (no start mark)" if meta.get("untimed") else ""
    return f" (of which {meta['killed']} killed, timed from its start to its last row{untimed})"


def _read_meta(out: Path) -> dict | None:
    try:
        return json.loads((out / "campaign_run.json").read_text())
    except (OSError, ValueError):
        return None


def _totals(meta: dict) -> dict:
    """The running totals of ``meta`` (a record of before the totals: its one invocation)."""
    return {"total_finished": meta.get("total_finished", meta.get("finished", 0)),
            "total_wall_s": meta.get("total_wall_s", meta.get("wall_s", 0.0)),
            "flights": meta.get("flights", 1 if "finished" in meta else 0),
            "killed": meta.get("killed", 0), "untimed": meta.get("untimed", 0)}


def start_meta(out: Path, rows_in_table: int) -> None:
    """At the start of an invocation that flies rows into ``out`` (whose table has
    ``rows_in_table`` rows): rows no earlier record counts were flown by an invocation that was
    killed; they are added to the totals (``killed``), with its time from its start (the
    ``open`` mark it left) to its last row (the table's last write), or, without a mark, as
    ``untimed`` runs. Then this invocation's own ``open`` mark."""
    prev = _read_meta(out) or {}
    totals = _totals(prev)
    extra = rows_in_table - totals["total_finished"]
    if extra > 0:
        mark = prev.get("open")
        if mark:
            table = out / "results.parquet"
            last = max((p.stat().st_mtime for p in (table, results.journal_path(table)) if p.exists()), default=0.0)
            totals["total_wall_s"] = round(totals["total_wall_s"] + max(0.0, last - mark["started"]), 3)
        else:
            totals["untimed"] += extra
        totals.update(total_finished=rows_in_table, flights=totals["flights"] + 1, killed=totals["killed"] + 1)
    meta = {**prev, **totals, "open": {"started": time.time()}}
    (out / "campaign_run.json").write_text(json.dumps(meta, indent=1))


def write_meta(out: Path, outcome) -> None:
    """Record the throughput beside the table (for the report): the last invocation that flew
    runs (one that flew none, a --resume of a finished campaign, keeps the record as it is) and
    the totals over every such invocation (``total_finished``, ``total_wall_s``, ``flights``;
    ``killed`` and ``untimed``: :func:`start_meta`)."""
    prev = _read_meta(out) or {}
    prev.pop("open", None)   # this invocation's mark: it ended
    if "finished" in prev and outcome.finished == 0 and not outcome.lost:
        (out / "campaign_run.json").write_text(json.dumps(prev, indent=1))
        return
    totals = _totals(prev)
    (out / "campaign_run.json").write_text(json.dumps({
        "finished": outcome.finished, "skipped": outcome.skipped, "lost": len(outcome.lost),
        "wall_s": round(outcome.wall_s, 3), "workers": outcome.workers,
        "runs_per_s": round(outcome.runs_per_s, 4),
        "total_finished": totals["total_finished"] + outcome.finished,
        "total_wall_s": round(totals["total_wall_s"] + outcome.wall_s, 3),
        "flights": totals["flights"] + 1, "killed": totals["killed"], "untimed": totals["untimed"]}, indent=1))
