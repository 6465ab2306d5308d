"""The ``crashrecon`` command line (typer + rich).

Every user mistake ends as one line on stderr and exit code 2; nothing the
user has is overwritten without ``--force``.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table as RichTable

from crashrecon.errors import CrashReconError

app = typer.Typer(
    name="crashrecon",
    help="Reconstruct motor-vehicle collisions from the impact and energy laws.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

UnitsOpt = Annotated[
    str,
    typer.Option(
        "--units",
        "-u",
        help="Display units: metric (km/h, kN, kJ; the default), si, "
        "technical (kp, m·kp, kp·s²/m) or us (mph, lbf, ft·lbf).",
    ),
]


CaseArg = Annotated[
    Path | None, typer.Argument(help="Case file (.yaml, .toml, .json).", show_default=False)
]
ForceOpt = Annotated[bool, typer.Option("--force", help="Overwrite existing output files.")]
SeedOpt = Annotated[
    int | None, typer.Option("--seed", help="Monte Carlo: seed (default: the case's seed).")
]
SensitivityOpt = Annotated[
    str, typer.Option("--sensitivity", help="Monte Carlo sensitivity: none, oat or sobol.")
]
StrictOpt = Annotated[
    bool,
    typer.Option(
        "--strict",
        help="Refuse inputs outside their plausible ranges (exit 2) instead of warning.",
    ),
]


def _console() -> Console:
    # emoji=False: a title "car :fire: test" is text, not a picture
    return Console(highlight=False, soft_wrap=False, emoji=False, width=max(100, Console().width))


def _err_console() -> Console:
    return Console(stderr=True, highlight=False, emoji=False)


#: Longest error line printed; the sources cut the values they quote far shorter.
MAX_ERROR_LENGTH = 1000


def _plain(text: object) -> str:
    """User text made safe for rich: markup escaped, control characters visible.

    Titles, names, cells, notes and messages quote what the user wrote; "[bold]"
    or "[/]" there is data, and an ANSI sequence must not reach the terminal.
    """
    from rich.markup import escape

    from crashrecon.errors import visible

    return escape(visible(str(text)))


def _error_line(message: str) -> str:
    from crashrecon.errors import shorten

    return f"[bold red]error:[/] {_plain(shorten(message, MAX_ERROR_LENGTH))}"


def _fail(message: str, code: int = 2) -> None:
    _err_console().print(_error_line(message), markup=True, soft_wrap=True)
    raise typer.Exit(code)


def _handle_errors(func):
    """Turn crashrecon's errors into one line on stderr and exit code 2."""
    import functools

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except CrashReconError as exc:
            _fail(str(exc))
        except OSError as exc:  # output paths: a file where a folder should be, no permission...
            where = f" {exc.filename}" if exc.filename else ""
            _fail(f"cannot write{where}: {exc.strerror or exc}")
        except MemoryError:  # e.g. --samples 10**12: the inputs alone do not fit
            _fail("not enough memory for this run; use fewer --samples")

    return wrapper


def _check_units(units: str) -> str:
    from crashrecon.units import UNIT_SYSTEMS, is_display_system

    if not is_display_system(units):
        _fail(f"--units {units!r} is not one of {', '.join(UNIT_SYSTEMS)}")
    return units


def _exit_on_failed_checks(outputs) -> None:
    """Exit with code 3 if a consistency check failed: the results are not to be trusted."""
    from crashrecon.jobs import failed_checks

    _exit_on_failed(failed_checks(outputs))


def _exit_on_failed_run(case, outputs, mc) -> None:
    """Exit code 3 if a check's verdict is FAILED or an output of interest is not determined."""
    from crashrecon.jobs import failed_checks
    from crashrecon.verdict import undetermined_outputs

    _exit_on_failed(failed_checks(outputs), undetermined=undetermined_outputs(case, outputs, mc))


def _exit_on_failed(
    failed: list[tuple[str, str]],
    what: str = "the results above are not consistent",
    undetermined: list[tuple[str, str]] = (),
) -> None:
    """Exit code 3 (after saying which) if any ``(analysis, check)`` failed, or any
    ``(output path, why)`` of the case's ``outputs:`` is not determined."""
    if undetermined:
        listed = "; ".join(f"{p}: not determined — {why}" for p, why in undetermined)
        n = len(undetermined)
        _err_console().print(
            f"[bold red]{n} output{'s' if n > 1 else ''} of interest not determined[/] "
            f"({_plain(listed)})",
            soft_wrap=True,
        )
    if failed:
        listed = "; ".join(f"{a}: {c}" for a, c in failed)
        _err_console().print(
            f"[bold red]{len(failed)} consistency check{'s' if len(failed) > 1 else ''} FAILED[/] "
            f"({_plain(listed)}); {what}",
            soft_wrap=True,
        )
    if failed or undetermined:
        raise typer.Exit(3)


