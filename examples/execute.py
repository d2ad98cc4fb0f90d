"""Execute the example notebooks and store them with their outputs, as they are committed.

    python examples/execute.py                 # all four, full budgets, in place
    python examples/execute.py 02_moving_obstacles.ipynb

Figures are drawn at ``DPI`` dots per inch (Jupyter's inline backend, set for the kernel only: the
notebooks themselves choose nothing), and no execution times are recorded, so that the committed
files stay small and re-running a notebook changes only what its results change.  The test suite
(``tests/test_notebooks.py``) executes them with ``WMR_FAST=1`` budgets through ``execute`` too.
"""
from __future__ import annotations

import argparse
import os
from pathlib import Path
import sys
import time

import nbformat
from nbclient import NotebookClient

HERE = Path(__file__).resolve().parent
#: Resolution of the stored figures (Jupyter's default is 100 on matplotlib >= 3.x): about 25 kB a figure.
DPI = 80


def execute(nb, cwd, fast: bool = False, timeout: int = 900):
    """Run ``nb`` (an nbformat notebook, changed in place) in a fresh python3 kernel started in ``cwd``.

    ``fast`` sets ``WMR_FAST=1`` (the notebooks' small budgets).  ``MPLBACKEND`` is removed from the
    kernel's environment, so the kernel uses Jupyter's inline backend as a user's does.
    """
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    env.pop("WMR_FAST", None)
    if fast:
        env["WMR_FAST"] = "1"
    client = NotebookClient(nb, timeout=timeout, kernel_name="python3", record_timing=False,
                            resources={"metadata": {"path": str(cwd)}},
                            extra_arguments=[f"--InlineBackend.rc={{'figure.dpi': {DPI}}}"])
    client.execute(env=env)
    return nb


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("notebooks", nargs="*", help="notebook file names in examples/ (default all)")
    ap.add_argument("--fast", action="store_true", help="WMR_FAST=1 budgets (not what is committed)")
    args = ap.parse_args(argv)
    paths = [HERE / n for n in args.notebooks] or sorted(HERE.glob("*.ipynb"))
    for path in paths:
        nb = nbformat.read(path, as_version=4)
        t0 = time.perf_counter()
        execute(nb, HERE, fast=args.fast)
        elapsed = time.perf_counter() - t0
        nbformat.write(nb, path)
        print(f"{path.name}: {elapsed:.0f} s, {path.stat().st_size / 1024:.0f} kB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
