"""Command line: parse, call the API, print, map errors to exit codes (DESIGN.md §5).

0 ok; 2 bad input (one line, no traceback); 3 the analysis could not reach an answer; 1 a bug.
Each command is a small function `_cmd_<name>(args) -> int`; the API does the work.
"""

from __future__ import annotations

import argparse
import json
import sys

from gsgcad import __version__
from gsgcad.errors import AnalysisError, InputError


class _Parser(argparse.ArgumentParser):
    """argparse that reports bad options as one line and exit 2 (its default is usage + exit 2)."""

    def error(self, message: str):  # noqa: D401 - argparse hook
        raise InputError(f"{self.prog}: {message}")


def _cmd_build(args) -> int:
    from gsgcad.build import build
    from gsgcad.spec import load_spec

    spec = load_spec(args.spec)
    manifest = build(spec, args.output, spec_file=args.spec, force=args.force)
    if args.json:
        print(json.dumps(manifest, indent=2))
    else:
        for p in manifest["parts"]:
            print(f"{p['name']:<8} {p['volume_mm3']:>10.1f} mm3 {p['mass_g']:>8.2f} g  {p['material']:<15} {p['file']}")
        print(f"wrote {args.output}")
    return 0


def _cmd_optimize(args) -> int:
    from gsgcad.design.optimize import optimize
    from gsgcad.design.report import target_rows, write_outputs
    from gsgcad.design.run import load_run
    from gsgcad.errors import GeometryError
    from gsgcad.io.manifest import spec_record, write_manifest
    from gsgcad.io.outdir import atomic_dir, check_target
    from gsgcad.molds.moldset import mold_set, write_stages

    run = load_run(args.run_file)
    check_target(args.output, args.force)  # refuse a bad output folder before the work, not after
    outcome = optimize(run)
    try:
        stages = mold_set(outcome.spec)
    except GeometryError as e:
        # the optimum stands on its own; a mold the mold builder cannot make is its bug, said here
        stages = None
        print(f"warning: molds not written: {e}", file=sys.stderr)
    with atomic_dir(args.output, args.force) as tmp:
        write_outputs(outcome, tmp)
        if stages is not None:
            record = spec_record(tmp / "optimized.yaml", outcome.spec) | {"file": "optimized.yaml"}
            write_manifest(tmp / "manifest.json", {"spec": record, "name": outcome.spec.name,
                                                   "stages": write_stages(stages, tmp)})
    for name, side, bound, v, margin, _ in target_rows(outcome):
        print(f"{name:<24} {side} {bound:<10g} verified {v:<10.4g} margin {margin:.3g}")
    print(f"wrote {args.output} ({outcome.wall_time_s:.1f} s)")
    return 0


def _cmd_molds(args) -> int:
    from gsgcad.molds import write_molds
    from gsgcad.spec import load_spec

    spec = load_spec(args.spec)
    manifest = write_molds(spec, args.output, spec_file=args.spec, force=args.force)
    if args.json:
        print(json.dumps(manifest, indent=2))
    else:
        print(f"{'stage':<6}{'casts':<9}{'material':<16}{'pieces':>7}{'pour ml':>9}{'A g':>8}{'B g':>8}")
        for s in manifest["stages"]:
            print(f"{s['stage']:<6}{s['casts']:<9}{s['material']:<16}{len(s['pieces']):>7}"
                  f"{s['pour_volume_ml']:>9.2f}{s['mix_g']['A']:>8.2f}{s['mix_g']['B']:>8.2f}")
        print(f"wrote {args.output}")
    return 0


def _cmd_frame(args) -> int:
    from gsgcad.mechanics import analyze_frame
    from gsgcad.mechanics.frame import load_case

    case = load_case(args.case)
    answer = analyze_frame(case)
    if args.json:
        print(json.dumps(answer, indent=2))
    else:
        from gsgcad.report.text import frame_summary

        print(frame_summary(answer))
        if args.plot:
            from gsgcad.report.plots import plot_path

            plot_path(answer, args.plot)
    return 0 if answer["status"] == "ok" else 3


def _cmd_analyze(args) -> int:
    from gsgcad.analysis.analyze import analyze
    from gsgcad.spec import load_spec

    spec = load_spec(args.spec)
    _check_tolerance(args.tolerance)
    outputs = [p for p in (args.plot, args.export_frame) if p]
    for p in outputs:
        _writable(p)
    result, run, grasps = analyze(spec, level=args.level, tolerance=args.tolerance)
    if args.export_frame:
        from gsgcad.analysis.palm_arch import arch_case

        _write_atomic(args.export_frame, json.dumps(arch_case(spec, run.resolution if run.level == "arch" else 32), indent=1))
    if args.plot:
        from gsgcad.report.palm_plot import plot_palm

        plot_palm(result, run.point, args.plot, run.pressure, run.vacuum)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        from gsgcad.analysis.grasp import grasp_table
        from gsgcad.report.analysis_text import analysis_summary

        print(analysis_summary(result))
        if grasps:
            print(grasp_table(grasps))
        elif result["objects"]:
            print(f"grasp: {result['objects'][0]['reason']}")
    return 0