def _write_json(doc: dict, json_file: Path, console: Console) -> None:
    """Write ``doc`` as strict JSON to ``json_file`` ('-' for stdout); NaN and inf are strings."""
    text = json.dumps(doc, indent=2, default=str, allow_nan=False)
    if str(json_file) == "-":
        sys.stdout.write(text + "\n")
        return
    from crashrecon._atomic import write_text_atomic

    write_text_atomic(json_file, text + "\n")  # never a half-written file
    console.print(f"results written to {_plain(json_file)}")


def _write_text(text: str, path: Path, console: Console, what: str) -> None:
    """Write ``text`` to ``path`` ('-' for stdout)."""
    if str(path) == "-":
        sys.stdout.write(text)
        return
    from crashrecon._atomic import write_text_atomic

    write_text_atomic(path, text)  # never a half-written file
    console.print(f"{what} written to {_plain(path)}")


def _write_figures(named, plot_dir: Path, units: str, force: bool, console: Console) -> None:
    """Draw and save ``(file stem, FigureSpec)`` pairs as PNG and SVG."""
    from crashrecon.plots import save_figure

    written = []
    for stem, spec in named:
        written += save_figure(spec.draw(units), plot_dir, stem, overwrite=force)
    console.print(f"{len(written)} figure files written to {_plain(plot_dir)}")


def _no_stdout(path: Path | None, option: str) -> None:
    """Refuse '-' where it cannot mean standard output (a folder, a PDF)."""
    if path is not None and str(path) == "-":
        _fail(f"{option} - : this output cannot go to standard output; give a path")


def _writable(path: Path, force: bool, what: str) -> None:
    if str(path) != "-" and path.exists() and not force:
        _fail(f"{what} {path} exists; pass --force to overwrite it")


def print_outputs(outputs, units: str, console: Console, undetermined: bool = True) -> None:
    """Print the tables, checks and warnings of ``outputs``; with ``undetermined``, each
    result that is not determined as "not determined — why" (never its placeholder)."""
    from crashrecon.display import format_check, format_rows

    for out in outputs:
        # every string here may quote the case (titles, vehicle names): _plain
        # a heading of its own, not a rule's title: a rule cuts a long title short
        console.rule()
        console.print(
            f"[bold]{_plain(out.title)}[/]  ({_plain(out.type)}: {_plain(out.name)})",
            soft_wrap=True,
        )
        for table in out.tables:
            console.print(f"[bold]{_plain(table.title)}[/]")
            rt = RichTable(show_edge=False, header_style="bold")
            for i, col in enumerate(table.columns):
                # labels wrap rather than being cut: a Monte-Carlo path must stay readable
                rt.add_column(_plain(col), justify="left" if i == 0 else "right", overflow="fold")
            for cells in format_rows(table.rows, units):
                rt.add_row(*(_plain(c) for c in cells))
            console.print(rt)
            if table.note:
                console.print(f"  [dim]{_plain(table.note)}[/]")
        if out.checks:
            console.print("[bold]Checks[/]")
            ct = RichTable(show_edge=False, header_style="bold")
            ct.add_column("")
            ct.add_column("check")
            ct.add_column("detail")
            for check in out.checks:
                status, name, detail = format_check(check, units)
                style = {"ok": "green", "FAILED": "bold red", "info": "cyan"}[status]
                ct.add_row(f"[{style}]{status}[/]", _plain(name), _plain(detail))
            console.print(ct)
        for w in out.warnings:
            console.print(f"[bold yellow]warning:[/] {_plain(w)}")
        for path, why in (out.undetermined() if undetermined else {}).items():
            console.print(
                f"[bold yellow]not determined:[/] {_plain(out.name)}.{_plain(path)} — {_plain(why)}",
                soft_wrap=True,
            )
        console.print()


def print_monte_carlo(mc, units: str, console: Console) -> None:
    from crashrecon.mc_tables import summary_tables
    from crashrecon.output import AnalysisOutput

    print_outputs(mc.outputs, units, console, undetermined=False)
    tables = summary_tables(mc)
    shown = [t for t in tables if not t.title.startswith("Sensitivity")]
    sens = [t for t in tables if t.title.startswith("Sensitivity")]
    summary = AnalysisOutput(
        name="monte-carlo",
        type="uncertainty",
        title="Uncertainty",
        result=None,
        tables=tuple(shown + sens[:4]),
        warnings=mc.warnings,
    )
    print_outputs([summary], units, console, undetermined=False)
    if len(sens) > 4:
        console.print(
            f"[dim]{len(sens) - 4} more sensitivity tables in --json (choose with outputs: in the case)[/]"
        )


