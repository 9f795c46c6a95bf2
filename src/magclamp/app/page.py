"""The page: inputs (program, clamp, time law) and answers (verdict, plots, feeds).

Widgets for the program, the clamp and the time law; the verdict, the path coloured by
the error, the error against time, the max feed, the optimized program.

Built on Panel (HoloViz, on Bokeh's server): a page of widgets bound to Python callbacks
with no JavaScript to write, plots with hover tools, uploads and downloads, served by
Tornado on the loopback interface. Every answer comes from :class:`~.session.Session`;
this module only lays out and updates. A page is served at once, showing
"computing ..." with the program's name: its verdict and max-feed search run in worker
processes (:mod:`.work`), shared by every visitor, and are posted back to the page if
its inputs are still those they were asked for (older answers stay greyed until then;
the buttons act only beside a verdict). The optimization runs in a thread and can be
cancelled.
"""

from __future__ import annotations

import threading
from typing import Any

from ..errors import Cancelled, InputError, MagclampError
from ..toolpath.formats import SUFFIXES as PROGRAM_SUFFIXES
from ..toolpath.law import LawOption, TimeLaw
from . import work
from .session import MAX_UPLOAD, Inputs, Session, as_download

__all__ = ["Page", "build"]

#: Points drawn of a run (the path and the error against time), at most.
DRAWN = 4000
DIALECTS = ("linuxcnc", "grbl", "fanuc", "mach3", "uccnc", "marlin")
#: How the answers on screen look while newer ones are computed, and once they are.
STALE = {"opacity": "0.35"}
FRESH = {"opacity": "1"}
#: How often the page reads a long verdict's progress, ms.
TICK = 500