def _cmd_bench(args) -> int:
    from pathlib import Path

    from gsgcad.analysis.bench import bench, bench_table, write_level_errors
    from gsgcad.io.outdir import atomic_dir, check_target
    from gsgcad.spec import load_spec

    templates = Path(__file__).resolve().parents[1] / "templates"
    spec = load_spec(args.spec or templates / "gsg_paper.yaml")
    # the other templates: geometries no level's constants were fitted on
    held_out = {s.name: s for s in map(load_spec, sorted(templates.glob("*.yaml"))) if s.name != spec.name}
    if args.output:
        check_target(args.output, args.force)
    progress = (lambda msg: None) if args.json else (lambda msg: print(f"... {msg}", file=sys.stderr, flush=True))
    result = bench(spec, repeat=args.repeat, progress=progress, held_out=held_out)
    if args.output:
        from gsgcad.report.bench_plot import plot_bench

        with atomic_dir(args.output, args.force) as tmp:
            (tmp / "bench.json").write_text(json.dumps(result, indent=1) + "\n")
            (tmp / "bench.txt").write_text(bench_table(result) + "\n")
            plot_bench(result, str(tmp / "bench.png"))
    if args.calibrate:
        write_level_errors(result["level_errors"])
    print(json.dumps(result, indent=1) if args.json else bench_table(result))
    return 0


def _cmd_sweep(args) -> int:
    from gsgcad.design.sweep import progress_printer, run_sweep
    from gsgcad.design.sweep_file import load_sweep

    sweep = load_sweep(args.sweep_file)
    if args.resume and args.force:
        raise InputError("--resume and --force: choose one (--resume keeps the recorded points, --force discards them)")
    if args.workers is not None and (args.workers < 1 or args.scheduler):
        raise InputError("--workers: a positive count of local workers, and only without --scheduler")
    try:
        result = run_sweep(sweep, args.output, scheduler=args.scheduler, workers=args.workers, force=args.force,
                           resume=args.resume, progress=progress_printer(sys.stderr))
    except KeyboardInterrupt:
        print(f"interrupted: the finished points are in {args.output}/results.csv; "
              f"rerun with --resume to go on", file=sys.stderr)
        return 130
    counts = ", ".join(f"{result.count(s)} {s}" for s in ("ok", "analysis_failed", "invalid", "error"))
    print(f"{len(result.rows)} points ({result.ran} run now): {counts}")
    print(f"wrote {args.output}")
    if result.count("error"):
        print(f"error: {result.count('error')} points hit a bug (status error in results.csv); "
              f"--resume runs them again", file=sys.stderr)
        return 1
    return 0


def _cmd_make(args) -> int:
    from gsgcad.make import Progress, make
    from gsgcad.spec import load_spec

    spec = load_spec(args.spec)
    _check_tolerance(args.tolerance)
    tty = sys.stderr.isatty()
    write = None if args.quiet else (lambda s: print(s, end="" if tty and s.startswith("\r") else "\n",
                                                     file=sys.stderr, flush=True))
    summary = make(spec, args.output, spec_file=args.spec, force=args.force, level=args.level,
                   tolerance=args.tolerance, progress=Progress(write, tty))
    if tty and write:
        print(file=sys.stderr)
    if args.json:
        print(json.dumps(summary, indent=2))
    elif not args.quiet:
        print(f"wrote {args.output}: parts/, molds/, report.html, report.md, analysis.json, manifest.json")
    return 0


def _check_tolerance(tol: float | None) -> None:
    if tol is not None and not (1e-4 <= tol <= 0.5):
        raise InputError(f"--tolerance: must be between 1e-4 and 0.5, got {tol:g}")


def _writable(path: str) -> None:
    from pathlib import Path

    parent = Path(path).resolve().parent
    if not parent.is_dir():
        raise InputError(f"{path}: folder {parent} does not exist")
    if Path(path).is_dir():
        raise InputError(f"{path}: is a folder")