def _load(case_file: Path | None, example: str | None, strict: bool = False):
    from crashrecon.case import load_case
    from crashrecon.jobs import example_case

    if (case_file is None) == (example is None):
        _fail("give a CASE file or --example NAME (not both)")
    case = example_case(example) if example is not None else load_case(case_file)
    if strict:
        _refuse_implausible(case)
    return case


def _refuse_implausible(case) -> None:
    """``--strict``: an input outside its plausible range is an error (exit 2)."""
    from crashrecon.plausibility import plausibility_error

    error = plausibility_error(case)
    if error is not None:
        raise error


@app.command()
@_handle_errors
def solve(
    case_file: CaseArg = None,
    example: Annotated[
        str | None, typer.Option("--example", "-e", help="Run a shipped example instead.")
    ] = None,
    json_file: Annotated[
        Path | None,
        typer.Option(
            "--json", help="Write all results (SI) with the input echoed; '-' for stdout."
        ),
    ] = None,
    plot_dir: Annotated[
        Path | None, typer.Option("--plot", help="Write figures (PNG and SVG) into this folder.")
    ] = None,
    csv_file: Annotated[
        Path | None,
        typer.Option(
            "--csv",
            help="Write one row per result (analysis, path, nominal, unit, interval) as CSV.",
        ),
    ] = None,
    samples_csv_file: Annotated[
        Path | None,
        typer.Option(
            "--samples-csv",
            help="Monte Carlo: write every draw (sampled inputs and the case's outputs:) as CSV.",
        ),
    ] = None,
    units: UnitsOpt = "",
    force: ForceOpt = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="Do not print the tables.")] = False,
    samples: Annotated[
        int | None,
        typer.Option(
            "--samples", "-n", help="Monte Carlo: number of samples of the case's distributions."
        ),
    ] = None,
    seed: SeedOpt = None,
    workers: Annotated[
        int, typer.Option("--workers", help="Monte Carlo: local worker processes.")
    ] = 1,
    dask: Annotated[
        str | None,
        typer.Option(
            "--dask",
            help="Monte Carlo on Dask: a scheduler address, or 'local' for a LocalCluster.",
        ),
    ] = None,
    sensitivity: SensitivityOpt = "oat",
    chunk_size: Annotated[
        int, typer.Option("--chunk-size", help="Monte Carlo: samples per vectorised call.")
    ] = 131_072,  # uncertainty.DEFAULT_CHUNK (a test keeps them equal)
    strict: StrictOpt = False,
) -> None:
    """Solve every analysis of a case file and print the results."""
    from crashrecon.solve import results_document

    _no_stdout(plot_dir, "--plot")
    case = _load(case_file, example, strict)
    units = _check_units(units or case.units)
    if json_file is not None:
        _writable(json_file, force, "JSON file")
    for path, what in ((csv_file, "CSV file"), (samples_csv_file, "CSV file")):
        if path is not None:
            _writable(path, force, what)
    console = _console()
    samples = samples if samples is not None else case.samples
    if samples_csv_file is not None and samples is None:
        _fail("--samples-csv needs a Monte-Carlo run: give --samples N (or samples: in the case)")
    mc = None
    if samples is not None:
        from crashrecon.jobs import monte_carlo

        mc = monte_carlo(
            case,
            samples,
            seed,
            workers,
            dask,
            sensitivity,
            chunk_size,
            Console(stderr=True),
            keep_inputs=True if samples_csv_file is not None else None,
        )
    from crashrecon.jobs import judged_run

    outputs, mc = judged_run(case, mc)  # one verdict per check, for every output below
    to_stdout = "-" in (str(json_file), str(csv_file), str(samples_csv_file))
    if not quiet and not to_stdout:
        if mc is None:
            print_outputs(outputs, units, console)
        else:
            print_monte_carlo(mc, units, console)
    if json_file is not None:
        from crashrecon.verdict import verdict_document

        doc = results_document(case, outputs)
        if mc is not None:
            doc["monte_carlo"] = mc.to_dict()
        doc["verdict"] = verdict_document(case, outputs, mc)
        _write_json(doc, json_file, console)
    if csv_file is not None or samples_csv_file is not None:
        from crashrecon.export import results_csv, samples_csv

        if csv_file is not None:
            _write_text(results_csv(outputs, units, mc), csv_file, console, "results")
        if samples_csv_file is not None:
            _write_text(samples_csv(case, mc, units), samples_csv_file, console, "draws")
    if plot_dir is not None:
        named = [(f"{out.name}-{spec.name}", spec) for out in outputs for spec in out.figures]
        if mc is not None:
            from crashrecon.mc_tables import figure_specs

            named += [(spec.name, spec) for spec in figure_specs(mc, case.outputs)]
        _write_figures(named, plot_dir, units, force, console)
    _exit_on_failed_run(case, outputs, mc)


