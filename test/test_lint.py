# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Lint: flake8 (line length 99) and a copyright header in every source file."""

import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
SOURCES = ['swarm_polar', 'test', 'scripts', 'benchmarks', 'docs', 'setup.py']


def _python_files():
    for entry in SOURCES:
        path = ROOT / entry
        yield from ([path] if path.is_file() else sorted(path.rglob('*.py')))


def test_flake8():
    r = subprocess.run([sys.executable, '-m', 'flake8', *[str(ROOT / s) for s in SOURCES]],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stdout + r.stderr


def test_copyright_headers():
    missing = [str(p.relative_to(ROOT)) for p in _python_files()
               if 'Copyright' not in ''.join(p.read_text().splitlines(True)[:3])]
    assert not missing
