"""The envelope section: how large a motion the paper's clamp follows, against the panel."""

from __future__ import annotations

from ..sweep import envelope, parse_spec, run
from . import figures
from .html import Report

__all__ = ["add_envelope"]

SPEC = """
[clamp]
panel = "2.54mm"
[motion]
kind = "sine"
amplitude = "1mm"
frequency = "2Hz"
duration = "1s"
fs = "10kHz"
[sweep]
panel = {{ start = "1mm", stop = "6mm", num = {panels} }}
frequency = {{ start = "1Hz", stop = "30Hz", num = {freqs}, log = true }}
amplitude = {{ start = "0.1mm", stop = "10mm", num = {amps}, log = true }}
[output]
metrics = ["max_error"]
[run]
batch = 64
"""


def add_envelope(
    rep: Report,
    *,
    tolerances: tuple[float, ...] = (0.5e-3, 1.5e-3),
    size: tuple[int, int, int] = (8, 10, 16),
) -> None:
    """Sweep panel x frequency x amplitude of the paper's clamp; map the envelopes."""
    panels, freqs, amps = size
    spec = parse_spec(SPEC.format(panels=panels, freqs=freqs, amps=amps), source="envelope")
    ds = run(spec, engine="serial", progress=False)
    from ..magnets import gap_parameters

    # the dead band of each panel's clamp, the one the sweep simulated (its [clamp] panel)
    lags = [gap_parameters(float(p)).params.dead_band for p in ds["panel"].values]
    rep.heading("Envelope: how large a motion the clamp follows, against the panel")
    rep.paragraph(
        f"A sweep (magclamp.sweep, {spec.n_cases} cases) of the paper's clamp from its "
        "measured tables over panel thickness, master frequency and amplitude (1 s of sine "
        "at 10 kHz, exact stick-slip), and the largest amplitude whose error stays within "
        "the tolerance (every smaller amplitude within it too). While the slave slides "
        f"it trails by at least F_k/K, {min(lags) * 1e3:.2f}-{max(lags) * 1e3:.2f} mm over "
        "these panels (computed from the same tables): below that tolerance "
        "the clamp follows only motions it never slides on, amplitudes below the tolerance "
        "itself."
    )
    for tol in tolerances:
        env = envelope(ds, over="amplitude", metric="max_error", limit=tol)
        rep.figure(
            figures.sweep_figure(env, "panel", "frequency"),
            f"The largest master amplitude (mm) the clamp follows within {tol * 1e3:g} mm, "
            "against panel thickness (mm) and frequency (Hz); blank: not even 0.1 mm. "
            "Below the dead band F_k/K the slave never slides, so the amplitude it follows "
            "is the tolerance itself, the same everywhere.",
        )