@app.command()
@_handle_errors
def report(
    case_file: CaseArg = None,
    example: Annotated[
        str | None, typer.Option("--example", "-e", help="Report on a shipped example.")
    ] = None,
    output: Annotated[
        Path | None,
        typer.Option(
            "--output",
            "-o",
            help="HTML file to write ('-' for stdout; a folder with --all-examples).",
        ),
    ] = None,
    pdf: Annotated[
        Path | None,
        typer.Option("--pdf", help="Also print the report to this PDF (headless Chromium)."),
    ] = None,
    all_examples: Annotated[
        bool,
        typer.Option(
            "--all-examples", help="Build the reports of every shipped example into the -o folder."
        ),
    ] = False,
    units: UnitsOpt = "",
    timestamp: Annotated[
        bool,
        typer.Option(
            "--timestamp",
            help="Stamp the report with the time (then it is no longer byte-reproducible).",
        ),
    ] = False,
    force: ForceOpt = False,
    samples: Annotated[
        int | None,
        typer.Option(
            "--samples",
            "-n",
            help="Add a Monte-Carlo section with this many samples (default: the case's samples:).",
        ),
    ] = None,
    seed: SeedOpt = None,
    sensitivity: SensitivityOpt = "oat",
    strict: StrictOpt = False,
) -> None:
    """Write a self-contained, auditable HTML (and PDF) report of a case."""
    from datetime import UTC, datetime

    from crashrecon.jobs import example_case, report_text
    from crashrecon.report import html_to_pdf, write_report
    from crashrecon.solve import examples

    if output is None:
        _fail("give the output with -o FILE.html (a folder with --all-examples)")
    stamp = datetime.now(UTC) if timestamp else None
    console = _console()
    progress = Console(stderr=True)
    if all_examples:
        if case_file is not None or example is not None or pdf is not None:
            _fail("--all-examples takes only -o FOLDER (and --units, --force)")
        if str(output) == "-":
            _fail("--all-examples writes one file per example: give -o FOLDER, not -o -")
        written, failed, undetermined = [], [], []
        cases = [example_case(name) for name in examples()]
        if strict:  # before any report is written
            for case in cases:
                _refuse_implausible(case)
        for name, case in zip(examples(), cases, strict=True):
            text, bad, unknown = report_text(
                case,
                _check_units(units or case.units),
                samples,
                seed,
                sensitivity,
                stamp,
                progress,
            )
            written.append(write_report(text, output / f"{name}.html", force=force))
            failed += [(f"{name}: {a}", c) for a, c in bad]
            undetermined += [(f"{name}: {p}", why) for p, why in unknown]
        console.print(f"{len(written)} reports written to {_plain(output)}")
        _exit_on_failed(failed, "the reports say so at their top", undetermined)
        return
    _no_stdout(pdf, "--pdf")
    to_stdout = str(output) == "-"
    if to_stdout and pdf is not None:
        _fail("--pdf needs the HTML as a file: give -o FILE.html, not -o -")
    case = _load(case_file, example, strict)
    units = _check_units(units or case.units)
    text, failed, unknown = report_text(case, units, samples, seed, sensitivity, stamp, progress)
    if to_stdout:
        sys.stdout.write(text)
        _exit_on_failed(failed, "the report says so at its top", unknown)
        return
    if pdf is not None and pdf.exists() and not force:
        _fail(f"{pdf} exists; pass --force to overwrite it")
    write_report(text, output, force=force)
    console.print(f"report written to {_plain(output)}")
    if pdf is not None:
        html_to_pdf(output, pdf, force=force)
        console.print(f"PDF written to {_plain(pdf)}")
    _exit_on_failed(failed, "the report was written and says so at its top", unknown)


