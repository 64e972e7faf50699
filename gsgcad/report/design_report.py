"""The design report: `report.md` (images beside it) and a self-contained `report.html` (images
inlined), from what `gsgcad make` computed: spec, metrics with their model and error, plots, grasp
table, pour table per stage, demolding order, previews."""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

import yaml

from gsgcad import __version__
from gsgcad.analysis.grasp import NO_ESTIMATE
from gsgcad.report.analysis_text import ROWS, error_text, onset_lines, own_estimates, value_text
from gsgcad.spec import GripperSpec, spec_to_dict


def report_markdown(spec: GripperSpec, analysis: dict, manifest: dict, images: dict[str, str]) -> str:
    m = analysis["model"]
    err = "unknown" if m["estimated_rel_error"] is None else f"{m['estimated_rel_error']:.2g}"
    out = [f"# {spec.name}: GSG gripper design report", "",
           f"gsgcad {__version__}; spec `{manifest['spec']['file']}` (sha256 {manifest['spec']['sha256'][:12]}).", ""]
    out += ["## Predicted behaviour", "",
            f"Model: **{m['level']}** level, {m['resolution']} elements; estimated relative error **{err}** "
            f"(discretisation {value_text(m['discretisation_rel_error'])}, model form {value_text(m['model_form_rel_error'])}: "
            f"{m['model_form_source']}); tolerance {m['tolerance']:g} "
            f"{'met' if m['tolerance_met'] else '**not met**'}; {own_estimates(m)}; {m['wall_time_s']:.3g} s.", "",
            "| metric | value | est. error |", "|---|---|---|"]
    bar = lambda e, unit: "—" if e is None else f"{e} {unit}".strip()  # noqa: E731
    out += [f"| {label} | {value_text(analysis.get(key), unit)} | {bar(error_text(analysis, key), unit)} |"
            for key, label, unit in ROWS if key in analysis]
    notes = ([analysis["bistability_note"]] if analysis.get("bistability_note") else []) + onset_lines(analysis)
    out += [""] + [f"{line[0].upper()}{line[1:]}." for line in notes]
    out += ["", f"![palm-centre path]({images['path']})", ""]
    if analysis["objects"]:
        out += ["## Grasp", "", "| object | mode | holding N | sideways N | safety factor | feasible | note |",
                "|---|---|---|---|---|---|---|"]
        out += [f"| {o['name']} | {o['grasp_mode'] or '—'} | {o['holding_force_N']:.3g} | {o['sideways_force_N']:.3g} | "
                f"{o['safety_factor']:.3g} | {'yes' if o['feasible'] else 'no'} | {o.get('reason') or ''} |"
                for o in analysis["objects"]]
        out += ["", f"Holding and sideways forces: {NO_ESTIMATE}.", ""]
    out += ["## Parts", "", "| part | material | volume mm³ | mass g | file |", "|---|---|---|---|---|"]
    out += [f"| {p['name']} | {p['material']} | {p['volume_mm3']:.1f} | {p['mass_g']:.2f} | `{p['file']}` |"
            for p in manifest["parts"]]
    out += ["", f"![closed]({images['closed']})" + (f" ![open]({images['open']})" if "open" in images else ""), ""]
    out += ["## Casting", "", "| stage | casts | material | pour ml | part A g | part B g |", "|---|---|---|---|---|---|"]
    out += [f"| {s['stage']} | {s['casts']} | {s['material']} | {s['pour_volume_ml']:.2f} | {s['mix_g']['A']:.2f} | "
            f"{s['mix_g']['B']:.2f} |" for s in manifest["stages"]]
    out += ["", "Mix masses include 10 % excess. Cure each stage at 35 °C for 24 h (PLA molds are fine below its "
            "Tg ≈ 55 °C; some SLA resins inhibit platinum-cure silicone).", ""]
    for s in manifest["stages"]:
        inserts = ", ".join(i["name"] for i in s["inserts"]) or "none"
        out += [f"### Stage {s['stage']}: {s['casts']}", "", f"Inserts: {inserts}. Demolding order:", ""]
        out += [f"{p['order']}. `{p['name']}` — pull along {p['pull']} ({p.get('release', 'slide')}); "
                f"print `{p.get('print_file', p['file'])}`" for p in sorted(s["pieces"], key=lambda p: p["order"])]
        picture = images["stage%d" % s["stage"]]
        out += ["", f"![stage {s['stage']}]({picture})", ""]
    out += ["## Spec", "", "```yaml", yaml.safe_dump(spec_to_dict(spec), sort_keys=False).rstrip(), "```", "",
            "## What the predictions do not capture", "",
            "Rate effects and viscoelasticity of the silicone, gravity, friction between the palm and the object, "
            "manufacturing scatter (the paper saw one joint differ from the other two), fatigue, and finger "
            "bending (the grasp model takes fingers as rigid levers on the rim).", ""]
    return "\n".join(out)


def report_html(markdown: str, folder: Path) -> str:
    """A self-contained HTML page of the markdown report (tables, headings, lists, code, inlined PNGs)."""
    body, in_table, in_code, in_list = [], False, False, False
    for line in markdown.splitlines():
        if line.startswith("```"):
            body.append("</pre>" if in_code else "<pre>")
            in_code = not in_code
            continue
        if in_code:
            body.append(html.escape(line))
            continue
        if in_table and not line.startswith("|"):
            body.append("</table>")
            in_table = False
        if in_list and not re.match(r"\d+\. ", line):
            body.append("</ol>")
            in_list = False
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            if set("".join(cells)) <= set("-"):
                continue
            tag = "th" if not in_table else "td"
            if not in_table:
                body.append("<table>")
                in_table = True
            body.append("<tr>" + "".join(f"<{tag}>{_inline(c, folder)}</{tag}>" for c in cells) + "</tr>")
        elif line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            body.append(f"<h{level}>{_inline(line[level:].strip(), folder)}</h{level}>")
        elif re.match(r"\d+\. ", line):
            if not in_list:
                body.append("<ol>")
                in_list = True
            body.append(f"<li>{_inline(line.split('. ', 1)[1], folder)}</li>")
        elif line.strip():
            body.append(f"<p>{_inline(line, folder)}</p>")
    if in_table:
        body.append("</table>")
    if in_list:
        body.append("</ol>")
    style = ("body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em}"
             "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:.2em .6em}"
             "img{max-width:48%}pre{background:#f4f4f4;padding:1em}")
    return f"<!doctype html><html><head><meta charset='utf-8'><title>gsgcad report</title><style>{style}</style></head><body>\n" \
           + "\n".join(body) + "\n</body></html>\n"


def _inline(text: str, folder: Path) -> str:
    def img(m):
        data = base64.b64encode((folder / m.group(2)).read_bytes()).decode()
        return f"<img alt='{html.escape(m.group(1))}' src='data:image/png;base64,{data}'>"

    parts = re.split(r"(!\[[^\]]*\]\([^)]+\))", text)
    out = []
    for p in parts:
        mm = re.fullmatch(r"!\[([^\]]*)\]\(([^)]+)\)", p)
        if mm:
            out.append(img(mm))
        else:
            s = html.escape(p)
            s = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", s)
            s = re.sub(r"`(.+?)`", r"<code>\1</code>", s)
            out.append(s)
    return "".join(out)