def _write_atomic(path: str, text: str) -> None:
    import os
    import tempfile
    from pathlib import Path

    fd, tmp = tempfile.mkstemp(dir=Path(path).resolve().parent, prefix=".tmp-")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="gsgcad", description="Design, verify and mold GSG snap-through soft grippers.")
    p.add_argument("--version", action="version", version=f"gsgcad {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    b = sub.add_parser("build", help="gripper solids: DIR/parts/*.stl and DIR/manifest.json")
    b.add_argument("spec")
    b.add_argument("-o", "--output", required=True)
    b.add_argument("--force", action="store_true", help="replace an existing output folder")
    b.add_argument("--json", action="store_true")
    b.set_defaults(run=_cmd_build)

    mk = sub.add_parser("make", help="build, analyze, molds and the design report in one folder")
    mk.add_argument("spec")
    mk.add_argument("-o", "--output", required=True)
    mk.add_argument("--force", action="store_true", help="replace an existing output folder")
    mk.add_argument("--json", action="store_true", help="print the combined summary")
    mk.add_argument("--quiet", action="store_true", help="no progress")
    mk.add_argument("--level", choices=["arch", "shell"])
    mk.add_argument("--tolerance", type=float)
    mk.set_defaults(run=_cmd_make)

    a = sub.add_parser("analyze", help="snap-through and grasp metrics of a spec")
    a.add_argument("spec")
    a.add_argument("--json", action="store_true")
    a.add_argument("--level", choices=["arch", "shell"])
    a.add_argument("--tolerance", type=float, help="wanted relative error (default: the spec's, 0.01)")
    a.add_argument("--plot", metavar="FILE.png")
    a.add_argument("--export-frame", metavar="FILE.json", help="write the arch model as a frame case (1 N at the palm centre)")
    a.set_defaults(run=_cmd_analyze)

    be = sub.add_parser("bench", help="speed against error of every model level (reference: felupe)")
    be.add_argument("--spec", help="default template: templates/gsg_paper.yaml")
    be.add_argument("--json", action="store_true")
    be.add_argument("-o", "--output", help="folder for bench.json, bench.txt and bench.png")
    be.add_argument("--force", action="store_true")
    be.add_argument("--repeat", type=int, default=3, help="runs per row; the median time is reported")
    be.add_argument("--calibrate", action="store_true",
                    help="store the measured model-form errors for analyze's error estimate (developers)")
    be.set_defaults(run=_cmd_bench)

    sw = sub.add_parser("sweep", help="design charts: metrics over 1-3 spec fields on dask (DIR/results.csv, "
                                      "results.parquet, plots/)")
    sw.add_argument("sweep_file", metavar="RUN", help="sweep file (YAML), e.g. sweeps/wall_rise.yaml")
    sw.add_argument("-o", "--output", metavar="DIR", required=True)
    sw.add_argument("--scheduler", metavar="ADDRESS", help="a running dask scheduler (default: a local cluster)")
    sw.add_argument("--workers", type=int, help="local worker processes (default: one per core)")
    sw.add_argument("--force", action="store_true", help="replace an existing output folder")
    sw.add_argument("--resume", action="store_true",
                    help="go on with the sweep in DIR: skip the points it has recorded (a new DIR starts fresh)")
    sw.set_defaults(run=_cmd_sweep)

    o = sub.add_parser("optimize", help="tune a spec to a run's targets: optimized.yaml, report.md, history.csv, molds")
    o.add_argument("run_file", metavar="RUN")
    o.add_argument("-o", "--output", required=True)
    o.add_argument("--force", action="store_true", help="replace an existing output folder")
    o.set_defaults(run=_cmd_optimize)

    mo = sub.add_parser("molds", help="three-stage molds: DIR/molds/stage{1,2,3}/*.stl and DIR/manifest.json")
    mo.add_argument("spec")
    mo.add_argument("-o", "--output", required=True)
    mo.add_argument("--force", action="store_true", help="replace an existing output folder")
    mo.add_argument("--json", action="store_true")
    mo.set_defaults(run=_cmd_molds)

    f = sub.add_parser("frame", help="equilibrium path of any planar frame (case JSON)")
    f.add_argument("case")
    f.add_argument("--json", action="store_true")
    f.add_argument("--plot", metavar="FILE.png")
    f.set_defaults(run=_cmd_frame)
    return p


def main(argv: list[str] | None = None) -> int:
    try:
        args = _parser().parse_args(argv)
        code = args.run(args)
        sys.stdout.flush()  # here, so a closed pipe is caught below, not at interpreter exit
        return code
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except AnalysisError as e:
        print(f"analysis failed: {e}", file=sys.stderr)
        return 3
    except BrokenPipeError:
        # the reader (`| head`) left: not an error of ours; stdout is dropped so Python's exit
        # flush does not raise again
        sys.stdout = None
        return 0
