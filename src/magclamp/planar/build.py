"""How a planar slave is built: from a 1-D clamp, from magnets, for a panel, from a file.

:class:`~magclamp.planar.PlanarParameters` holds and checks a slave's parameters; the
functions here assemble them from their sources (the paper's tables, a magnet layout, a
parameter file) and say where each number came from. The class's ``from_clamp``,
``from_magnets``, ``for_panel`` and ``from_json`` call them.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal

from .. import paper
from .._validation import check_scalar
from ..errors import InputError, ParameterError
from ..magnets import MagnetLayout
from ..parameters import ClampParameters
from .parameters import PlanarParameters
from .wrench import MagnetWrench

__all__ = ["for_panel", "from_clamp", "from_file", "from_magnets"]

#: Where the pad's normal load comes from when none is given.
_RESTING = "the slave resting on a horizontal panel, m g"


def from_clamp(
    clamp: ClampParameters,
    *,
    inertia: float,
    rotational_stiffness: float,
    contact_radius: float,
    rotational_damping: float | None = None,
    **kw: Any,
) -> PlanarParameters:
    """The planar slave of a 1-D clamp plus its geometry.

    Parameters
    ----------
    clamp : ClampParameters
        Mass, stiffness, damping and friction of the 1-D clamp.
    inertia : float
        About the cutter axis, kg m^2.
    rotational_stiffness : float
        N m/rad.
    contact_radius : float
        The pad's radius, m.
    rotational_damping : float, optional
        N m s/rad (default: the same damping ratio).
    **kw
        Further fields of :class:`PlanarParameters`.

    Without ``rotational_damping`` the rotational mode gets the translational damping
    ratio: ``c_theta = 2 zeta sqrt(K_theta I)``.
    """
    if rotational_damping is None:
        rotational_damping = 2.0 * clamp.zeta * math.sqrt(rotational_stiffness * inertia)
    return PlanarParameters(
        mass=clamp.mass,
        inertia=inertia,
        stiffness=clamp.stiffness,
        rotational_stiffness=rotational_stiffness,
        damping=clamp.damping,
        rotational_damping=rotational_damping,
        friction_force=clamp.friction_force,
        static_friction_force=clamp.static_friction_force,
        contact_radius=contact_radius,
        **kw,
    )


def from_magnets(
    layout: MagnetLayout,
    gap: float,
    *,
    inertia: float,
    mass: float = paper.MASS,
    friction_coefficient: float = paper.FRICTION_COEFFICIENT,
    static_friction_coefficient: float | None = None,
    damping: float | None = None,
    rotational_damping: float | None = None,
    wrench: Literal["nonlinear", "linear"] = "nonlinear",
    **kw: Any,
) -> PlanarParameters:
    """The planar clamp of a magnet layout at a gap (panel plus pads), in one call.

    Parameters
    ----------
    layout : MagnetLayout
        Master and slave magnets (e.g. ``MagnetLayout.clamp()`` or the calibrated
        ``magnets.calibrate_magnets().layout``).
    gap : float
        Module-to-module gap in m.
    inertia : float
        Slave inertia about the cutter axis, kg m^2.
    mass : float
        Slave mass, kg (default the paper's 0.67 kg).
    friction_coefficient, static_friction_coefficient : float
        ``mu_k`` (default the paper's 0.17) and ``mu_s`` (default ``mu_k``); the
        friction forces are ``mu`` times the attraction at alignment.
    damping : float, optional
        Translational damping, N s/m; default Table 1 interpolated in gap.
    rotational_damping : float, optional
        Default: the translational damping ratio, ``2 zeta sqrt(K_theta I)``.
    wrench : {"nonlinear", "linear"}
        ``"nonlinear"``: the pair forces at their actual offsets
        (:class:`~magclamp.planar.wrench.MagnetWrench`), friction following the
        attraction. ``"linear"``: the 3x3 stiffness at alignment. Either way the
        pull-out offset and skip angle come from the magnets, and a run past them is
        flagged ``lost_coupling``.
    **kw
        Further fields (``contact``, ``contact_radius``, ``pads``, ``gravity``, ...).

    Returns
    -------
    PlanarParameters
    """
    from ..magnets import gap_parameters, magnet_forces

    if wrench not in ("nonlinear", "linear"):
        raise ParameterError(f"`wrench` must be 'nonlinear' or 'linear'; got {wrench!r}.")
    g = check_scalar("gap", gap, "m", gt=0.0)
    mu = check_scalar("friction_coefficient", friction_coefficient, "", ge=0.0)
    mus = (
        mu
        if static_friction_coefficient is None
        else check_scalar("static_friction_coefficient", static_friction_coefficient, "", ge=0.0)
    )
    k3 = magnet_forces(layout, [g]).stiffness[0]
    if k3[2, 2] <= 0.0:
        raise ParameterError(
            f"layout '{layout.name}' has no stiffness against rotation (magnets on the "
            "axis only): the planar model needs magnets off the cutter axis."
        )
    gp = gap_parameters(
        g, 0.0, source="magnets", mass=mass, friction_coefficient=mu, layout=layout
    )
    table = _tabulated(layout, g)
    if damping is None:
        damping = gp.params.damping
    if rotational_damping is None:
        zeta = damping / (2.0 * math.sqrt(k3[0, 0] * mass))
        rotational_damping = 2.0 * zeta * math.sqrt(k3[2, 2] * inertia)
    fk = gp.params.friction_force
    return PlanarParameters(
        mass=mass,
        inertia=inertia,
        stiffness=float(k3[0, 0]),
        rotational_stiffness=float(k3[2, 2]),
        damping=damping,
        rotational_damping=rotational_damping,
        friction_force=fk,
        static_friction_force=mus * max(gp.axial_force, 0.0),
        stiffness_matrix=k3,
        pull_out_offset=table.pull_out_offset(),
        skip_angle=table.skip_angle(),
        magnets=table if wrench == "nonlinear" else None,
        **kw,
    )


def for_panel(
    panel_thickness: float,
    *,
    source: Literal["measured", "magnets"] = "measured",
    pad_thickness: float = 2.5e-3,
    inertia: float | None = None,
    contact_radius: float = 0.04,
    mass: float = paper.MASS,
    friction_coefficient: float = paper.FRICTION_COEFFICIENT,
    wrench: Literal["nonlinear", "linear", "layout"] = "nonlinear",
    layout: MagnetLayout | None = None,
    normal_weight: float | None = None,
    clamp: ClampParameters | None = None,
    orientation: Literal["above", "below", "vertical"] = "above",
    **kw: Any,
) -> tuple[PlanarParameters, dict[str, str]]:
    """The paper's clamp in the plane for a panel thickness, and where each number came from.

    Parameters
    ----------
    panel_thickness : float
        m.
    source : {"measured", "magnets"}
        ``"measured"``: stiffness, damping and friction from the paper's tables
        (:func:`magclamp.magnets.gap_parameters`), the rotational stiffness the magnet
        model's scaled by the same ratio as the lateral one; beyond small offsets the
        magnets' force and torque curves scaled in offset to these stiffnesses
        (:class:`~magclamp.planar.wrench.ScaledWrench`: the slopes measured, the peaks
        the magnets'), so that both sources lose the slave at the same force.
        ``"magnets"``: everything from the magnet model (:meth:`from_magnets`).
    pad_thickness : float
        Both slide pads together, m.
    inertia : float, optional
        kg m^2; default a uniform disc of ``contact_radius``, ``m R^2 / 2`` (the paper
        gives none).
    contact_radius : float
        The pad's radius, m.
    mass, friction_coefficient : float
        As :func:`magclamp.magnets.gap_parameters`.
    wrench : {"nonlinear", "linear", "layout"}
        ``"linear"``: the linear law of the stiffness (lost once it passes the offset
        where it asks for the magnets' peak force); ``"nonlinear"``: the magnet pairs at
        their offsets (``"magnets"``: the layout's field, direction by direction) or
        their curve scaled to the measured stiffness (``"measured"``: a central law, no
        force past its first zero; :class:`~magclamp.planar.wrench.ScaledWrench`);
        ``"layout"``: with ``"measured"``, the layout's whole field scaled in offset
        (:class:`~magclamp.planar.wrench.ScaledLayoutWrench`: its wells in their own
        directions, about 25x the cost); with ``"magnets"`` as ``"nonlinear"``.
    layout : MagnetLayout, optional
        Default: the clamp calibrated to Table 2.
    normal_weight : float, optional
        With a nonlinear wrench: the weight pressing the pad onto the panel, N;
        default the slave resting on a horizontal panel, ``mass * 9.80665`` (the
        planar notes, section 6; 0 for a vertical panel).
    clamp : ClampParameters, optional
        With ``"measured"``: a clamp measured at this panel (an identification, a
        parameter file) instead of the tables' (its mass replaces ``mass``): the magnets'
        curves are scaled to its stiffness, its friction is the one at alignment.
    orientation : {"above", "below", "vertical"}
        The slave on top of a horizontal panel (its weight presses the pad on: the
        tables' friction is taken as measured so), underneath one (the attraction must
        carry the weight too: the pad's load and its friction fall by ``2 m g``; where the
        attraction is less than the weight the slave falls), or on a vertical panel (the
        weight in the plane, ``gravity = (0, -g)`` unless given, and none on the pad).
    **kw
        Further fields (``contact``, ``pads``, ``gravity`` ...).

    Returns
    -------
    PlanarParameters, dict
    """
    from ..magnets import calibrate_magnets, gap_parameters, magnet_forces
    from .wrench import ScaledLayoutWrench, ScaledWrench

    _check_choices(wrench, orientation)
    gravity_given = "gravity" in kw
    t = check_scalar("panel_thickness", panel_thickness, "m", ge=0.0)
    pad = check_scalar("pad_thickness", pad_thickness, "m", ge=0.0)
    r = check_scalar("contact_radius", contact_radius, "m", gt=0.0)
    if clamp is not None:
        if source != "measured":
            raise InputError(
                "a measured clamp goes with the measured source; the magnet model's clamp "
                "comes from its magnets."
            )
        mass = clamp.mass
    inert = 0.5 * mass * r * r if inertia is None else inertia
    lay = layout if layout is not None else calibrate_magnets().layout
    gap = t + pad
    from ..magnets.calibration import gap_warnings

    doubt = gap_warnings(gap, source)
    sources = {
        "inertia": "given" if inertia is not None else "uniform disc of the pad, m R^2 / 2",
        "pull_out_offset": f"peak of the magnets' lateral force, layout '{lay.name}'",
        "skip_angle": f"peak of the magnets' torque, layout '{lay.name}'",
    }
    if doubt:
        sources["warning"] = " ".join(doubt)
    if source == "magnets":
        wrench = "nonlinear" if wrench == "layout" else wrench  # the pairs are the layout's
        if wrench == "nonlinear":
            kw["normal_weight"] = mass * 9.80665 if normal_weight is None else normal_weight
            sources["normal_weight"] = "given" if normal_weight is not None else _RESTING
        p = from_magnets(
            lay,
            gap,
            inertia=inert,
            mass=mass,
            friction_coefficient=friction_coefficient,
            wrench=wrench,
            contact_radius=r,
            **kw,
        )
        sources.update(
            stiffness=f"magnet model, layout '{lay.name}' ({wrench} wrench)",
            friction_force="mu_k x the magnet model's attraction",
            damping="Table 1, interpolated linearly in gap",
        )
        return oriented(p, orientation, sources, gravity_given=gravity_given), sources
    if source != "measured":
        raise ParameterError(f"`source` must be 'measured' or 'magnets'; got {source!r}.")
    gp = gap_parameters(
        t, pad, source="measured", mass=mass, friction_coefficient=friction_coefficient
    )
    measured = gp.params if clamp is None else clamp
    mf = magnet_forces(lay, [gap])
    ratio = measured.stiffness / float(mf.lateral_stiffness[0])
    table = _tabulated(lay, gap)
    k_theta = ratio * float(mf.rotational_stiffness[0])
    sources.update(gp.sources)
    if clamp is not None:
        given = "the clamp given (a parameter file or an identification)"
        sources.update(stiffness=given, damping=given, friction_force=given, mass=given)
    sources["rotational_stiffness"] = (
        f"magnet model x {ratio:.3g} (the ratio of the measured to the modelled lateral stiffness)"
    )
    if wrench == "linear":
        p = _measured_linear(measured, table, inert, k_theta, r, sources, **kw)
        return oriented(p, orientation, sources, gravity_given=gravity_given), sources
    kw["normal_weight"] = mass * 9.80665 if normal_weight is None else normal_weight
    sources["normal_weight"] = "given" if normal_weight is not None else _RESTING
    # the attraction the measured friction implies, F_k / mu_k: friction follows it
    mu = friction_coefficient
    attraction = measured.friction_force / mu if mu > 0 and measured.friction_force > 0 else None
    law = ScaledLayoutWrench if wrench == "layout" else ScaledWrench
    key = (law.__name__, lay, gap, *(float(f"{x:.12g}") for x in (measured.stiffness, k_theta)),
           None if attraction is None else float(f"{attraction:.12g}"))  # fmt: skip
    scaled = _kept(key, lambda: law.fit(table, measured.stiffness, k_theta, attraction=attraction))
    p = _measured_scaled(measured, scaled, inert, k_theta, r, lay.name, sources, **kw)
    return oriented(p, orientation, sources, gravity_given=gravity_given), sources


#: The magnet tables and scaled laws made, by what they depend on (a clamp for the same
#: panel with another friction, mass or pad reuses them: sampling friction made one table
#: per sample, 1.2 s each).
_TABLES: dict[tuple[Any, ...], Any] = {}


def _kept(key: tuple[Any, ...], make: Any) -> Any:
    """``make()``, or what it gave before for ``key`` (at most 16 kept)."""
    if key not in _TABLES:
        if len(_TABLES) >= 16:
            _TABLES.pop(next(iter(_TABLES)))
        _TABLES[key] = make()
    return _TABLES[key]


def _tabulated(layout: MagnetLayout, gap: float) -> MagnetWrench:
    """:meth:`MagnetWrench.tabulate` of the layout at the gap, made once."""
    return _kept(("table", layout, gap), lambda: MagnetWrench.tabulate(layout, gap))  # type: ignore[no-any-return]


def _check_choices(wrench: str, orientation: str) -> None:
    """Refuse a wrench or an orientation ``for_panel`` does not know."""
    if wrench not in ("nonlinear", "linear", "layout"):
        raise ParameterError(
            f"`wrench` must be 'nonlinear', 'linear' or 'layout'; got {wrench!r}."
        )
    if orientation not in ORIENTATIONS:
        raise ParameterError(
            f"`orientation` must be one of {', '.join(ORIENTATIONS)}; got {orientation!r}."
        )


#: Which side of the panel the slave is on.
ORIENTATIONS = ("above", "below", "vertical")
GRAVITY = 9.80665


def oriented(
    p: PlanarParameters, orientation: str, sources: dict[str, str], *, gravity_given: bool
) -> PlanarParameters:
    """``p`` (built for the slave on top of a horizontal panel) on the side ``orientation``.

    The pad's load at alignment is the attraction plus ``+m g`` on top, ``-m g``
    underneath, nothing on a vertical panel (where the weight is in the plane); the
    friction forces follow that load, taken as given for the slave on top.
    """
    if orientation == "above" or p.magnets is None:
        if orientation != "above":
            raise ParameterError(
                "the panel's orientation needs the magnets' attraction (a nonlinear "
                "wrench): the linear law has none to carry the weight."
            )
        return p
    from dataclasses import replace

    w = p.mass * GRAVITY
    top = p.magnets.attraction_at_alignment() + w
    wn = -w if orientation == "below" else 0.0
    share = (top - w + wn) / top  # the load at alignment over the one on top
    kw: dict[str, Any] = {"normal_weight": wn}
    if share > 0:
        kw["friction_force"] = p.friction_force * share
        kw["static_friction_force"] = p.static_friction * share
    else:  # it falls: the run says so (verdict "falls")
        kw["friction_force"] = kw["static_friction_force"] = 0.0
    if orientation == "vertical" and not gravity_given:
        kw["gravity"] = (0.0, -GRAVITY)
    sources["normal_weight"] = (
        f"the slave {orientation} the panel: {wn:.3g} N on the pad, the friction "
        f"{share:.3g} x the one on top"
    )
    return replace(p, **kw)


def from_file(
    path: Path | str,
    *,
    panel: float | None = None,
    default_panel: float | None = None,
    **kw: Any,
) -> tuple[PlanarParameters, dict[str, str]]:
    """The planar slave of a parameter file (:mod:`magclamp.paramfile`), and its sources.

    Parameters
    ----------
    path : Path or str
        The JSON of ``magclamp parameters``, ``identify`` or ``simulate --planar``.
    panel : float, optional
        Panel thickness, m: for a file that names none (an identification); a file that
        names one takes no other.
    default_panel : float, optional
        Panel thickness, m, for a file that names none; a file that names one keeps its
        own (the page: its panel widget serves an identification).
    **kw
        Further keywords of :func:`for_panel` (``contact_radius``, ``normal_weight`` ...).

    Returns
    -------
    PlanarParameters, dict

    Notes
    -----
    A file that names its panel (``magclamp parameters``) gives the clamp :func:`for_panel`
    gives for that panel, source, pads and friction coefficient, with the file's 1-D
    numbers (the magnets' curves scaled to its stiffness); an identification takes the
    panel given; a planar slave's file (its ``stiffness_matrix``) is that slave, with its
    linear law.
    """
    from ..paramfile import read_parameter_file

    f = read_parameter_file(path)
    name = f.source_name
    if f.panel is not None and panel is not None and not math.isclose(f.panel, panel):
        raise InputError(
            f"{name}: the clamp at a {f.panel * 1e3:.4g} mm panel; it takes no other panel "
            f"({panel * 1e3:.4g} mm given): drop the panel or give the file of that panel."
        )
    sources = {"parameters": name}
    if f.kind == "planar" and f.panel is None:  # a slave given by its numbers: linear law
        geo = {k: v for k, v in f.planar.items() if k != "rotational_stiffness"}
        km = f.stiffness_matrix
        p = from_clamp(
            f.clamp,
            rotational_stiffness=f.planar["rotational_stiffness"],
            stiffness_matrix=None if km is None else km,
            **geo,  # type: ignore[arg-type]
            **kw,
        )
        return p, sources
    at = f.panel if f.panel is not None else panel if panel is not None else default_panel
    if at is None:
        raise InputError(
            f"{name}: an identified clamp names no panel: give the panel (`panel`) for the "
            "slave's geometry and the magnets' curves."
        )
    words: dict[str, Any] = dict(kw)
    if f.pad is not None:
        words.setdefault("pad_thickness", f.pad)
    if f.friction_coefficient is not None:
        words.setdefault("friction_coefficient", f.friction_coefficient)
    for key in ("contact_radius", "inertia"):
        if key in f.planar:
            words.setdefault(key, f.planar[key])
    if f.wrench is not None:
        words.setdefault("wrench", f.wrench)
    if f.source == "magnets":
        if f.magnets:
            m = f.magnets
            words.setdefault(
                "layout",
                MagnetLayout.clamp(m["diameter"], m["height"], m["polarization"],
                                   recess=m["recess"]),
            )  # fmt: skip
        p, src = for_panel(at, source="magnets", mass=f.clamp.mass, **words)
        if not math.isclose(p.stiffness, f.clamp.stiffness, rel_tol=1e-6):
            raise InputError(
                f"{name}: its stiffness {f.clamp.stiffness:.6g} N/m is not the magnet "
                f"model's at that panel ({p.stiffness:.6g} N/m): the file was changed, or "
                "its magnets are not named in it."
            )
    else:
        p, src = for_panel(at, source="measured", clamp=f.clamp, **words)
    return p, {**src, **sources}


def _measured_scaled(
    clamp: ClampParameters,
    scaled: Any,
    inertia: float,
    k_theta: float,
    r: float,
    layout_name: str,
    sources: dict[str, str],
    **kw: Any,
) -> PlanarParameters:
    """The measured clamp with the magnets' force curve scaled to its stiffness."""
    pull_out = scaled.pull_out_offset()
    p = from_clamp(
        clamp,
        inertia=inertia,
        rotational_stiffness=k_theta,
        contact_radius=r,
        pull_out_offset=pull_out,
        skip_angle=scaled.skip_angle(),
        magnets=scaled,
        **kw,
    )
    from .wrench import ScaledLayoutWrench

    peak = float(scaled.restoring_force(pull_out)[0])
    s, zr = scaled.translation_scale, scaled.attraction_scale
    field = (
        "field (every direction its own)"
        if isinstance(scaled, ScaledLayoutWrench)
        else "force curve in its weakest direction, central, none past its first zero"
    )
    sources["wrench"] = (
        f"the magnets' {field} (layout '{layout_name}') scaled in offset by {s:.3g} to the "
        f"measured stiffness: the magnets' peak {peak:.3g} N, reached at a {s:.3g}x "
        f"smaller offset; the attraction the layout's at the actual offset, times "
        f"{zr:.3g} (the measured F_k / mu_k over the magnets' at alignment)"
    )
    sources["pull_out_offset"] = "peak of the scaled field, weakest direction"
    sources["skip_angle"] = (
        f"peak of the magnets' torque, scaled in rotation by {scaled.rotation_scale:.3g}"
    )
    return p


def _measured_linear(
    clamp: ClampParameters,
    table: MagnetWrench,
    inertia: float,
    k_theta: float,
    radius: float,
    sources: dict[str, str],
    **kw: Any,
) -> PlanarParameters:
    """The measured clamp with the linear wrench, lost where it asks for the magnets' peak."""
    # past the magnets' peak offset the linear law would pull with K x (177 N at 12 mm
    # on the paper's clamp, 5.75x the peak): it is lost where it asks for the peak
    x_peak, a_peak = table.pull_out_offset(), table.skip_angle()
    f_peak = float(table.restoring_force(x_peak)[0])
    t_peak = float(table.restoring_torque(a_peak)[0])
    p = from_clamp(
        clamp,
        inertia=inertia,
        rotational_stiffness=k_theta,
        contact_radius=radius,
        pull_out_offset=min(x_peak, f_peak / clamp.stiffness),
        skip_angle=min(a_peak, t_peak / k_theta),
        **kw,
    )
    sources["pull_out_offset"] = (
        f"the offset where the measured stiffness asks for the magnets' peak lateral "
        f"force ({f_peak:.3g} N, layout '{table.layout.name}')"
    )
    sources["skip_angle"] = (
        f"the rotation where the rotational stiffness asks for the magnets' peak torque "
        f"({t_peak:.3g} N m)"
    )
    sources["wrench"] = (
        "linear (the tables give no offsets beyond the stiffness; lost at the magnets' peak force)"
    )
    return p
