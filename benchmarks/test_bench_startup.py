"""Start-up time of the command line, as ratios to the imports it cannot avoid (issue 14).

- ``stiffness-pin --help`` against ``python -c "import numpy"`` (target ≤ 1.5×): registering the
  parsers imports no Pinocchio, scipy or family module;
- ``stiffness-pin analyze ur5`` against ``python -c "import pinocchio, numpy, scipy.linalg"``
  (target ≤ 1.5×): a command imports only what it uses.

Each round runs the four processes back to back, so that a ratio compares runs that saw the same
machine; the recorded figure is the median of the per-round ratios. The processes inherit this
environment (the same interpreter and installed package).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

#: every test here runs the command line as processes
pytestmark = pytest.mark.process

PYTHON = sys.executable
#: the installed console script beside this interpreter, else ``python -m stiffness_pin``
SCRIPT = [shutil.which("stiffness-pin", path=os.path.dirname(PYTHON)) or "stiffness-pin"]
if not os.path.exists(SCRIPT[0]):
    SCRIPT = [PYTHON, "-m", "stiffness_pin"]

COMMANDS = {
    "import numpy": [PYTHON, "-c", "import numpy"],
    "help": [*SCRIPT, "--help"],
    "import deps": [PYTHON, "-c", "import pinocchio, numpy, scipy.linalg"],
    "analyze ur5": [*SCRIPT, "analyze", "ur5"],
}


#: the processes may write their bytecode (``__pycache__``), as an installed package has it:
#: with PYTHONDONTWRITEBYTECODE set, every run would compile our modules from source (about
#: 30 ms of ``--help``) while numpy's are precompiled; the warm-up round writes them
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def _seconds(argv: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True,
                   env=ENV)
    return time.perf_counter() - t0


def test_startup_ratios(benchmark, tools):
    rounds: list[dict[str, float]] = []

    def one_round():
        rounds.append({key: _seconds(argv) for key, argv in COMMANDS.items()})

    benchmark.pedantic(one_round, rounds=7, iterations=1, warmup_rounds=1)
    help_ratio = float(np.median([r["help"] / r["import numpy"] for r in rounds]))
    analyze_ratio = float(np.median([r["analyze ur5"] / r["import deps"] for r in rounds]))
    if not benchmark.disabled:
        tools.results["ratio help/import numpy"] = help_ratio
        tools.results["ratio analyze ur5/import deps"] = analyze_ratio
        for key in COMMANDS:
            tools.results[f"startup {key}"] = float(np.median([r[key] for r in rounds]))
    assert help_ratio > 0 and analyze_ratio > 0


def test_help_imports_no_numerical_library():
    """The property behind the --help ratio: registering every parser imports neither Pinocchio
    nor scipy nor the robot module nor a family's computing modules (checked in a fresh
    interpreter). A family's package (lazy), its ``options`` (the defaults the parsers show) and
    its ``errors`` may load: they import no numerical library."""
    code = ("import sys, contextlib, io\n"
            "from stiffness_pin.cli.app import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n"
            "        main(['--help'])\n"
            "    except SystemExit:\n"
            "        pass\n"
            "families = ('control', 'studies', 'workspace', 'flexible', 'identification')\n"
            "light = {f'stiffness_pin.{f}{s}' for f in families\n"
            "         for s in ('', '.options', '.errors')}\n"
            "heavy = [m for m in sys.modules if m.split('.')[0] in ('pinocchio', 'scipy')\n"
            "         or m.startswith(tuple(f'stiffness_pin.{f}' for f in families))\n"
            "         and m not in light\n"
            "         or m.startswith('stiffness_pin.robot')]\n"
            "print(','.join(sorted(heavy)))\n")
    out = subprocess.run([PYTHON, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
