# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Declare a node's ROS parameters from the core dataclasses (the one source of defaults)."""

import dataclasses
import math

from rcl_interfaces.msg import ParameterDescriptor


def declare(node, cls):
    """
    Declare every field of `cls` as a parameter of `node` and return the validated instance.

    Parameters are dynamically typed so a params file may write `k1: 1` for a float; the
    dataclass converts and validates, raising ParameterError that names the parameter.
    """
    values = {}
    for name, default, unit, allowed, doc in cls.describe():
        text = f'{doc} [{unit}], allowed {allowed}' if unit else f'{doc}, allowed {allowed}'
        descriptor = ParameterDescriptor(description=text, dynamic_typing=True)
        values[name] = node.declare_parameter(name, default, descriptor).value
    return cls.from_mapping(values)


def overrides_yaml(*instances):
    """A params-file document (/** section) that sets every field of the given instances."""
    values = {}
    for instance in instances:
        for f in dataclasses.fields(instance):
            value = getattr(instance, f.name)
            if isinstance(value, float) and math.isinf(value):
                value = '.inf' if value > 0 else '-.inf'
            values[f.name] = value
    lines = ['/**:', '  ros__parameters:']
    for name, value in values.items():
        if value == ():
            continue   # an unset point: the node's default (rcl's YAML has no empty lists)
        if isinstance(value, tuple):
            text = '[' + ', '.join(repr(float(v)) for v in value) + ']'
        elif isinstance(value, bool):
            text = 'true' if value else 'false'
        elif isinstance(value, str) and value not in ('.inf', '-.inf'):
            text = "'" + value.replace("'", "''") + "'"
        elif isinstance(value, str):
            text = value
        else:
            text = repr(value)
        lines.append(f'    {name}: {text}')
    return '\n'.join(lines) + '\n'
