"""The bench steps of the wet work, from the computed amounts, in order.

Each builder returns :class:`Step` values without start times; :func:`number_steps` adds the
numbers and the cumulative start offsets. Safety notes are written once here and reused.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ipmcfab.process.hydrolysis import Bath, Conversion, HydrolysisTime
from ipmcfab.process.plating import PlatingPlan
from ipmcfab.process.segmentation import Segmentation
from ipmcfab.specs.chemistry import ChemistryRecipe

__all__ = [
    "Reagent",
    "Step",
    "SAFETY",
    "hydrolysis_steps",
    "plating_steps",
    "finishing_steps",
    "number_steps",
]

SAFETY = {
    "koh": "Hot KOH/DMSO: corrosive and at 75 C; DMSO carries dissolved chemicals through skin. "
    "Nitrile gloves (change when splashed), goggles, lab coat; dissolve KOH slowly, it heats.",
    "nitric": "Nitric acid: corrosive oxidiser with toxic fumes; work in a fume hood, add acid "
    "to water, and never let it meet DMSO or other organics (rinse the part first).",
    "acid": "Hydrochloric acid: corrosive fumes; fume hood, add acid to water, gloves and "
    "goggles; keep it away from NaBH4 (hydrogen).",
    "nabh4": "NaBH4 gives hydrogen: flammable gas, no flames or sparks, an open vessel in a "
    "fume hood; never cap it. Make the solution fresh; it reacts with acids violently.",
    "pt": "Platinum ammine salts are sensitisers: gloves, no dust; collect all Pt waste for "
    "recovery.",
    "hydrazine": "Hydrazine and hydroxylamine are toxic and suspected carcinogens: fume hood, "
    "gloves, separate waste.",
    "blade": "Scribing: cut away from the hands on a fixed part; Pt dust is collected, not blown.",
}


@dataclass(frozen=True)
class Reagent:
    """A reagent of a step: name, amount and unit, and a note (how to make it up)."""

    name: str
    amount: float
    unit: str
    note: str = ""


@dataclass(frozen=True)
class Step:
    """One step of the protocol.

    number : 1-based (0 until numbered). stage : "hydrolysis", "plating", "segmentation".
    duration_min : wall-clock time. hands_on_min : attended time within it.
    temperature_c : bath temperature (None for a bench step). start_min : offset of its start
    from the protocol start (set by :func:`number_steps`). reagents : what goes in.
    instructions : what to do. check : what to check before the next step. safety : notes.
    schedule : timed additions within the step, (minute, text).
    """

    title: str
    stage: str
    duration_min: float
    hands_on_min: float
    temperature_c: float | None
    reagents: tuple[Reagent, ...]
    instructions: str
    check: str = ""
    safety: tuple[str, ...] = ()
    schedule: tuple[tuple[float, str], ...] = ()
    number: int = 0
    start_min: float = 0.0


def _bath_step(recipe: ChemistryRecipe, time: HydrolysisTime, bath: Bath, coupons: bool) -> Step:
    hy = recipe.hydrolysis
    coupon = (
        " Put the two witness coupons in beside the part(s), tagged 1 and 2." if coupons else ""
    )
    return Step(
        "Make up and heat the hydrolysis bath",
        "hydrolysis",
        hy.setup_hands_on_min,
        hy.setup_hands_on_min,
        time.temperature_c,
        (
            Reagent("deionized water", bath.water_ml, "mL", f"{bath.water_g:.1f} g"),
            Reagent(
                "KOH pellets",
                bath.koh_pellets_g,
                "g",
                f"{hy.koh_pellet_assay_pct:g} % assay = {bath.koh_g:.1f} g KOH",
            ),
            Reagent("DMSO", bath.dmso_ml, "mL", f"{bath.dmso_g:.1f} g"),
        ),
        f"Dissolve the KOH in the water, then add the DMSO: {bath.volume_ml:.0f} mL, "
        f"{bath.mass_g:.1f} g of {hy.koh_wt_pct:g}/{hy.dmso_wt_pct:g}/{hy.water_wt_pct:g} "
        f"wt% KOH/DMSO/water (volume from the {bath.volume_basis}). Cover and heat to "
        f"{time.temperature_c:g} C.{coupon}",
        f"bath at {time.temperature_c:g} C +/- 2 C",
        (SAFETY["koh"],),
    )


def _hydrolysis_step(
    recipe: ChemistryRecipe, time: HydrolysisTime, deepest: str, coupons: bool
) -> Step:
    hy = recipe.hydrolysis
    schedule: tuple[tuple[float, str], ...] = ()
    if coupons:
        schedule = tuple(
            (
                f * time.reaction_min,
                f"take out witness coupon {i}, rinse it in water and note the time",
            )
            for i, f in enumerate(hy.coupon_pull_fractions, start=1)
        )
    low, high = sorted(time.total_band_min)
    band = (
        f" Over Ea {time.activation_band_kj_per_mol[0]:g}-"
        f"{time.activation_band_kj_per_mol[1]:g} kJ/mol the total would be {low:.0f}-"
        f"{high:.0f} min."
        if high - low > 1e-6
        else ""
    )
    return Step(
        "Hydrolyse (functionalize)",
        "hydrolysis",
        time.total_min,
        recipe.protocol.transfer_hands_on_min * (1 + len(schedule)),
        time.temperature_c,
        (),
        f"Immerse the part(s) fully, covered, for {time.total_min:.1f} min "
        f"({time.reaction_min:.1f} min for {time.depth_um:.0f} um + {time.dwell_min:g} min "
        f"dwell). Deepest point: {deepest}. Model: {time.description}.{band}",
        "",
        (SAFETY["koh"],),
        schedule,
    )


def _check_step(recipe: ChemistryRecipe, conv: Conversion) -> Step:
    hy, pr = recipe.hydrolysis, recipe.protocol
    return Step(
        "Check conversion: methylene blue and dry mass",
        "hydrolysis",
        hy.stain_min + pr.check_hands_on_min,
        pr.check_hands_on_min,
        None,
        (
            Reagent(
                "methylene blue",
                hy.stain_methylene_blue_g_per_l * hy.stain_ml / 1000.0,
                "g",
                f"in {hy.stain_ml:g} mL water ({hy.stain_methylene_blue_g_per_l:g} g/L)",
            ),
        ),
        f"Stain a cut sliver or a coupon printed beside the part for {hy.stain_min:g} min; "
        "only converted (ionomeric) material dyes.",
        f"the cut face is blue through its whole section; dry mass up by "
        f"{conv.dry_mass_gain_g:.3f} g ({conv.dry_mass_gain_pct:.1f} %) if weighed dry "
        "before and after. If not, return to the bath.",
    )


def _coupon_step(recipe: ChemistryRecipe, time: HydrolysisTime) -> Step:
    hy, pr = recipe.hydrolysis, recipe.protocol
    t1, t2 = (f * time.reaction_min for f in hy.coupon_pull_fractions)
    steps = ", ".join(f"{t:g}" for t in hy.coupon_steps_mm)
    return Step(
        "Measure the witness coupons: the rate and the kinetics",
        "hydrolysis",
        hy.stain_min + 2 * pr.check_hands_on_min,
        2 * pr.check_hands_on_min,
        None,
        (),
        f"The two coupons are stepped bars {hy.coupon_width_mm:g} mm wide, steps {steps} mm "
        f"thick and {hy.coupon_step_length_mm:g} mm long each, printed beside the part in the "
        f"same job. Cut each across its thickest step, stain the cut face with methylene blue "
        f"for {hy.stain_min:g} min and measure the blue (converted) depth from each face, x1 "
        f"(coupon 1, out at {t1:.0f} min) and x2 (coupon 2, out at {t2:.0f} min), in um. The "
        f"rate is x2 / {t2:.0f} min; enter it as the recipe's hydrolysis.rate_um_per_min for "
        "the next part. x2 / x1 near "
        f"{t2 / t1:.0f} means a linear front (model linear), near {(t2 / t1) ** 0.5:.0f} a "
        "diffusion-limited one (model parabolic).",
        "both coupons still have an unstained core in the thickest step (else the front "
        "passed it: use a thicker step)",
    )


def hydrolysis_steps(
    recipe: ChemistryRecipe,
    time: HydrolysisTime,
    bath: Bath,
    conv: Conversion,
    deepest: str,
    coupons: bool = False,
) -> list[Step]:
    """Bath preparation, hydrolysis, rinses, staining check; the witness coupons if asked."""
    hy, pr = recipe.hydrolysis, recipe.protocol
    steps = [
        _bath_step(recipe, time, bath, coupons),
        _hydrolysis_step(recipe, time, deepest, coupons),
    ]
    for i in range(hy.rinse_count):
        steps.append(
            Step(
                f"Rinse {i + 1} of {hy.rinse_count} in deionized water",
                "hydrolysis",
                hy.rinse_min,
                pr.transfer_hands_on_min,
                hy.rinse_temperature_c,
                (Reagent("deionized water", bath.volume_ml, "mL"),),
                "Move the part to fresh deionized water (same volume as the bath).",
            )
        )
    steps.append(_check_step(recipe, conv))
    if coupons:
        steps.append(_coupon_step(recipe, time))
    return steps


def _rinse(recipe: ChemistryRecipe, v: float, title: str, text: str, check: str = "") -> Step:
    pl, pr = recipe.plating, recipe.protocol
    return Step(
        title,
        "plating",
        pl.rinse_min,
        pr.transfer_hands_on_min + (pr.check_hands_on_min if check else 0.0),
        pl.rinse_temperature_c,
        (Reagent("deionized water", v, "mL"),),
        text,
        check,
    )


def _acid_step(recipe: ChemistryRecipe, plan: PlatingPlan) -> Step:
    pl, pr = recipe.plating, recipe.protocol
    return Step(
        f"Acid exchange in {plan.acid_wt_pct:g} wt% {plan.acid} acid",
        "plating",
        plan.acid_min,
        pr.mix_hands_on_min + pr.transfer_hands_on_min,
        pl.acid_temperature_c,
        (Reagent(f"{plan.acid_wt_pct:g} wt% {plan.acid} acid", plan.bath_ml, "mL"),),
        f"K+ -> H+ before any change of the counter-ion (paper, Methods), for "
        f"{plan.acid_min:.0f} min (at least {pl.acid_min:g} min, longer for a deep part: "
        "depth^2 / D).",
        "",
        (SAFETY["nitric"],),
    )


def _soak_step(recipe: ChemistryRecipe, plan: PlatingPlan, c: int) -> Step:
    pl, pr = recipe.plating, recipe.protocol
    basis = (
        f"{pl.salt_concentration_mol_per_l:g} M = {plan.salt_g_per_l:.1f} g/L"
        if plan.salt_basis == "concentration"
        else f"the area rule, {pl.area_dose_mg_pt_per_cm2:g} mg Pt per cm^2 of membrane = "
        f"{plan.salt_g_per_l:.2f} g/L"
    )
    reagents = [
        Reagent(
            "tetraammineplatinum(II) chloride monohydrate",
            plan.salt_g_per_cycle,
            "g",
            f"{basis}; {plan.pt_g_per_cycle:.3f} g Pt",
        ),
        Reagent("deionized water", plan.bath_ml, "mL"),
    ]
    if plan.nh4oh_ml_per_cycle > 0:
        reagents.append(
            Reagent(
                f"NH4OH {pl.nh4oh_wt_pct:g} wt%",
                plan.nh4oh_ml_per_cycle,
                "mL",
                "added to the dissolved salt, to neutralise (Kim & Shahinpoor)",
            )
        )
    low, high = pl.soak_ph_range
    return Step(
        f"Cycle {c}/{plan.cycles}: platinum salt soak",
        "plating",
        pl.soak_min,
        pr.mix_hands_on_min + pr.transfer_hands_on_min,
        pl.soak_temperature_c,
        tuple(reagents),
        f"Soak {pl.soak_min:g} min (source: {pl.soak_range_min[0]:g}-"
        f"{pl.soak_range_min[1]:g} min). The part can take up at most "
        f"{plan.surface_capacity_pt_g * 1e3:.1f} mg Pt in its surface layer "
        f"({plan.capacity_pt_g * 1e3:.1f} mg over its whole ion-exchange capacity).",
        f"pH paper on the soak reads {low:g}-{high:g}",
        (SAFETY["pt"],),
    )


def _reduce_step(recipe: ChemistryRecipe, plan: PlatingPlan, c: int) -> Step:
    pl, pr = recipe.plating, recipe.protocol
    additions = list(plan.reduction) + ([plan.completion] if plan.completion else [])
    schedule = tuple(
        (
            a.at_min,
            f"add {a.solution_ml:.2f} mL {a.reagent} ({a.active_g:.3f} g NaBH4), "
            f"bath at {a.temperature_c:.0f} C"
            + (
                f" (completion dose; stir {plan.completion_min:g} min at that temperature)"
                if a is plan.completion
                else ""
            ),
        )
        for a in additions
    )
    return Step(
        f"Cycle {c}/{plan.cycles}: reduce with NaBH4",
        "plating",
        plan.reduction_min,
        pr.transfer_hands_on_min + pr.addition_hands_on_min * len(additions),
        pl.reduction_start_temperature_c,
        (
            Reagent("deionized water", plan.bath_ml, "mL", "stirred"),
            Reagent(
                f"NaBH4 solution {pl.nabh4_solution_wt_pct:g} wt%",
                sum(a.solution_ml for a in additions),
                "mL",
                f"{plan.nabh4_g_per_cycle:.3f} g NaBH4 in {len(plan.reduction)} additions"
                + (" and a completion dose" if plan.completion else "")
                + f"; stoichiometric need {plan.nabh4_needed_g * 1e3:.2f} mg",
            ),
        ),
        f"Ramp {pl.reduction_start_temperature_c:g} -> "
        f"{pl.reduction_end_temperature_c:g} C over {pl.reduction_min:g} min, adding "
        f"NaBH4 every {pl.nabh4_interval_min:g} min from the start to the end of the ramp.",
        "the surface turns grey-black (Pt)",
        (SAFETY["nabh4"],),
        schedule,
    )


def _hcl_step(recipe: ChemistryRecipe, plan: PlatingPlan, c: int) -> Step:
    pl, pr = recipe.plating, recipe.protocol
    return Step(
        f"Cycle {c}/{plan.cycles}: wash in {pl.hcl_wash_normality:g} N HCl",
        "plating",
        plan.hcl_wash_min,
        pr.mix_hands_on_min + pr.transfer_hands_on_min,
        pl.rinse_temperature_c,
        (
            Reagent("hydrochloric acid 37 wt%", plan.hcl_concentrated_ml, "mL", "into the water"),
            Reagent("deionized water", plan.bath_ml - plan.hcl_concentrated_ml, "mL"),
        ),
        "Soak in dilute HCl to remove borate and left-over ammine (Kim & Shahinpoor).",
        "",
        (SAFETY["acid"],),
    )


def _develop_step(recipe: ChemistryRecipe, plan: PlatingPlan) -> Step:
    pl, pr = recipe.plating, recipe.protocol
    schedule = tuple(
        (a.at_min, f"add {a.solution_ml:.2f} mL {a.reagent}, bath at {a.temperature_c:.0f} C")
        for a in plan.develop
    )
    return Step(
        "Electroless developing (secondary plating)",
        "plating",
        pl.develop_min,
        pr.mix_hands_on_min + pr.addition_hands_on_min * len(plan.develop),
        pl.reduction_start_temperature_c,
        (
            Reagent("tetraammineplatinum(II) chloride monohydrate", plan.develop_salt_g, "g"),
            Reagent("deionized water", plan.bath_ml, "mL"),
        ),
        "Fresh Pt bath reduced slowly with hydroxylamine and hydrazine (Kim & "
        "Shahinpoor 2003) to thicken the electrode and lower its surface resistance.",
        "a sample of the bath boiled with NaBH4 stays clear (Pt used up)",
        (SAFETY["hydrazine"], SAFETY["pt"]),
        schedule,
    )


def _exchange_step(recipe: ChemistryRecipe, plan: PlatingPlan) -> Step:
    pl, pr = recipe.plating, recipe.protocol
    return Step(
        f"Final cation exchange to {plan.counter_ion}+",
        "plating",
        plan.exchange_min,
        pr.mix_hands_on_min + pr.transfer_hands_on_min,
        pl.rinse_temperature_c,
        (
            Reagent(
                plan.exchange_salt,
                plan.exchange_salt_g,
                "g",
                f"{pl.exchange_normality:g} N in the water",
            ),
            Reagent("deionized water", plan.bath_ml, "mL"),
        ),
        f"Soak in {pl.exchange_normality:g} N {plan.exchange_salt} for {plan.exchange_min:.0f} "
        f"min (at least {pl.exchange_min:g} min, longer for a deep part: depth^2 / D) to set "
        f"the mobile cation: after NaBH4 it is Na+; {plan.counter_ion}+ sets the capacitance, "
        "stiffness and actuation. Store the part in deionized water.",
    )


def plating_steps(recipe: ChemistryRecipe, plan: PlatingPlan) -> list[Step]:
    """Acid exchange, rinse, cycles of soak, reduction, HCl wash and rinse, optional
    developing, and the final cation exchange."""
    v = plan.bath_ml
    steps = [
        _acid_step(recipe, plan),
        _rinse(recipe, v, "Rinse in deionized water", "Rinse off the acid."),
    ]
    for c in range(1, plan.cycles + 1):
        steps += [
            _soak_step(recipe, plan, c),
            _reduce_step(recipe, plan, c),
            _hcl_step(recipe, plan, c),
            _rinse(
                recipe,
                v,
                f"Cycle {c}/{plan.cycles}: rinse in deionized water",
                "Rinse, then measure the surface resistance between two points 10 mm apart.",
                "the resistance falls from cycle to cycle",
            ),
        ]
    if plan.develop:
        steps.append(_develop_step(recipe, plan))
    steps += [
        _exchange_step(recipe, plan),
        _rinse(recipe, v, "Rinse in deionized water", "Rinse off the chloride."),
    ]
    return steps


#: Minutes to check one printed gap's isolation with a multimeter. assumption: a probe on each
#: side and a reading, about a minute.
CHECK_MIN_PER_GAP = 1.0


def _keep_reason(segmentations: list[tuple[Segmentation, int]]) -> str:
    modes = {s.mask_mode for s, _ in segmentations if s.printed_cuts}
    reasons = []
    if "through-wall" in modes:
        reasons.append("a through-wall strip is what joins the segments")
    if "skin" in modes:
        reasons.append("peeling a skin would tear the electrode edges beside it")
    return "; " + " and ".join(reasons) if reasons else ""


def finishing_steps(
    recipe: ChemistryRecipe, segmentations: list[tuple[Segmentation, int]]
) -> list[Step]:
    """Scribe the open cuts and clear the unplated faces; keep and check the printed gaps."""
    pr, sg = recipe.protocol, recipe.segmentation
    cut_mm = sum(sum(c.length_mm for c in s.open_cuts) * n for s, n in segmentations)
    mask_mm2 = sum(s.mask_area_mm2 * n for s, n in segmentations)
    n_cuts = sum(len(s.open_cuts) * n for s, n in segmentations)
    printed = sum(len(s.printed_cuts) * n for s, n in segmentations)
    steps = []
    if printed:
        masks = sorted(
            {f"{s.mask_material} ({s.mask_mode})" for s, _ in segmentations if s.printed_cuts}
        )
        minutes = printed * CHECK_MIN_PER_GAP
        steps.append(
            Step(
                "Keep the printed mask strips",
                "segmentation",
                minutes,
                minutes,
                None,
                (),
                f"{printed} gaps were printed in {', '.join(masks)} and carry no Pt: do not cut "
                f"them. Keep the mask: it is inert in every bath{_keep_reason(segmentations)}. "
                "Look for Pt grown across a strip (a grey film on the mask); scrape only such "
                "a film, with a plastic blade.",
                f"every pair of regions either side of a printed strip reads above "
                f"{sg.min_isolation_kohm:g} kOhm",
            )
        )
    if cut_mm == 0 and mask_mm2 == 0:
        return steps
    minutes = cut_mm / pr.scribe_speed_mm_per_min + mask_mm2 / pr.mask_mm2_per_min
    cuts = (
        f"{sg.method.capitalize()} {n_cuts} cuts ({cut_mm:.0f} mm in all; widths in the "
        "cut table) and abrade"
        if n_cuts
        else "No cut is needed (every gap is printed); abrade"
    )
    steps.insert(
        0,
        Step(
            "Segment the electrodes",
            "segmentation",
            minutes,
            minutes,
            None,
            (),
            f"{cuts} or mask {mask_mm2:.0f} mm^2 of unplated faces (top, bottom, "
            "pockets) so no Pt bridges the interior and exterior.",
            f"every pair of separated regions reads above {sg.min_isolation_kohm:g} kOhm",
            (SAFETY["blade"],) if n_cuts else (),
        ),
    )
    return steps


def number_steps(steps: list[Step]) -> tuple[Step, ...]:
    """Number the steps from 1 and give each its start offset (min) from the first."""
    out, clock = [], 0.0
    for i, step in enumerate(steps, start=1):
        out.append(replace(step, number=i, start_min=clock))
        clock += step.duration_min
    return tuple(out)
