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
