"""`ipmcfab protocol`: the wet protocol (hydrolysis, plating, segmentation) of a part or robot."""

from __future__ import annotations

from pathlib import Path

import typer

from ipmcfab.cli.app import app, fail, print_json, progress_bar
from ipmcfab.io import atomic_write_files

__all__ = ["protocol"]


@app.command()
def protocol(
    source: str = typer.Argument(..., help="Shape or robot preset, spec file (.toml) or mesh."),
    temperature_c: float = typer.Option(75.0, "--temperature-c", help="Hydrolysis bath (C)."),
    bath_ml: float = typer.Option(
        None, "--bath-ml", help="Volume of each bath, 1-5000 mL; default from the bounding boxes."
    ),
    cycles: int = typer.Option(None, "--cycles", help="Pt soak + reduction cycles (recipe's)."),
    out: str = typer.Option(None, "-o", "--out", help="Write the Markdown protocol here."),
    as_json: bool = typer.Option(False, "--json", help="Print the protocol as one JSON object."),
    model: str = typer.Option(None, "--model", help="Hydrolysis model: linear or parabolic."),
    acid: str = typer.Option(None, "--acid", help="Exchange acid: nitric or sulfuric."),
    develop: bool = typer.Option(False, "--develop", help="Add electroless developing."),
    counter_ion: str = typer.Option(
        None, "--counter-ion", help="Final cation exchange: Li, Na or K (recipe's)."
    ),
    hydrolysis_depth: str = typer.Option(
        None,
        "--hydrolysis-depth",
        help="Time the hydrolysis for the whole part or the electroded (active) walls.",
    ),
    witness_coupon: bool = typer.Option(
        False,
        "--witness-coupon",
        help="Add two stepped coupons to measure the rate; with -o, also write their STL "
        "(<out>.witness-coupon.stl) to print beside the part.",
    ),
    pt_price_usd_per_g: float = typer.Option(
        None, "--pt-price-usd-per-g", help="Platinum metal price (USD/g)."
    ),
    material: str = typer.Option("xr-resin", "--material", help="Material name or file."),
    recipe: str = typer.Option(
        "carrico2019", "--recipe", help="Chemistry recipe: carrico2019, kim-shahinpoor2003, file."
    ),
    printer: str = typer.Option("ipmc-printer", "--printer", help="Printer (filament size)."),
    gcode: str = typer.Option(None, "--gcode", help="G-code of the part(s): filament length."),
    regions: str = typer.Option(None, "--regions", help="For a mesh: region -> faces JSON."),
    svg: str = typer.Option(None, "--svg", help="Write the unrolled actuator drawing here."),
    set_: list[str] = typer.Option([], "--set", help="Override a shape field: key=value."),
    recipe_set: list[str] = typer.Option(
        [],
        "--recipe-set",
        help="Override a recipe field: hydrolysis.rate_um_per_min=1.1 (a measured rate).",
    ),
    mask_material: str | None = typer.Option(
        None,
        "--mask-material",
        help="The electrode gaps are printed in this mask material (e.g. fep-mask): the "
        "protocol cuts none of them. See docs/masking.md.",
    ),
    mask_mode: str | None = typer.Option(
        None,
        "--mask-mode",
        help="With --mask-material: 'through-wall' (an insulating strip, the default) or 'skin'.",
    ),
) -> None:
    """Plan hydrolysis, plating and segmentation with times, amounts, checks and safety."""
    from ipmcfab.io import note_input
    from ipmcfab.process.job import drawings, protocol_job, witness_coupon_stl
    from ipmcfab.process.options import protocol_options

    for given in (gcode, regions):
        if given is not None:
            note_input(given)  # never an output of this run
    if out is not None and Path(out).is_dir():
        fail(f"-o {out}: is a folder; give a file name such as protocol.md")
    options = protocol_options(
        temperature_c=temperature_c,
        bath_ml=bath_ml,
        cycles=cycles,
        model=model,
        acid=acid,
        develop=develop,
        counter_ion=counter_ion,
        hydrolysis_depth=hydrolysis_depth,
        witness_coupon=witness_coupon,
        pt_price_usd_per_g=pt_price_usd_per_g,
    )
    with progress_bar("protocol", enabled=not as_json) as progress:
        plan = protocol_job(
            source,
            options,
            overrides=set_,
            regions=regions,
            material=material,
            recipe=recipe,
            recipe_overrides=recipe_set,
            printer=printer,
            gcode=gcode,
            drawing=svg is not None,
            progress=progress,
            mask_material=mask_material,
            mask_mode=mask_mode,
        )
    pictures = drawings(plan) if svg is not None else {}
    text = plan.to_markdown()
    # The protocol and its drawings are written together: a bad --svg path changes no file.
    outputs: dict[Path, bytes] = {}
    if out is not None:
        outputs[Path(out)] = text.encode("utf-8")
        if witness_coupon:
            coupon = Path(out).with_suffix(".witness-coupon.stl")
            outputs[coupon] = witness_coupon_stl(recipe, recipe_set)
    for i, (name, picture) in enumerate(pictures.items()):
        target = Path(svg) if i == 0 else Path(svg).with_name(f"{Path(svg).stem}-{name}.svg")
        outputs[target] = picture.encode("utf-8")
    atomic_write_files(outputs)
    if as_json:
        print_json(plan.to_dict())
    elif out is None:
        typer.echo(text, nl=False)
    else:
        h = plan.hydrolysis
        typer.echo(
            f"{plan.name}: {len(plan.steps)} steps, {plan.total_min:.1f} min wall-clock, "
            f"{plan.hands_on_min:.1f} min hands-on; hydrolysis {h.total_min:.1f} min for "
            f"{h.depth_um:.0f} um ({plan.depth_basis}; electroded walls "
            f"{plan.active_hydrolysis.depth_um:.0f} um) -> {out}"
            + (
                f"; coupon -> {Path(out).with_suffix('.witness-coupon.stl')}"
                if witness_coupon
                else ""
            )
        )