@app.command()
@_handle_errors
def pulse(
    path: Annotated[
        Path,
        typer.Argument(
            help="NHTSA test folder or .EV5, ISO-MME folder or .mme, or a CSV (time, "
            "acceleration); a relative path is looked up in the working directory, "
            "$CRASHRECON_DATA, then the shipped data (e.g. nhtsa/v10146).",
            show_default=False,
        ),
    ],
    vehicle: Annotated[
        int | None,
        typer.Option(
            "--vehicle",
            help="Vehicle of a barrier test (default 1); omit for a vehicle-to-vehicle test.",
        ),
    ] = None,
    channel: Annotated[
        list[int] | None,
        typer.Option(
            "--channel",
            help="Channel number(s) of the x accelerometer(s), averaged; repeatable (CSV: the "
            "acceleration column's number).",
        ),
    ] = None,
    column: Annotated[
        str | None,
        typer.Option(
            "--column",
            help="CSV only: the acceleration column, by header name or number (from 1, the "
            "time column not counted).",
        ),
    ] = None,
    at: Annotated[
        str,
        typer.Option(
            "--at",
            help="Instant ΔV, rebound and k are read at: end_of_contact, max_delta_v, "
            "end_of_record, or a time with unit, e.g. '120 ms'.",
        ),
    ] = "end_of_contact",
    contact_end_from: Annotated[
        str,
        typer.Option(
            "--contact-end-from",
            help="Two vehicles: end of contact from the relative_velocity or the force.",
        ),
    ] = "relative_velocity",
    pre_trigger_offset: Annotated[
        str,
        typer.Option(
            "--pre-trigger-offset", help="remove (subtract the mean before t = 0) or keep."
        ),
    ] = "remove",
    acceleration_unit: Annotated[
        str,
        typer.Option(
            "--acceleration-unit", help="Figures' acceleration axis: display (the units') or g."
        ),
    ] = "display",
    severity: Annotated[
        bool,
        typer.Option(
            "--severity", help="Add the occupant severity indices (ASI, THIV, OIV, OLC)."
        ),
    ] = False,
    cfc: Annotated[
        str,
        typer.Option(
            "--cfc", help="CFC filter class: 60, 180, 600, 1000, or 'none' for the raw record."
        ),
    ] = "60",
    speed: Annotated[
        str | None,
        typer.Option(
            "--speed",
            help="Impact speed with unit (default: the file's), e.g. '56 km/h'; a CSV pulse "
            "without it gives ΔV only (crush and k need it).",
        ),
    ] = None,
    mass: Annotated[
        str | None,
        typer.Option("--mass", help="Test mass with unit (default: the file's), e.g. '1719 kg'."),
    ] = None,
    start: Annotated[
        str | None,
        typer.Option("--start", help="Start of the pulse window with unit (default 0 s)."),
    ] = None,
    end: Annotated[
        str | None, typer.Option("--end", help="End of the pulse window with unit, e.g. '250 ms'.")
    ] = None,
    unit: Annotated[
        str | None, typer.Option("--unit", help="CSV only: acceleration unit (g, m/s^2, ft/s^2).")
    ] = None,
    time_unit: Annotated[
        str | None, typer.Option("--time-unit", help="CSV only: time unit (s or ms; default s).")
    ] = None,
    json_file: Annotated[
        Path | None, typer.Option("--json", help="Write the results (SI); '-' for stdout.")
    ] = None,
    plot_dir: Annotated[
        Path | None,
        typer.Option(
            "--plot",
            help="Write the pulse, velocity, displacement and spring-diagram figures here.",
        ),
    ] = None,
    units: UnitsOpt = "metric",
    force: ForceOpt = False,
) -> None:
    """Analyse a measured crash pulse: ΔV, restitution, crush, spring diagram (§5)."""
    from crashrecon import __version__
    from crashrecon.analyses.crash_pulse import analyse_test
    from crashrecon.core.pulse import READING_INSTANTS
    from crashrecon.data import resolve_data
    from crashrecon.units import parse_quantity

    units = _check_units(units)
    _no_stdout(plot_dir, "--plot")
    if cfc.lower() == "none":
        cfc_value = None
    else:
        if cfc not in ("60", "180", "600", "1000"):
            _fail(f"--cfc {cfc!r} is not one of 60, 180, 600, 1000, none (SAE J211 classes)")
        cfc_value = float(cfc)
    if json_file is not None:
        _writable(json_file, force, "JSON file")
    # looked up as a case file's data path is: working directory, $CRASHRECON_DATA, shipped
    path = resolve_data(path)
    options = {
        "impact_speed": None if speed is None else parse_quantity(speed, "speed", "--speed"),
        "mass": None if mass is None else parse_quantity(mass, "mass", "--mass"),
        "start_time": 0.0 if start is None else parse_quantity(start, "time", "--start"),
        "end_time": None if end is None else parse_quantity(end, "time", "--end"),
        "at": at if at in READING_INSTANTS else parse_quantity(at, "time", "--at"),
    }
    try:
        out = analyse_test(
            path,
            vehicle=vehicle,
            channels=channel or None,
            column=column,
            contact_end_from=contact_end_from,
            pre_trigger_offset=pre_trigger_offset,
            acceleration_unit=acceleration_unit,
            severity=severity,
            cfc=cfc_value,
            unit=unit,
            time_unit=time_unit,
            **options,
        )
    except CrashReconError as exc:
        if str(path) in str(exc):
            raise
        # name the file: "sampling_interval 1e-12 s: ..." alone does not say which
        raise CrashReconError(f"{path}: {exc}") from exc
    console = _console()
    if str(json_file) != "-":
        print_outputs([out], units, console)
    if json_file is not None:
        doc = {
            "crashrecon_version": __version__,
            "units": "SI (m, s, kg, N, J, rad)",
            "source": str(path),
            "analysis": out.to_dict(),
        }
        _write_json(doc, json_file, console)
    if plot_dir is not None:
        named = [(f"{out.name}-{spec.name}", spec) for spec in out.figures]
        _write_figures(named, plot_dir, units, force, console)
    _exit_on_failed_checks([out])


