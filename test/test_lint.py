# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Lint: ruff with the project's ruff.toml, short functions, a copyright header everywhere."""

import ast
import shutil
import subprocess
import sys

from conftest import ROOT

SOURCES = ['swarm_polar', 'test', 'scripts', 'benchmarks', 'docs', 'setup.py']
MAX_FUNCTION_LINES = 50


def _python_files(entries=SOURCES):
    for entry in entries:
        path = ROOT / entry
        yield from ([path] if path.is_file() else sorted(path.rglob('*.py')))


def _ruff(*args, cwd=ROOT):
    ruff = shutil.which('ruff', path=str(ROOT / '.venv' / 'bin')) or shutil.which('ruff')
    cmd = [ruff] if ruff else [sys.executable, '-m', 'ruff']
    return subprocess.run([*cmd, 'check', '--no-cache', *args], capture_output=True,
                          text=True, cwd=cwd)


def test_ruff_is_clean_with_the_project_settings():
    r = _ruff(*SOURCES)
    assert r.returncode == 0, r.stdout + r.stderr


def test_ruff_fails_on_planted_violations(tmp_path):
    # Each rule the project adds to flake8's: complexity, zip(strict=), files opened without
    # `with`, double quotes; and flake8's own line length.
    (tmp_path / 'ruff.toml').write_text((ROOT / 'ruff.toml').read_text())
    branches = ''.join(f'    if x == {k}:\n        return {k}\n' for k in range(14))
    (tmp_path / 'planted.py').write_text(
        'def complex_one(x):\n' + branches + '    return -1\n\n\n'
        'def pairs(a, b):\n    return list(zip(a, b))\n\n\n'
        'def read(path):\n    f = open(path)\n    return f.read()\n\n\n'
        'NAME = "double"\n'
        f"LONG = '{'x' * 100}'\n")
    r = _ruff('planted.py', cwd=tmp_path)
    assert r.returncode == 1
    for code in ('C901', 'B905', 'SIM115', 'Q000', 'E501'):
        assert code in r.stdout, (code, r.stdout)


def test_functions_are_short():
    long = []
    for path in _python_files(['swarm_polar']):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                lines = node.end_lineno - node.lineno + 1
                if lines > MAX_FUNCTION_LINES:
                    long.append(f'{path.relative_to(ROOT)}:{node.lineno} {node.name} ({lines})')
    assert not long


def _public_functions(path):
    """Module-level public functions and the public methods of public classes."""
    tree = ast.parse(path.read_text())
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and not node.name.startswith('_'):
            yield node
        if isinstance(node, ast.ClassDef) and not node.name.startswith('_'):
            yield from (m for m in node.body if isinstance(m, ast.FunctionDef)
                        and not m.name.startswith('_'))


def test_public_functions_a_user_imports_have_type_hints():
    missing = []
    for path in _python_files(['swarm_polar/core', 'swarm_polar/sim', 'swarm_polar/recording']):
        if path.name == '_jit.py':     # numba's compiled loops, called through kernels.py
            continue
        for f in _public_functions(path):
            args = [a for a in f.args.args + f.args.kwonlyargs if a.arg not in ('self', 'cls')]
            if f.returns is None or any(a.annotation is None for a in args):
                missing.append(f'{path.relative_to(ROOT)}:{f.lineno} {f.name}')
    assert not missing


def test_copyright_headers():
    missing = [str(p.relative_to(ROOT)) for p in _python_files()
               if 'Copyright' not in ''.join(p.read_text().splitlines(True)[:3])]
    assert not missing
