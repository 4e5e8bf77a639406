# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
ros2msg schemas as rosbag2 writes them into MCAP.

The schema of a type is its .msg text, then for each message type it depends on (depth-first,
dependencies of a type in sorted order, each once) a line of 80 '=', a line 'MSG: pkg/Type' and
that type's .msg text. Definitions come from the installed packages (`share/<pkg>/msg`) under
AMENT_PREFIX_PATH and sys.prefix, or from the copies shipped in recording/msg/.
"""

import functools
import os
import pathlib
import re
import sys

from swarm_polar.core.errors import InputError

PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16',
              'uint16', 'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring'}
SHIPPED = pathlib.Path(__file__).resolve().parent / 'msg'
SEPARATOR = '=' * 80


def short_name(type_name: str) -> str:
    """'std_msgs/msg/String' or 'std_msgs/String' -> ('std_msgs', 'String')."""
    parts = type_name.split('/')
    if len(parts) == 3 and parts[1] == 'msg':
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    msg = f'not a message type name: {type_name!r}'
    raise InputError(msg)


def _prefixes():
    for entry in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if entry:
            yield pathlib.Path(entry)
    yield pathlib.Path(sys.prefix)


def definition_path(pkg: str, name: str, shipped_only: bool = False) -> str:
    """Path of the .msg file of pkg/name: installed first, then the shipped copy."""
    if not shipped_only:
        for prefix in _prefixes():
            path = prefix / 'share' / pkg / 'msg' / f'{name}.msg'
            if path.is_file():
                return path
    path = SHIPPED / pkg / f'{name}.msg'
    if path.is_file():
        return path
    msg = f'no message definition found for {pkg}/{name}'
    raise InputError(msg)


def dependencies(pkg: str, text: str) -> list[str]:
    """Message types ('pkg/Type') used by the fields of a .msg text, sorted."""
    deps = set()
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        tokens = line.split()
        if len(tokens) > 1 and '=' in tokens[1]:
            continue   # a constant: TYPE NAME=VALUE
        field_type = tokens[0]
        base = re.sub(r'\[.*\]$', '', field_type)
        base = re.sub(r'<=\d+$', '', base)
        if base in PRIMITIVES:
            continue
        if base == 'Header':
            deps.add('std_msgs/Header')
        elif '/' in base:
            dep_pkg, dep = short_name(base)
            deps.add(f'{dep_pkg}/{dep}')
        else:
            deps.add(f'{pkg}/{base}')
    return sorted(deps)


@functools.lru_cache(maxsize=None)
def schema_text(type_name: str, shipped_only: bool = False) -> str:
    """The rosbag2 ros2msg schema text of a message type."""
    pkg, name = short_name(type_name)
    root = definition_path(pkg, name, shipped_only).read_text()
    seen = set()
    parts = [root.rstrip('\n')]

    def visit(dep_pkg, text):
        for dep in dependencies(dep_pkg, text):
            if dep in seen:
                continue
            seen.add(dep)
            p, n = short_name(dep)
            dep_text = definition_path(p, n, shipped_only).read_text()
            parts.append(f'{SEPARATOR}\nMSG: {dep}\n{dep_text.rstrip(chr(10))}')
            visit(p, dep_text)

    visit(pkg, root)
    return '\n'.join(parts) + '\n'
