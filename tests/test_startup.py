"""Start-up: a command imports only what it uses (issue 15 item 1).

What is measured (the time) lives in ``benchmarks/run.py --startup``; here only
what is imported, in a fresh interpreter, and the tables that make it so.
"""

from __future__ import annotations

import json
import os
import random
import subprocess
import sys
from pathlib import Path

import pytest

import crashrecon
from crashrecon import _unit_table, units
from crashrecon.analyses import MODULES

SRC = str(Path(crashrecon.__file__).resolve().parents[1])

#: what a plain single solve must not load (the heavy parts it does not use)
NOT_ON_A_PLAIN_SOLVE = ("matplotlib", "dask", "scipy.signal", "scipy.stats", "pint", "numba")

_PROBE = """
import json, sys
sys.argv = ["crashrecon", *json.loads(sys.argv[1])]
from crashrecon.cli import main
try:
    main()
except SystemExit as exc:
    code = exc.code
else:
    code = 0
print(json.dumps({"code": code, "modules": sorted(sys.modules)}), file=sys.stderr)
"""


def _modules_after(*args: str) -> tuple[int, set[str]]:
    code, modules, _ = _run(*args)
    return code, modules


def _run(*args: str) -> tuple[int, set[str], str]:
    """Exit code, the modules loaded and what was printed, of one command in a fresh process."""
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    env["COLUMNS"] = "100"  # the tables' width, whatever the terminal running the tests
    proc = subprocess.run(
        [sys.executable, "-c", _PROBE, json.dumps(args)],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    report = json.loads(proc.stderr.strip().splitlines()[-1])
    return report["code"], set(report["modules"]), proc.stdout


def _loaded(modules: set[str], name: str) -> bool:
    return name in modules or any(m.startswith(name + ".") for m in modules)


@pytest.mark.parametrize(
    "example", ["seed-s2-rear-end", "seed-s7-two-cars", "seed-s9-right-angle"]
)
def test_a_plain_solve_imports_no_figures_no_dask_no_signal_processing(example):
    code, modules = _modules_after("solve", "--example", example)
    assert code == 0
    assert "crashrecon.solve" in modules  # the probe did run a solve
    loaded = [name for name in NOT_ON_A_PLAIN_SOLVE if _loaded(modules, name)]
    assert loaded == [], f"a plain solve of {example} imported {loaded}"
    # only the adapters the case uses, not every analysis's schema
    adapters = {m for m in modules if m.startswith("crashrecon.analyses.")}
    assert "crashrecon.analyses.signals" not in adapters
    assert len(adapters) <= 3, adapters


def test_the_spring_models_time_domain_check_runs_without_scipy():
    # the check is shown (solve prints it), and core/_ode.py integrates it: no
    # scipy.integrate (0.5–1 s to import) nor scipy.optimize on this path
    code, modules, printed = _run("solve", "--example", "seed-s7-two-cars")
    assert code == 0
    checks = printed[printed.index("Checks") :]
    assert " ok │ time-domain integration" in checks  # the check ran, and passed
    assert not _loaded(modules, "scipy"), sorted(m for m in modules if m.startswith("scipy"))
    assert not _loaded(modules, "numpy.ma")  # np.unique imports it (13 ms)


def test_listing_the_examples_validates_none():
    code, modules = _modules_after("examples")
    assert code == 0
    assert not {m for m in modules if m.startswith("crashrecon.analyses.")}
    assert not _loaded(modules, "scipy") and not _loaded(modules, "pint")
    # nor builds a schema: the listing runs without typer's parsing (cli._PLAIN_COMMANDS)
    assert not _loaded(modules, "pydantic")
    assert "importlib.metadata" not in modules  # __version__ is looked up when printed


def test_the_plain_listing_prints_what_the_typer_command_prints():
    from typer.testing import CliRunner

    from crashrecon.cli import app

    code, _, printed = _run("examples")  # at COLUMNS=100
    res = CliRunner().invoke(app, ["examples"], terminal_width=100, env={"COLUMNS": "100"})
    assert code == 0 and res.exit_code == 0
    assert "seed-s7-two-cars" in printed
    assert printed == res.output
    # and --version still prints the version, looked up on first use
    code, _, printed = _run("--version")
    assert code == 0 and printed.strip() == f"crashrecon {crashrecon.__version__}"


def test_the_type_table_names_the_module_of_every_registered_type():
    from crashrecon.case import _REGISTRY, analysis_types

    registered = {
        name: t.spec.__module__.rpartition(".")[2]
        for name, t in analysis_types().items()
        if t.spec.__module__.startswith("crashrecon.analyses.")
    }
    missing = {n: m for n, m in registered.items() if MODULES.get(n) != m}
    assert not missing, f"add to crashrecon.analyses.MODULES: {missing}"
    assert set(MODULES) <= set(_REGISTRY), set(MODULES) - set(_REGISTRY)


def test_unknown_types_are_listed_without_importing_the_adapters():
    from crashrecon.case import analysis_type_names

    assert set(MODULES) <= set(analysis_type_names())


def test_the_unit_table_is_what_pint_says():
    """Every table factor is pint's own (regenerate with benchmarks/make_unit_table.py)."""
    for (unit, kind), factor in _unit_table.PARSE.items():
        assert units._parse_with_pint(f"1 {unit}", kind, "value") == factor, (unit, kind)
    for (kind, system), got in _unit_table.DISPLAY.items():
        assert units._factor_with_pint(kind, system) == got, (kind, system)


def test_the_table_parses_values_as_pint_does():
    # an independent value: pint itself, on many numbers and every table unit
    rng = random.Random(15)
    numbers = ["48.3", "1e-3", "2.5E4", "-7", "0", ".5", "1200.", "3.14159265358979"]
    numbers += [repr(rng.uniform(0, 1e5)) for _ in range(20)]
    for (unit, kind), _ in _unit_table.PARSE.items():
        for text in rng.sample(numbers, 6):
            fast = units.parse_quantity(f"{text} {unit}", kind)
            slow = units._parse_with_pint(f"{text} {unit}", kind, "value")
            assert fast == pytest.approx(slow, rel=1e-15, abs=0.0), (text, unit, kind)


def test_units_outside_the_table_still_go_to_pint():
    assert units.parse_quantity("1 mile/hour", "speed") == pytest.approx(0.44704, rel=1e-12)
    assert units.parse_quantity("48,3 km/h", "speed") == pytest.approx(48.3 / 3.6, rel=1e-12)
    with pytest.raises(crashrecon.errors.UnitError, match="not a finite"):
        units.parse_quantity("1e400 kg", "mass")
    with pytest.raises(crashrecon.errors.UnitError, match="not a speed"):
        units.parse_quantity("3 kg", "speed")


def test_main_called_from_python_leaves_the_process_as_it_was(monkeypatch, capsys):
    # the CLI's start-up shortcuts (gc.freeze, PYDANTIC_DISABLE_PLUGINS) are undone on return
    import gc

    from crashrecon import cli

    monkeypatch.delenv("PYDANTIC_DISABLE_PLUGINS", raising=False)
    monkeypatch.setattr(sys, "argv", ["crashrecon", "--version"])
    frozen = gc.get_freeze_count()
    seen = {}
    real = cli._main

    def spy() -> None:  # inside main: the shortcuts are on
        seen["env"] = os.environ.get("PYDANTIC_DISABLE_PLUGINS")
        seen["frozen"] = gc.get_freeze_count()
        real()

    monkeypatch.setattr(cli, "_main", spy)

    def run() -> object:
        try:
            cli.main()
        except SystemExit as exc:
            return exc.code
        return 0

    assert run() in (0, None)
    assert seen["env"] == "1" and seen["frozen"] > frozen
    assert "PYDANTIC_DISABLE_PLUGINS" not in os.environ
    assert gc.get_freeze_count() == frozen
    assert capsys.readouterr().out.strip() == f"crashrecon {crashrecon.__version__}"
    # a value the user set stays as it was
    monkeypatch.setenv("PYDANTIC_DISABLE_PLUGINS", "0")
    assert run() in (0, None)
    assert os.environ["PYDANTIC_DISABLE_PLUGINS"] == "0"
