"""``hil campaign``: Monte Carlo runs and parameter sweeps of a scenario, on Dask distributed.

  hil campaign CAMPAIGN.toml [--workers N | --scheduler tcp://HOST:PORT] [--out DIR]
                             [--resume] [--dry-run] [--bus] [--runs N] [--keep ID,... | --keep-all]
  hil campaign refly DIR RUN_ID [--out OUT]    re-fly one row with `hil run`, compare
  hil campaign report DIR                      write DIR/report.md and its PNGs again

The campaign file (see tools/campaign/spec.py) names a scenario, its dispersions and sweeps,
the summary keys to collect and the criteria over the population. Every run is the lockstep
run of `hil run`, by default in the worker process through the codecs (`--bus`: `hil run` with
its two processes over localbus); fault rows too (plant_sim/faults.py is applied in process
exactly as the plant node applies it). A row passes when it completed and every one of its
criteria holds: the scenario's own [criteria] (unless the file says scenario_criteria = false),
the campaign's [run_criteria] with its sweep's run_criteria, hil run's automatic wire_clean,
and for a fault row whose run criteria require a reaction, fault_injected (the fault happened).
`refly` judges the re-flown run by those same criteria and compares the row's digests
(digest_fsw, digest_plant), timeseries.csv, passed and collected keys.
Results: DIR/results.parquet (one row per finished run; each is appended to
DIR/results.journal.jsonl as it finishes, the parquet file written at the end and at bounded
intervals), DIR/runs/RUN_ID/ for runs that did not pass and those of --keep / --keep-all,
DIR/report.md with PNGs (of the rows the file as it is now flies: after a --resume with an
edited file the earlier version's rows are left out). A row records the build that flew it and
what judged it: --resume and report refuse rows judged by other run criteria, scenario_criteria
or [classify] than the file's now, and say when the rows are of several builds. One invocation
at a time per DIR (a lock in DIR/.campaign.lock; a second is refused naming the first's pid).
--resume may be given DIR's own copy of the file (DIR/NAME.campaign.toml).
Exit status: 0 every population criterion holds, 1 one does not, 2 usage error (one line),
3 some runs got no result (--resume flies them).
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import time
from pathlib import Path

from tools.errors import UsageError

EXIT_CRITERIA, EXIT_LOST = 1, 3
#: most local worker processes per core ([C] chosen: a run is CPU-bound, one per core is the
#: default; a few more cover --bus runs' two processes and I/O, hundreds would only exhaust memory)
MAX_WORKERS_PER_CORE = 4


def register(sub) -> None:
    p = sub.add_parser("campaign", help="Monte Carlo and sweep campaigns of a scenario (Dask distributed)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("campaign", metavar="CAMPAIGN.toml|refly|report", help="campaign file, or refly / report")
    p.add_argument("rest", nargs="*", metavar="ARG", help="refly: DIR RUN_ID; report: DIR")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--workers", type=int, default=None, metavar="N",
                       help=f"local worker processes (default: one per core; at most {MAX_WORKERS_PER_CORE} per core)")
    group.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                       help="submit to this Dask scheduler instead of a local cluster")
    p.add_argument("--out", type=Path, default=None, metavar="DIR",
                   help="output directory (default runs/campaign-NAME-YYYYmmdd-HHMMSS); refly: its run directory")
    p.add_argument("--runs", type=int, default=None, metavar="N",
                   help="fly the first N runs per sweep point (rows are the full campaign's first N)")
    p.add_argument("--resume", action="store_true",
                   help="fly only the rows DIR/results.parquet does not have (refused when its rows were judged by "
                        "other run criteria, scenario_criteria or [classify] than the file's now)")
    p.add_argument("--dry-run", action="store_true", help="list the runs and stop")
    p.add_argument("--bus", action="store_true", help="each run as `hil run` over localbus (two processes)")
    keep = p.add_mutually_exclusive_group()
    keep.add_argument("--keep", default="", metavar="RUN_ID,...",
                      help="also keep these runs' artifacts (timeseries.csv, summary.json) in DIR/runs/ "
                           "(of the runs this invocation flies: a --resume does not fly a row already in the "
                           "table, and says so; `refly` flies it again with its artifacts)")
    keep.add_argument("--keep-all", action="store_true", help="keep every run's artifacts in DIR/runs/ (disk!)")
    p.set_defaults(func=run)


def run(args) -> int:
    if args.campaign == "refly":
        if len(args.rest) != 2:
            raise UsageError("usage: hil campaign refly DIR RUN_ID [--out OUT]")
        from tools.campaign.refly import refly
        return refly(Path(args.rest[0]), args.rest[1], args.out)
    if args.campaign == "report":
        if len(args.rest) != 1:
            raise UsageError("usage: hil campaign report DIR")
        return _report(Path(args.rest[0]))
    if args.rest:
        raise UsageError(f"unexpected argument {args.rest[0]!r} after the campaign file")
    from tools.campaign.engine import cores

    if args.workers is not None and not 1 <= args.workers <= MAX_WORKERS_PER_CORE * cores():
        raise UsageError(f"--workers {args.workers}: must be 1 to {MAX_WORKERS_PER_CORE * cores()} "
                         f"({MAX_WORKERS_PER_CORE} per core of the {cores()} here: more only share them; a larger "
                         "cluster is --scheduler's)")
    from tools.campaign import results, runlist, spec

    if args.out is not None:
        _check_out(args.out)
    if args.resume and args.out is None:
        raise UsageError("--resume needs --out DIR: the directory of the campaign to resume")
    if args.out is not None and results.exists(args.out) and not (args.resume or args.dry_run):
        raise UsageError(f"{args.out / 'results.parquet'} exists: add --resume to fly only its missing rows, "
                         "or choose another --out")
    path = Path(args.campaign)
    own_copy = (args.out is not None and path.name.endswith(spec.COPY_SUFFIX) and path.exists()
                and args.out.is_dir() and path.parent.samefile(args.out))
    c = spec.load(path, name=path.name[: -len(spec.COPY_SUFFIX)] if own_copy else None)
    if args.runs is not None:
        if args.runs < 1 or c.sobol:
            raise UsageError(f"--runs {args.runs}: must be >= 1, and a Sobol' design has its own size")
        if args.runs * spec.sweep_points(c.sweeps) > spec.MAX_RUNS:
            raise UsageError(f"--runs {args.runs}: the campaign would have {args.runs * spec.sweep_points(c.sweeps):.3g} "
                             f"runs, more than {spec.MAX_RUNS} (split it)")
        c.runs = args.runs
    rows = runlist.build(c)
    keep = {k.strip() for k in args.keep.split(",") if k.strip()}
    unknown = sorted(keep - {r.run_id for r in rows})
    if unknown:
        raise UsageError(f"--keep {unknown[0]}: not a run of {c.name} (see --dry-run)")
    if args.resume and not args.dry_run and results.exists(args.out):
        _check_resume(c, rows, args.out, keep)
    reach = runlist.out_of_reach(c, rows)
    if reach and args.runs is None:
        raise UsageError(reach)
    if reach:   # a trial of the first --runs rows: flown, the criterion fails
        print(f"hil campaign: note: --runs {args.runs}: {reach}", file=sys.stderr)
    runlist.check(c, rows)
    if args.dry_run:
        return _dry_run(c, rows)
    out = args.out or Path("runs") / f"campaign-{c.name}-{time.strftime('%Y%m%d-%H%M%S')}"
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot be made ({exc.strerror})") from None
    lock = results.lock(out)
    try:
        return _fly(args, c, rows, out, path, own_copy, keep)
    finally:
        os.close(lock)


def _check_out(out: Path) -> None:
    """A UsageError (one line) when ``out`` is a file or cannot be made: its nearest existing
    parent is not a directory, or not one this user may write."""
    if out.exists():
        if not out.is_dir():
            raise UsageError(f"--out {out}: is a file, not a directory")
        return
    parent = out.absolute().parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise UsageError(f"--out {out}: {parent} is a file, not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise UsageError(f"--out {out}: cannot be made ({parent} is not writable)")


def _check_resume(c, rows, out: Path, keep: set) -> None:
    """Before a ``--resume`` into ``out``: refuse rows judged by another version of the file
    (:func:`tools.campaign.provenance.stale_verdicts`); say (stderr) when the table's rows and
    this build differ, when rows do not record what judged them, and which ``--keep`` rows are
    in the table already (they are not flown again: nothing is kept; refly makes their artifacts)."""
    from tools.campaign import provenance, results

    ids = {r.run_id for r in rows}
    mine = [r for r in results.read(out) if r["run_id"] in ids]
    why = provenance.stale_verdicts(c, mine)
    if why:
        raise UsageError(f"--resume {out}: {why}")
    note = provenance.builds_note(mine, provenance.build())
    if note:
        print(f"hil campaign: note: {note}", file=sys.stderr)
    old = provenance.unrecorded(mine)
    if old:
        print(f"hil campaign: note: {old} rows of {out} do not record what judged them (flown before the "
              "judged_by column): their verdicts are taken as they are", file=sys.stderr)
    flown = sorted(keep & {r["run_id"] for r in mine})
    if flown:
        print(f"hil campaign: --keep {', '.join(flown)}: already in the table, not flown again (nothing to keep; "
              f"`hil campaign refly {out} RUN_ID` flies it with its artifacts)", file=sys.stderr)


def _fly(args, c, rows, out: Path, path: Path, own_copy: bool, keep: set) -> int:
    """Fly the rows into ``out`` (locked), write the report; the exit status."""
    from tools.campaign import engine, report, results, spec

    if not own_copy:  # DIR keeps one copy of the campaign file, the input's (never the input deleted)
        copy = out / f"{c.name}{spec.COPY_SUFFIX}"
        if args.resume and copy.exists() and copy.read_bytes() != path.read_bytes():
            print(f"hil campaign: note: {path} differs from {copy}; rows are matched by run_id", file=sys.stderr)
        for old in out.glob("*" + spec.COPY_SUFFIX):
            old.unlink()
        tmp = copy.with_name(copy.name + ".tmp")
        shutil.copyfile(path, tmp)
        os.replace(tmp, copy)
    report.start_meta(out, len(results.read(out)))
    outcome = engine.run(c, rows, out, workers=args.workers, scheduler=args.scheduler,
                         mode="bus" if args.bus else "inprocess", keep=keep, keep_all=args.keep_all)
    print(f"hil campaign {c.name}: {outcome.finished} runs flown in {outcome.wall_s:.1f} s "
          f"({outcome.runs_per_s:.2f} runs/s on {outcome.workers} workers), {outcome.skipped} already done, "
          f"{len(outcome.lost)} lost", flush=True)
    report.write_meta(out, outcome)
    ok = _report(out)
    if outcome.lost:
        print(f"hil campaign: {len(outcome.lost)} runs got no result; `hil campaign {path} --out {out} "
              "--resume` flies them", file=sys.stderr)
        return EXIT_LOST
    return ok


def _dry_run(c, rows) -> int:
    print(f"campaign {c.name}: scenario {c.scenario}, {len(rows)} runs")
    print("run_id            seed        sweep  settings")
    for r in rows:
        print(f"{r.run_id}  {r.seed:<10d}  {r.sweep or '-':<5}  {r.settings_json}")
    return 0


def _report(out: Path) -> int:
    """Write the report of ``out``; 0 when every population criterion holds, else 1."""
    from tools.campaign import report, results, spec

    if not results.exists(out):
        raise UsageError(f"{out}: no campaign results there (no results.parquet)")
    c = spec.load_from_dir(out)
    verdicts = report.write(c, out)
    for text, (value, ok, missing) in verdicts.items():
        left_out = f"; {missing} runs without a value, left out" if missing else ""
        print(f"  criterion {text}: {'ok' if ok else 'FAILED'} (actual "
              f"{value if value is None else f'{value:.6g}'}{left_out})")
    print(f"  report: {out / 'report.md'}")
    return 0 if all(ok for _, ok, _ in verdicts.values()) else EXIT_CRITERIA
