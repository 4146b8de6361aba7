"""`ipmcfab shape`: generate a part or robot from a spec (or check a mesh) and write its files."""

from __future__ import annotations

from typing import Any

import typer

from ipmcfab.cli.app import app, fail, print_json

__all__ = ["shape"]


def _part_lines(summary: dict[str, Any]) -> list[str]:
    box = summary["bbox_mm"]
    size = " x ".join(f"{v:.2f}" for v in box["size"])
    lines = [
        f"{summary['name']} ({summary['kind']})",
        f"  volume_mm3   {summary['volume_mm3']:.3f}"
        + (
            f"  (closed form {summary['closed_form']['volume_mm3']:.3f})"
            if "volume_mm3" in summary["closed_form"]
            else ""
        ),
        f"  area_mm2     {summary['area_mm2']:.3f}  (plated {summary['plated_area_mm2']:.3f})",
        f"  min_wall_mm  {summary['min_wall_mm']:.4f}",
        f"  bbox_mm      {size}  from {[round(v, 3) for v in box['min']]}",
        "  regions:",
    ]
    for region in summary["regions"]:
        pair = "-" if region["pair"] is None else str(region["pair"])
        lines.append(
            f"    {region['name']:<11} pair {pair:<2} {region['area_mm2']:10.3f} mm^2"
            + (f"  {region['polarity']}" if region["polarity"] else "")
        )
    check = summary["printability"]
    notes = check["errors"] + check["warnings"]
    lines.append(f"  printability on {check['printer']}: " + ("; ".join(notes) if notes else "ok"))
    for repair in summary.get("repairs", []):
        lines.append(f"  repaired: {repair}")
    return lines


@app.command()
def shape(
    spec: str = typer.Argument(
        None, help="Shape or robot spec (.toml), preset name, or mesh (STL/OBJ/PLY/3MF)."
    ),
    out: str = typer.Option("build", "-o", "--out", help="Output folder."),
    set_: list[str] = typer.Option(
        [], "--set", help="Override a spec field: key=value (robots: body.key=value)."
    ),
    printer: str = typer.Option("ipmc-printer", "--printer", help="Printer to check against."),
    regions: str = typer.Option(
        None, "--regions", help="For a mesh: JSON of region name -> face indices."
    ),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as one JSON object."),
    list_: bool = typer.Option(False, "--list", help="List the presets in shapes/ and exit."),
) -> None:
    """Generate a part (STL, region-coloured PLY, regions JSON) or a robot (plus a 3MF)."""
    from ipmcfab.geometry.report import list_presets, shape_job

    if list_:
        presets = list_presets()
        if as_json:
            print_json(presets)
        else:
            for p in presets:
                typer.echo(f"{p['name']:<18} {p['kind']:<16} {p['about']}")
        return
    if spec is None:
        fail("shape: give a SPEC (a .toml file, a preset name or a mesh), or --list")
    # No progress bar: the job takes well under a second.
    summary = shape_job(spec, out, set_, printer, None, regions)
    if as_json:
        print_json(summary)
        return
    if summary["kind"] == "robot":
        typer.echo(f"{summary['name']} (robot {summary['chain']}, {summary['length_mm']:.1f} mm)")
        for part in summary["parts"].values():
            typer.echo("\n".join(_part_lines(part)))
        for module in summary["modules"]:
            typer.echo(
                f"  module {module['letter']} {module['part']:<16} x = {module['x_mm']:.2f} mm"
            )
    else:
        typer.echo("\n".join(_part_lines(summary)))
    typer.echo("wrote " + ", ".join(summary["files"]))
