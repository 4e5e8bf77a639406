# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""The docs point only at what exists: every repository path that README.md, docs/ and the
package's docstrings and comments name."""

import re

from conftest import ROOT

# a relative path with a folder and a file extension, not part of a URL or an absolute path
PATH = re.compile(r'(?<![\w./~$<-])((?:[\w-]+/)+[\w.-]+\.(?:py|md|yaml|yml|json|sh|txt|toml|'
                  r'xml|csv|msg|cfg|mcap|html|png))\b')
OUTPUTS = ('runs/', 'DIR/', 'figures/')   # what the commands write, named as examples


def _documents():
    yield ROOT / 'README.md'
    yield from sorted((ROOT / 'docs').glob('*.md'))
    for folder in ('swarm_polar', 'scripts', 'benchmarks'):
        yield from sorted((ROOT / folder).rglob('*.py'))
        yield from sorted((ROOT / folder).rglob('*.md'))


def missing_paths(text, where):
    """The paths named in text that exist neither from the repository's root, nor from the
    package (docstrings name modules as nodes/world.py), nor from the folder `where`."""
    found = []
    for number, line in enumerate(text.splitlines(), 1):
        for match in PATH.finditer(line):
            path = match.group(1)
            if path.startswith(OUTPUTS):
                continue
            if not any((base / path).exists() for base in (ROOT, ROOT / 'swarm_polar', where)):
                found.append(f'{number}: {path}')
    return found


def test_every_repository_path_the_docs_name_exists():
    missing = {str(doc.relative_to(ROOT)): missing_paths(doc.read_text(), doc.parent)
               for doc in _documents()}
    assert {doc: paths for doc, paths in missing.items() if paths} == {}


def test_a_path_that_does_not_exist_is_found():
    text = ('See `sim/kernels.py`, config/aggregation.yaml and test/ros/test_wire.py;\n'
            'https://github.com/ros2/rclpy/blob/rolling/README.md and /tmp/x/y.py are not ours.\n'
            'Output: runs/run.mcap.')
    assert missing_paths(text, ROOT) == ['1: test/ros/test_wire.py']


def _numbers(text):
    """Every decimal number in text, as (value, decimals); thousands commas dropped."""
    found = []
    for token in re.findall(r'(?<![\w.])\d[\d,]*(?:\.\d+)?', text):
        plain = token.replace(',', '')
        found.append((float(plain), len(plain.split('.')[1]) if '.' in plain else 0))
    return found


def unsourced_figures(document, root=ROOT):
    """The figures of document's tables that their section's record does not hold: a table
    sits under a heading naming `benchmarks/results/X.json` or `docs/X.json`, and each of
    its numbers must be one of that record's, as printed or rounded to its digits."""
    missing, record = [], None
    for line in document.splitlines():
        if line.startswith('#'):
            names = re.findall(r'`((?:benchmarks/results|docs)/[\w.,=-]+\.json)`', line)
            record = None
            if names:
                path = root / names[0]
                record = [value for value, _ in _numbers(path.read_text())] \
                    if path.exists() else f'{names[0]} does not exist'
        elif line.startswith('|') and not set(line) <= set('|-: '):
            if record is None or isinstance(record, str):
                missing.append(f'{record or "no record named"}: {line}')
                continue
            for value, decimals in _numbers(line):
                if not any(round(r, decimals) == value for r in record):
                    missing.append(f'{value}: {line}')
    return missing


def test_every_figure_of_the_performance_tables_is_in_a_benchmarks_record():
    text = (ROOT / 'docs' / 'PERFORMANCE.md').read_text()
    assert unsourced_figures(text) == []
    assert '| ' in text                     # there are tables to check


def test_a_figure_no_record_holds_is_found(tmp_path):
    (tmp_path / 'benchmarks' / 'results').mkdir(parents=True)
    (tmp_path / 'benchmarks' / 'results' / 'b.json').write_text('{"lines": ["rate 1,234.56"]}')
    document = ('## A (`benchmarks/results/b.json`)\n| case | rate |\n|---|---|\n'
                '| one | 1,234.6 |\n| two | 99.0 |\n## B\n| x | 3 |\n')
    assert unsourced_figures(document, tmp_path) == ['99.0: | two | 99.0 |',
                                                     'no record named: | x | 3 |']