@app.command()
@_handle_errors
def gallery(
    output: Annotated[
        Path, typer.Option("--output", "-o", help="Docs folder: writes examples.md and examples/.")
    ] = Path("docs"),
) -> None:
    """Build the reports of every example and the gallery page docs/examples.md."""
    from crashrecon.gallery import build_gallery

    _no_stdout(output, "--output")

    built = build_gallery(output)
    _console().print(f"{len(built.written)} gallery files written under {_plain(output)}")
    if built.failed:
        from rich.markup import escape

        err = Console(stderr=True, highlight=False, soft_wrap=True)
        for name, reason in built.failed:
            err.print(f"[bold red]error:[/] example {escape(name)}: {escape(reason)}")
        total = len(built.failed) + sum(p.suffix == ".html" for p in built.written)
        err.print(f"{len(built.failed)} of {total} example reports failed")
        raise typer.Exit(2)
    # the verdicts of the reports themselves (their Monte Carlo included)
    _exit_on_failed(
        list(built.checks_failed), "the reports say so at their top", list(built.undetermined)
    )


@app.command("examples")
@_handle_errors
def list_examples() -> None:
    """List the shipped example cases."""
    from crashrecon.shipped import example_headers

    console = _console()
    rt = RichTable(show_edge=False, header_style="bold")
    rt.add_column("name")
    rt.add_column("title")
    rt.add_column("reference")
    for name, (title, reference) in example_headers().items():
        rt.add_row(_plain(name), _plain(title), _plain(reference))
    console.print(rt)
    console.print("run one with: crashrecon solve --example NAME")


@app.command("analyses")
@_handle_errors
def list_analyses(
    name: Annotated[
        str | None,
        typer.Argument(help="Show the keys of this analysis type.", show_default=False),
    ] = None,
    markdown: Annotated[
        bool, typer.Option("--markdown", help="Print the full case-file reference as Markdown.")
    ] = False,
) -> None:
    """List the analysis types a case file can use (or the keys of one)."""
    from crashrecon.case import analysis_types

    if name is not None:
        from crashrecon.schema_doc import type_reference

        sys.stdout.write(type_reference(name))
        return
    if markdown:
        from crashrecon.schema_doc import reference_markdown

        sys.stdout.write(reference_markdown())
        return
    console = _console()
    rt = RichTable(show_edge=False, header_style="bold")
    rt.add_column("type")
    rt.add_column("what it does")
    for name, t in analysis_types().items():
        rt.add_row(_plain(name), _plain(t.summary))
    console.print(rt)


@app.command("outputs")
@_handle_errors
def list_outputs(
    analysis_type: Annotated[
        str | None, typer.Argument(help="An analysis type (`crashrecon analyses`).")
    ] = None,
    units: UnitsOpt = "metric",
    markdown: Annotated[
        bool, typer.Option("--markdown", help="Print the outputs of every type as Markdown.")
    ] = False,
) -> None:
    """List the output paths of an analysis type with their units and meaning.

    These are the paths a case names under ``outputs:`` and in links
    (``{from: "<analysis>.<path>"}``), and the ones ``--json`` and ``--csv`` write.
    """
    from crashrecon.solve import outputs_markdown, outputs_of_type

    units = _check_units(units)
    if markdown:
        sys.stdout.write(outputs_markdown(units) + "\n")
        return
    if analysis_type is None:
        _fail("name an analysis type (`crashrecon analyses` lists them), or give --markdown")
    example, rows = outputs_of_type(analysis_type, units)
    console = _console()
    rt = RichTable(show_edge=False, header_style="bold")
    for col in ("output path", "kind", "unit", "meaning"):
        rt.add_column(col, overflow="fold")
    from rich.markup import escape

    for path, kind, unit, meaning in rows:
        rt.add_row(escape(path), kind, unit, escape(meaning))
    console.print(rt)
    console.print(
        f"(read from the shipped example {escape(example)}; list items are shown by their "
        "first index, .0)"
    )