class Page:
    """One visitor's page (a Panel layout in :attr:`layout`)."""

    def __init__(self) -> None:
        import panel as pn

        self.pn = pn
        self.session = Session()
        self.doc = pn.state.curdoc
        self.gen = 0
        self.computing = False
        self.cancel = threading.Event()
        self.optimized: bytes = b""
        self.result: Any = None
        w = pn.widgets
        self.program = w.FileInput(accept=",".join(PROGRAM_SUFFIXES), name="program")
        self.program_name = pn.pane.Markdown("**Program:** `pocket.nc` (the example)")
        self.panel = w.FloatInput(name="panel thickness (mm)", value=2.54, step=0.1)
        self.source = w.Select(name="clamp from", options=["measured", "magnets"])
        self.orientation = w.Select(name="slave on the panel (above: on top)",
                                    options=["above", "below", "vertical"])  # fmt: skip
        self.params = w.FileInput(
            accept=".json", name="parameters (JSON of magclamp parameters or identify)"
        )
        self.feed = w.FloatInput(name="feed (mm/min; 0: the program's)", value=0.0, step=100)
        self.law = {name: _law_widget(w, name, o) for name, o in TimeLaw.options().items()}
        self.tolerance = w.FloatInput(name="tolerance (mm)", value=1.0, step=0.1)
        self.dialect = w.Select(name="G-code dialect", options=list(DIALECTS))
        self.verdict = pn.pane.Markdown("computing ...", css_classes=["magclamp-verdict"])
        red = {"color": "#b00020", "font-weight": "bold"}
        self.message = pn.pane.HTML("", css_classes=["magclamp-message"], styles=red)
        self.details = pn.pane.Markdown("")
        self.max_feed = pn.pane.Markdown("", css_classes=["magclamp-max-feed"])
        self.probability = pn.pane.Markdown("", css_classes=["magclamp-probability"])
        self.path_plot = pn.pane.Bokeh(sizing_mode="stretch_width", height=420)
        self.time_plot = pn.pane.Bokeh(sizing_mode="stretch_width", height=240)
        self.optimize = w.Button(name="Optimize the feeds", button_type="primary")
        self.stop = w.Button(name="Cancel", disabled=True)
        self.progress = pn.indicators.Progress(active=False, value=0, max=100, width=200)
        self.opt_status = pn.pane.Markdown("", css_classes=["magclamp-optimize"])
        self.opt_download = w.FileDownload(callback=self._optimized_file, filename="optimized.nc",
                                           label="Download the optimized program",
                                           disabled=True)  # fmt: skip
        self.report = w.FileDownload(callback=self._report_file, filename="report.html",
                                     label="Download the report")  # fmt: skip
        for x in (self.panel, self.source, self.orientation, self.feed, *self.law.values(),
                  self.tolerance, self.dialect):  # fmt: skip
            x.param.watch(lambda _e: self.update(), "value")
        self._uploaded: tuple[str, int] | None = None
        self.program.param.watch(self._on_program, ["value", "filename"])
        self.params.param.watch(self._on_params, "value")
        self.optimize.on_click(lambda _e: self._start_optimize())
        self.stop.on_click(lambda _e: self.cancel.set())
        inputs = pn.Column(
            "## Will it follow?", self.program, self.program_name, self.panel, self.source,
            self.orientation, self.params, self.feed, self.tolerance, self.dialect,
            pn.Card(*self.law.values(), title="The machine (time law)", collapsed=False),
            width=300,
        )  # fmt: skip
        # the answers greyed as one while newer ones are computed (a plot's own styles
        # would be synced into its figure outside the document's lock)
        self.answers = pn.Column(self.details, self.max_feed, self.probability,
                                 self.path_plot, self.time_plot,
                                 sizing_mode="stretch_width")  # fmt: skip
        outputs = pn.Column(
            self.verdict, self.message, self.answers,
            pn.Row(self.optimize, self.stop, self.progress), self.opt_status,
            pn.Row(self.opt_download, self.report), sizing_mode="stretch_width",
        )  # fmt: skip
        self.layout = pn.Row(inputs, outputs, sizing_mode="stretch_width")
        if self.doc is not None:  # the visitor's uploads go with their session
            self.doc.on_session_destroyed(lambda _ctx: self._close())
            self.doc.add_periodic_callback(self._tick, TICK)
            # the page is served first; its verdict is asked for once the visitor's
            # browser has it (a request that never opens the page costs no run)
            self.verdict.object = f"**verdict:** computing ... (`{self.session.name}`)"
            self.pn.state.onload(self.update)
        else:
            self.update()

    def _close(self) -> None:
        work.cancel(self.session.folder.name, self.gen)
        self.session.close()

    # ---- inputs ----

    def inputs(self) -> Inputs:
        """The widgets' values in SI (None where a number is missing)."""

        def num(v: Any, scale: float, name: str) -> float:
            if v is None:
                raise InputError(f"`{name}`: give a number.")
            return float(v) * scale

        feed = num(self.feed.value, 1 / 60e3, "feed")
        return Inputs(
            panel=num(self.panel.value, 1e-3, "panel"),
            source=self.source.value,
            orientation=self.orientation.value,
            feed=feed if feed > 0 else None,
            time_law=self.time_law(),
            tolerance=num(self.tolerance.value, 1e-3, "tolerance"),
            dialect=self.dialect.value,
        )

    def time_law(self) -> TimeLaw:
        """The :class:`TimeLaw` of the machine's widgets (each in its display unit)."""
        values: dict[str, Any] = {}
        for name, o in TimeLaw.options().items():
            v = self.law[name].value
            if o.choices:
                values[name] = v
            elif v is None:
                raise InputError(f"`{name}`: give a number.")
            elif not (name == "jerk" and v == 0):  # 0: no jerk limit
                values[name] = float(v) * _scale(o)
        return TimeLaw(**values)

    def _on_program(self, *_events: Any) -> None:
        # an empty file arrives as no value under its name (the widget's decoding), and a
        # new name with the same bytes, or the same name again, is a new upload too
        name, data = self.program.filename, self.program.value
        if name is None or (name, id(data)) == self._uploaded:
            return
        self._uploaded = (name, id(data))
        try:
            self.session.upload(name, data or b"")
        except MagclampError as exc:
            self._fail(exc)
            return
        self.program_name.object = f"**Program:** `{self.session.name}`"
        self.update()

    def _on_params(self, event: Any) -> None:
        try:
            self.session.upload_params(self.params.filename or "params.json", event.new)
        except MagclampError as exc:
            self._fail(exc)
            return
        self.update()

    # ---- the verdict ----

    def _fail(self, exc: BaseException) -> None:
        import html

        work.cancel(self.session.folder.name, self.gen)  # what was asked before stops
        self.gen += 1
        self.computing = False
        with self._one_patch():
            self.message.object = html.escape(self.session.message(exc))
            self.verdict.object = "**verdict:** none (see the message)"
            self.details.object = self.max_feed.object = self.probability.object = ""
            self.path_plot.object = self.time_plot.object = None  # nothing stale on the page
            self.result = None
            self._actions(False)

    def _one_patch(self) -> Any:
        """The changes made within reach the browser as one message, applied at once.

        A verdict is several panes (the verdict, its details, the plots): sent one by one,
        a browser could show the new verdict beside the old program's details for a moment
        (a browser test read the long program's verdict beside the example's 14.07 s).
        """
        return self.pn.io.hold(self.doc)

    def update(self) -> None:
        """Show "computing ..." at once; the verdict comes from a worker process."""
        work.cancel(self.session.folder.name, self.gen)  # the jobs of the inputs before
        self.gen += 1
        gen = self.gen
        self._computing(f"computing ... (`{self.session.name}`)")
        try:
            inputs = self.inputs()
            self.session.check(inputs)
            job = self._job("verdict", inputs, gen)
        except (MagclampError, ValueError, OSError) as exc:
            self._fail(exc)
            return
        self._ask(job, gen, lambda res: self._answered(res, gen), self._fail)

    def _job(self, kind: str, inputs: Inputs, gen: int) -> work.Job:
        s = self.session
        return work.Job(kind, s.folder.name, str(s._file()), s.params_json, inputs, gen)

    def _ask(self, job: work.Job, gen: int, answer: Any, failed: Any) -> None:
        """Run ``job`` in a worker; ``answer(result)`` or ``failed(exc)`` on the page after.

        Neither when newer inputs were given since ``gen`` (or the job stopped for them).
        """

        def back(future: Any) -> None:
            # an answer for other inputs, or for another program than the one on the page
            # now (a race between an upload and a verdict once showed the old program's
            # answer under the new name), is dropped
            if gen != self.gen or future.cancelled() or job.program != str(self.session._written):
                return
            exc = future.exception()
            if isinstance(exc, Cancelled):
                return
            if exc is None:
                answer(future.result())
            else:
                failed(exc)

        work.submit(job).add_done_callback(lambda f: self._post(lambda: back(f)))

    def _answered(self, res: Any, gen: int) -> None:
        """A worker's verdict on screen; then its max feed, and an identified clamp's odds."""
        self._show(res)
        self._ask(self._job("max_feed", self.inputs(), gen), gen, self._searched,
                  lambda e: self._said(self.max_feed, "max feed", e))  # fmt: skip
        if self.session.params_json and b'"covariance"' in self.session.params_json:
            self.probability.object = "probability of following: sampling the identification ..."
            self._ask(self._job("probability", self.inputs(), gen), gen, self._sampled,
                      lambda e: self._said(self.probability, "probability", e))  # fmt: skip
        else:
            self.probability.object = ""

    def _said(self, pane: Any, what: str, exc: BaseException) -> None:
        """A worker's refusal, as the command line's line, in its pane."""
        pane.object = f"{what}: {self.session.message(exc)}"

    def _tick(self) -> None:
        """A long verdict's progress, read from its worker's file."""
        if not self.computing:
            return
        share = work.progress_of(self.session.folder.name, self.gen)
        if share is not None:
            self._say(f"computing ... (`{self.session.name}`, {100 * share:.0f} %)")

    def _computing(self, text: str) -> None:
        """The page while a verdict is computed: the old answers greyed, no action on them."""
        self.computing = True
        with self._one_patch():
            self.verdict.object = f"**verdict:** {text}"
            self.message.object = ""
            self.answers.styles = STALE
            self._actions(False)

    def _actions(self, on: bool) -> None:
        """The buttons that act on the verdict on screen: enabled only beside one."""
        self.optimize.disabled = not on or not self.stop.disabled
        self.report.disabled = not on
        if not on:
            self.opt_download.disabled = True

    def _say(self, text: str) -> None:
        self.verdict.object = f"**verdict:** {text}"

    def _show(self, res: Any) -> None:
        """The verdict of the current inputs, on screen."""
        with self._one_patch():
            self.computing = False
            self.result = res
            self.message.object = ""
            mm = 1e3
            at = res.max_error_at
            self.verdict.object = f"**verdict: {res.verdict}.** {res.verdict_reason}"
            self.details.object = (
                f"max error **{res.max_error * mm:.3f} mm** at line {at['line']} "
                f"(t = {at['time']:.3f} s); {res.duration:.2f} s of motion; stuck "
                f"{res.stick_fraction:.0%} of the time; static dead band "
                f"{res.static_dead_band * mm:.3f} mm."
            )
            self.max_feed.object = "max feed for the tolerance: searching ..."
            self._draw(res)
            self.answers.styles = FRESH
            self._actions(True)

    def _post(self, fn: Any) -> None:
        if self.doc is not None:
            self.doc.add_next_tick_callback(fn)
        else:  # outside a server (tests): at once
            fn()

    def _sampled(self, res: Any) -> None:
        """The probability of following, beside a verdict of an identified clamp."""
        if res is None:
            self.probability.object = ""
            return
        lo, hi = res.probability_interval
        self.probability.object = (
            f"probability of following: **{res.probability:.2f}** (95 % interval {lo:.2f} .. "
            f"{hi:.2f}, {res.samples} samples of the identification's covariance)"
        )

    def _searched(self, answer: Any) -> None:
        """A worker's max feed for the tolerance, on screen beside its verdict."""
        f, note = answer
        self.max_feed.object = (
            f"max feed for the tolerance: **{f * 60e3:.0f} mm/min** ({note})"
            if f is not None
            else f"max feed for the tolerance: none ({note})"
        )

    def _draw(self, res: Any) -> None:
        from bokeh.models import ColorBar, ColumnDataSource, HoverTool  # type: ignore[attr-defined]
        from bokeh.plotting import figure
        from bokeh.transform import linear_cmap

        from ..toolpath.plotting import period_max

        tr = res.trace  # each block's largest error: a long program draws as a short one
        step = max(1, tr.t.size // DRAWN)
        mm = 1e3
        env = period_max(res)  # every n-th sample of a ringing error is a striped band
        src = ColumnDataSource(
            {
                "x": tr.master[::step, 0] * mm,
                "y": tr.master[::step, 1] * mm,
                "error": env[::step] * mm,
                "line": tr.line[::step],
                "t": tr.t[::step],
            }
        )
        top = float(max(res.max_error * mm, 1e-6))
        cmap = linear_cmap("error", "Viridis256", 0.0, top)
        p = figure(title="The path, coloured by the slave's largest error within a period (mm)",
                   match_aspect=True,
                   x_axis_label="x (mm)", y_axis_label="y (mm)", sizing_mode="stretch_width",
                   height=420, tools="pan,wheel_zoom,box_zoom,reset")  # fmt: skip
        p.scatter("x", "y", source=src, color=cmap, size=4)
        p.add_tools(HoverTool(tooltips=[("line", "@line"), ("error", "@error{0.000} mm"),
                                        ("time", "@t{0.000} s")]))  # fmt: skip
        p.add_layout(ColorBar(color_mapper=cmap["transform"], title="mm"), "right")
        self.path_plot.object = p
        q = figure(title="Largest error within a period, against time", x_axis_label="time (s)",
                   y_axis_label="error (mm)", sizing_mode="stretch_width", height=240,
                   tools="pan,wheel_zoom,box_zoom,reset")  # fmt: skip
        q.line("t", "error", source=src, color="black")
        tol = res.tolerance * mm
        q.line([tr.t[0], tr.t[-1]], [tol, tol], color="crimson", line_dash="dotted",
               legend_label="tolerance")  # fmt: skip
        q.add_tools(HoverTool(tooltips=[("line", "@line"), ("error", "@error{0.000} mm")]))
        q.legend.location = "top_right"
        self.time_plot.object = q

    # ---- the optimization ----

    def _start_optimize(self) -> None:
        try:
            inputs = self.inputs()
        except MagclampError as exc:
            self._fail(exc)
            return
        self.cancel.clear()
        self.optimize.disabled, self.stop.disabled = True, False
        self.progress.active, self.progress.value = True, 0
        self.opt_status.object = "optimizing ..."
        threading.Thread(target=self._optimize_job, args=(inputs,), daemon=True).start()

    def _optimize_job(self, inputs: Inputs) -> None:
        def progress(i: int, msg: str) -> None:
            if self.cancel.is_set():
                raise Cancelled("the optimization was cancelled.")
            value = int(min(99, 100 * i / (i + 20)))
            self._post(lambda: setattr(self.progress, "value", value))

        try:
            res, data = self.session.optimize(inputs, progress)
            if res.optimized is None:
                text = f"optimize: {res.verdict} ({res.notes[-1]})"
            else:
                text = (
                    f"optimized: cycle time **{res.cycle_time:.2f} s** against "
                    f"{res.uniform_cycle_time:.2f} s at the uniform feed (speedup "
                    f"{res.speedup:.3f}); max error {res.max_error * 1e3:.3f} mm, verified "
                    f"by a whole-program run."
                )
        except Cancelled:
            res, data, text = None, b"", "optimization cancelled."
        except MagclampError as exc:
            res, data, text = None, b"", self.session.message(exc)

        def done() -> None:
            self.optimized = data
            stem = self.session.name.rsplit(".", 1)[0]
            suffix = ".csv" if self.session.name.lower().endswith(".csv") else ".nc"
            with self._one_patch():  # the status and its download together
                self.opt_status.object = text
                self.stop.disabled = True
                self.optimize.disabled = self.result is None  # only beside a verdict
                self.progress.active, self.progress.value = False, 100 if data else 0
                self.opt_download.disabled = not data
                self.opt_download.filename = f"{stem}_optimized{suffix}"

        self._post(done)

    def _optimized_file(self) -> Any:
        return as_download(self.optimized)

    def _report_file(self) -> Any:
        if self.result is None:
            return as_download(b"no verdict yet")
        return as_download(Session.report(self.result, self.session.name))


def _scale(o: LawOption) -> float:
    """SI per display unit of a time-law option (1 mm/min in m/s ...)."""
    from ..units import parse_quantity

    assert o.quantity is not None
    return parse_quantity(f"1{o.display}", o.quantity, o.flag)


def _law_widget(w: Any, name: str, o: LawOption) -> Any:
    """A widget for one field of :class:`TimeLaw`, in its display unit, at its default."""
    default = getattr(TimeLaw(), name)
    label = name.replace("_", " ")
    if o.choices:
        return w.Select(name=label, options=list(o.choices), value=default, description=o.help)
    shown = 0.0 if default is None else float(default) / _scale(o)
    title = f"{label} ({o.display}{'; 0: none' if default is None else ''})"
    return w.FloatInput(name=title, value=round(shown, 9), description=o.help)


def build() -> Any:
    """A new page for one visitor (Panel calls it per session)."""
    return Page().layout


def limits() -> dict[str, Any]:
    """Server settings that bound what a visitor may send (the upload size)."""
    return {"websocket_max_message_size": 2 * MAX_UPLOAD, "max_buffer_size": 2 * MAX_UPLOAD}
