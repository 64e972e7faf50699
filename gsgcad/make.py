"""`gsgcad make`: build, analyze, molds and the design report in one atomic output folder.

DIR/parts/*.stl, DIR/molds/stage{1,2,3}/..., DIR/manifest.json (parts and stages),
DIR/analysis.json (the `analyze --json` answer), DIR/images/*.png, DIR/report.md, DIR/report.html.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from gsgcad.analysis.analyze import analyze
from gsgcad.build import part_records, write_parts
from gsgcad.geometry.checks import check_parts
from gsgcad.geometry.gripper import build_parts
from gsgcad.io.manifest import spec_record, write_manifest
from gsgcad.io.outdir import atomic_dir, check_target
from gsgcad.molds.moldset import mold_set, write_stages
from gsgcad.report.design_report import report_html, report_markdown
from gsgcad.report.palm_plot import plot_palm
from gsgcad.report.previews import exploded_stage_image, gripper_images
from gsgcad.spec import GripperSpec

STEPS = ("solids", "snap-through and grasp analysis", "molds", "files", "preview images", "report")


class Progress:
    """Step lines on stderr ("[2/6] molds"), each closed with its time; on a terminal one line that
    redraws itself; silent when `write` is None."""

    def __init__(self, write=None, tty: bool = False):
        self.write, self.tty = write, tty
        self.t0 = self.t = time.perf_counter()
        self.i = 0

    def step(self, name: str) -> None:
        self._close()
        self.i += 1
        self.t = time.perf_counter()
        if self.write:
            bar = "#" * self.i + "." * (len(STEPS) - self.i)
            self.write(f"\r[{bar}] {self.i}/{len(STEPS)} {name:<40}" if self.tty else f"[{self.i}/{len(STEPS)}] {name}")

    def _close(self) -> None:
        if self.write and self.i and not self.tty:
            self.write(f"      {time.perf_counter() - self.t:.1f} s")

    def done(self) -> None:
        self._close()
        if self.write:
            self.write(f"\rdone in {time.perf_counter() - self.t0:.1f} s" + " " * 40 if self.tty
                       else f"done in {time.perf_counter() - self.t0:.1f} s")


def make(spec: GripperSpec, output: str | Path, spec_file: str | Path | None = None, force: bool = False,
         level: str | None = None, tolerance: float | None = None, progress: Progress | None = None) -> dict:
    """Everything for one spec; returns the combined summary (manifest and analysis)."""
    progress = progress or Progress()
    check_target(output, force)
    progress.step(STEPS[0])
    parts = build_parts(spec)
    facts = check_parts(spec, parts)
    progress.step(STEPS[1])
    analysis, run, _ = analyze(spec, level=level, tolerance=tolerance)
    progress.step(STEPS[2])
    stages = mold_set(spec)
    with atomic_dir(output, force) as tmp:
        progress.step(STEPS[3])
        write_parts(parts, tmp)
        manifest = write_manifest(tmp / "manifest.json", {
            "spec": spec_record(spec_file, spec), "name": spec.name,
            "parts": part_records(spec, facts), "stages": write_stages(stages, tmp)})
        (tmp / "analysis.json").write_text(json.dumps(analysis, indent=2) + "\n")
        progress.step(STEPS[4])
        img = tmp / "images"
        img.mkdir()
        images = {k: f"images/{v}" for k, v in
                  gripper_images(spec, parts, analysis.get("finger_opening_deg"), img).items()}
        plot_palm(analysis, run.point, str(img / "path.png"), run.pressure, run.vacuum)
        images["path"] = "images/path.png"
        for cs in stages:
            name = f"stage{cs.stage.number}"
            exploded_stage_image(cs.stage, str(img / f"{name}.png"))
            images[name] = f"images/{name}.png"
        progress.step(STEPS[5])
        md = report_markdown(spec, analysis, manifest, images)
        (tmp / "report.md").write_text(md)
        (tmp / "report.html").write_text(report_html(md, tmp))
    progress.done()
    return {"manifest": manifest, "analysis": analysis}