FilterArg = Annotated[
    str | None,
    typer.Argument(help="Show only entries containing this text (any case).", show_default=False),
]
JsonListOpt = Annotated[
    bool, typer.Option("--json", help="Print the entries as JSON (SI units) instead of a table.")
]


@app.command("vehicles")
@_handle_errors
def list_vehicles(
    text: FilterArg = None, as_json: JsonListOpt = False, units: UnitsOpt = "metric"
) -> None:
    """List the shipped NHTSA barrier tests (vehicles with residual crush), or search them.

    The filter matches the test number, make, model, model year, body and test type.
    """
    import dataclasses

    from crashrecon.core._result import to_builtin
    from crashrecon.units import format_value as format_quantity
    from crashrecon.vehicles import barrier_stiffness, barrier_tests, search

    units = _check_units(units)
    fitted = {t: e.id for e in barrier_stiffness() for t in e.tests}
    found = search(
        barrier_tests(),
        text,
        (
            lambda t: t.test,
            lambda t: t.label,
            lambda t: t.body_type,
            lambda t: t.test_type,
        ),
    )
    if text and not found:
        _fail(f"no shipped test matches {text!r}; `crashrecon vehicles` lists them all")
    if as_json:
        doc = [{**to_builtin(dataclasses.asdict(t)), "series": fitted.get(t.test)} for t in found]
        sys.stdout.write(json.dumps(doc, indent=2, ensure_ascii=False) + "\n")
        return
    console = _console()
    rt = RichTable(show_edge=False, header_style="bold")
    for col in ("test", "vehicle", "body", "mass", "speed", "damage width", "points", "series"):
        rt.add_column(col, overflow="fold", no_wrap=col == "series")
    for t in found:
        rt.add_row(
            str(t.test),
            _plain(t.label),
            _plain(t.body_type.lower()),
            format_quantity(t.mass, "mass", units),
            format_quantity(t.speed, "speed", units),
            "not recorded"
            if t.damage_width is None
            else format_quantity(t.damage_width, "length", units),
            str(len(t.crush_profile)),
            _plain(fitted.get(t.test, "")),
        )
    console.print(rt)
    console.print(
        "NHTSA Vehicle Crash Test Database (public domain); `crashrecon stiffness` lists the "
        "fitted series"
    )


@app.command("stiffness")
@_handle_errors
def list_stiffness(
    text: FilterArg = None, as_json: JsonListOpt = False, units: UnitsOpt = "metric"
) -> None:
    """List the shipped crush stiffness coefficients (fitted series, CRASH3 categories).

    The filter matches the id, description, face, test numbers and source. A case file
    uses one as ``stiffness: {test: N}``, ``{series: ID}`` or ``{category: NAME}``.
    """
    from crashrecon.units import format_value as format_quantity
    from crashrecon.vehicles import all_stiffness, crash3_categories, search

    units = _check_units(units)
    found = search(
        all_stiffness(),
        text,
        (
            lambda e: e.id,
            lambda e: e.description,
            lambda e: e.face,
            lambda e: " ".join(map(str, e.tests)),
            lambda e: e.source,
        ),
    )
    if text and not found:
        _fail(f"no stiffness entry matches {text!r}; `crashrecon stiffness` lists them all")
    if as_json:
        sys.stdout.write(
            json.dumps([e.to_dict() for e in found], indent=2, ensure_ascii=False) + "\n"
        )
        return
    console = _console()
    rt = RichTable(show_edge=False, header_style="bold")
    for col in ("id", "face", "tests", "A", "B", "G", "sd A", "sd B", "ρ(A, B)"):
        rt.add_column(col, overflow="fold", no_wrap=col == "id")

    def q(x, kind):
        return "" if x is None else format_quantity(x, kind, units)

    for e in found:
        rt.add_row(
            _plain(e.id),
            e.face,
            " ".join(map(str, e.tests)),
            q(e.stiffness_a, "force_per_width"),
            q(e.stiffness_b, "stiffness_per_width"),
            q(e.stiffness_g, "force"),
            q(e.stiffness_a_sd, "force_per_width"),
            q(e.stiffness_b_sd, "stiffness_per_width"),
            "" if e.correlation is None else f"{e.correlation:+.3f}",
        )
    console.print(rt)
    if not crash3_categories():
        console.print(
            "No CRASH3 categories are shipped: no published table could be checked "
            "(crashrecon/data/README.md)."
        )
    for e in found:
        console.print(f"{_plain(e.id)}: {_plain(e.source)}")


