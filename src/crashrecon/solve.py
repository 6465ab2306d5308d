"""Run every analysis of a case (the job behind ``crashrecon solve``)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from crashrecon.case import (
    Case,
    analysis_type,
    analysis_types,
    has_distributions,
    load_case,
    nominal_case,
)
from crashrecon.errors import AnalysisError, CaseFileError, CrashReconError
from crashrecon.output import AnalysisOutput
from crashrecon.shipped import example_path, examples

__all__ = ["AnalysisError", "example_path", "examples", "results_document", "run_case"]


def run_case(case: Case) -> list[AnalysisOutput]:
    """Run each analysis of ``case`` in order; distributions are taken at their nominal value."""
    from crashrecon.links import analysis_order, links_of, substitute_links
    from crashrecon.plausibility import with_plausibility_warnings

    given = case  # its distributions are checked against the plausible ranges too
    if has_distributions(case):
        case = nominal_case(case)
    linked = links_of(case)
    done: dict[str, AnalysisOutput] = {}
    index = {a.name: i for i, a in enumerate(case.analyses)}
    for name in analysis_order(case):
        i = index[name]
        run_on = case
        if any(p.startswith(f"analyses.{name}.") for p in linked):
            run_on = substitute_links(case, name, done)
        spec = run_on.analyses[i]
        try:
            done[name] = analysis_type(spec.type).run(spec, run_on)
        except CaseFileError as exc:
            if exc.path is not None or not case.source:
                raise
            # an adapter's own check ("vehicles.car_B: needs yaw_inertia"): name the file too
            named = CaseFileError(str(exc), path=case.source)
            named.location = exc.location
            raise named from exc
        except CrashReconError as exc:
            # Say where: the core names the field, the case the analysis it came from.
            where = f"{case.source}: " if case.source else ""
            raise AnalysisError(f"{where}analyses[{i}] ({spec.name}): {exc}", exc) from exc
    outputs = [done[a.name] for a in case.analyses]  # reported in the case's order
    outputs = with_plausibility_warnings(given, outputs)
    check_output_paths(case, outputs)
    return outputs


def check_output_paths(case: Case, outputs: list[AnalysisOutput]) -> None:
    """Require every path of ``outputs:`` and ``probabilities:`` to name a numeric result.

    Raises
    ------
    CaseFileError
        A path naming no analysis, no result field, or a result that is not a number.
    """
    questions = [q.output for q in case.probabilities]
    if not case.outputs and not questions:
        return
    from crashrecon.export import output_samples  # the one path resolver

    for where, paths in (("outputs", case.outputs), ("probabilities", questions)):
        for i, path in enumerate(paths):
            loc = f"{where}[{i}]" if where == "outputs" else f"{where}[{i}].output"
            try:
                output_samples(outputs, path)
            except CaseFileError as exc:
                raise CaseFileError(str(exc), location=loc, path=case.source or None) from None
            except (TypeError, ValueError):
                raise CaseFileError(
                    f"output {path!r} is not a numeric result",
                    location=loc,
                    path=case.source or None,
                ) from None


def iter_examples() -> Iterator[tuple[str, Case]]:
    for name, path in examples().items():
        yield name, load_case(path)


def results_document(case: Case, outputs: list[AnalysisOutput]) -> dict[str, Any]:
    """The JSON document of ``crashrecon solve --json``: results in SI with the input echoed."""
    from crashrecon import __version__

    return {
        "crashrecon_version": __version__,
        "units": "SI (m, s, kg, N, J, rad)",
        "case": {
            "source": case.source,
            "sha256": case.sha256,
            "name": case.name,
            "title": case.title,
            "input": case.raw,
            "input_si": case.echo_si(),
        },
        "analyses": [o.to_dict() for o in outputs],
    }


def outputs_of_type(
    type_name: str, units: str = "metric"
) -> tuple[str, list[tuple[str, str, str, str]]]:
    """The output catalogue of an analysis type, from the first shipped example using it.

    Returns ``(example name, [(path, kind, unit, meaning), ...])``.

    Raises
    ------
    CaseFileError
        An unknown type, or one that no shipped example uses.
    """
    import dataclasses

    from crashrecon.export import output_catalogue

    types = analysis_types()
    if type_name not in types:
        raise CaseFileError(
            f"unknown analysis type {type_name!r}; `crashrecon analyses` lists them: "
            f"{', '.join(types)}"
        )
    for name, path in examples().items():
        case = dataclasses.replace(load_case(path), source=f"example:{name}")
        for out in run_case(case):
            if out.type == type_name:
                return name, output_catalogue(out, units)
    raise CaseFileError(
        f"no shipped example uses {type_name!r}; run a case with it and read `--json`"
    )


def outputs_markdown(units: str = "metric") -> str:
    """``docs/outputs-reference.md``: the output paths of every analysis type."""
    import dataclasses

    from crashrecon.export import output_catalogue

    by_type: dict[str, tuple[str, list]] = {}
    for name, path in examples().items():
        case = dataclasses.replace(load_case(path), source=f"example:{name}")
        for out in run_case(case):
            by_type.setdefault(out.type, (name, output_catalogue(out, units)))
    lines = [
        "# Output reference",
        "",
        "Generated by `crashrecon outputs --markdown > docs/outputs-reference.md` (a test keeps it",
        "current). The output paths of each analysis type: what a case names under `outputs:`",
        'and in linked inputs (`{from: "<analysis name>.<output path>"}`), and what `--json` and',
        "`--csv` write. Units are those of the `metric` display system; the JSON is in SI.",
        "List items are shown by their first index (`.0`).",
        "",
    ]
    for type_name, t in analysis_types().items():
        lines += [f"## `{type_name}`", "", t.summary, ""]
        if type_name not in by_type:
            lines += ["No shipped example uses this type yet: see `--json` of a case.", ""]
            continue
        example, rows = by_type[type_name]
        lines += [
            f"From the example `{example}`.",
            "",
            "| output path | kind | unit | meaning |",
            "| --- | --- | --- | --- |",
        ]
        for path, kind, unit, meaning in rows:
            text = meaning.replace("|", "\\|")
            lines.append(f"| `{path}` | {kind} | {unit} | {text} |")
        lines.append("")
    return "\n".join(lines)