def _version_callback(value: bool) -> None:
    if value:
        from crashrecon import __version__

        typer.echo(f"crashrecon {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_version_callback, is_eager=True, help="Show the version."
        ),
    ] = False,
) -> None:
    """crashrecon: collision reconstruction from the laws of impact and energy."""


def _quiet_numerics() -> None:
    """Keep numpy's and SciPy's warnings off the terminal unless asked (``python -W``).

    An overflow inside a formula is caught by the checks that follow it (a
    non-finite result is an error naming the input); the raw "overflow
    encountered in square" with a source line is noise before that one line.
    """
    import warnings

    if sys.warnoptions:  # the user asked for warnings: show them
        return
    for module in ("numpy", "scipy"):
        warnings.filterwarnings("ignore", module=rf"{module}(\.|$)")
    # numpy's floating-point warnings are attributed to the calling module
    warnings.filterwarnings(
        "ignore",
        message=r".*(overflow|underflow|invalid value|divide by zero) encountered",
        category=RuntimeWarning,
    )


def _usage_message(exc: BaseException) -> str | None:
    """The one-line message of a command-line usage error, else ``None``.

    Recognised by behaviour, not by class: typer raises its own vendored copy
    of click's exceptions (``typer._click``), other versions click's own, and
    both have ``format_message()`` and an integer ``exit_code``.
    """
    names = {c.__name__ for c in type(exc).__mro__}
    ctx = getattr(exc, "ctx", None)
    path = getattr(ctx, "command_path", None) or "crashrecon"
    if "NoArgsIsHelpError" in names:  # its message is the whole help text
        return f"no command given; `{path} --help` lists the commands and options"
    fmt = getattr(exc, "format_message", None)
    if not callable(fmt) or not isinstance(getattr(exc, "exit_code", None), int):
        return None
    text = " ".join(str(fmt()).split())
    return f"{text} (see `{path} --help`)"


def _quick_start() -> Callable[[], None]:
    """Two start-up costs a command-line run need not pay (issue 15; ~60 ms of a solve).

    pydantic scans the entry points of every installed distribution for plugins
    when it builds its first model; the case models use none (an explicit
    PYDANTIC_DISABLE_PLUGINS of the user's wins). And what is imported by now
    (typer, rich, this module) lives until exit, so no garbage collection needs
    to scan it again while the command imports and builds the rest.

    Returns the undo, which :func:`main` calls when it returns or exits: called
    from Python (a script, a test), it leaves the process as it found it — the
    collector sees every object again and the environment (which later child
    processes inherit) loses the variable it did not have.
    """
    import gc
    import os

    ours = "PYDANTIC_DISABLE_PLUGINS" not in os.environ
    if ours:
        os.environ["PYDANTIC_DISABLE_PLUGINS"] = "1"
    gc.freeze()

    def undo() -> None:
        gc.unfreeze()
        if ours:
            os.environ.pop("PYDANTIC_DISABLE_PLUGINS", None)

    return undo


#: Commands given without any option, run without typer's parsing: typer 0.29 coerces
#: the unset value of every --help flag through a pydantic TypeAdapter, which imports
#: pydantic (~0.1 s) for a command that needs none. Same function, same output.
_PLAIN_COMMANDS = {("examples",): list_examples}


def main() -> None:
    """Console-script entry point: one-line errors, exit code 2 for bad input.

    Exit codes (the same for every command): 0 everything holds; 2 bad input
    or usage; 3 a consistency check failed (what was asked for is still
    written, and says so); 130 interrupted.
    """
    _quiet_numerics()
    undo = _quick_start()
    try:
        _main()
    finally:
        undo()


def _main() -> None:
    if len(sys.argv) <= 1:  # typer would print the whole help (to stdout) before raising
        _print_error("no command given; `crashrecon --help` lists the commands and options")
        sys.exit(2)
    try:
        plain = _PLAIN_COMMANDS.get(tuple(sys.argv[1:]))
        code = plain() if plain is not None else app(standalone_mode=False)
        if isinstance(code, int) and code:
            sys.exit(code)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except CrashReconError as exc:
        _print_error(str(exc))
        sys.exit(2)
    except KeyboardInterrupt:
        _err_console().print("interrupted")
        sys.exit(130)
    except Exception as exc:  # usage errors of click/typer and friends
        if "Abort" in {c.__name__ for c in type(exc).__mro__}:
            Console(stderr=True).print("interrupted")
            sys.exit(130)
        message = _usage_message(exc)
        if message is None:
            raise
        _print_error(message)
        sys.exit(2)


def _print_error(message: str) -> None:
    _err_console().print(_error_line(message), soft_wrap=True)


if __name__ == "__main__":  # python -m crashrecon.cli
    main()
