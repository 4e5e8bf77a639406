# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Declare a node's ROS parameters from the core dataclasses (the one source of defaults)."""

import dataclasses
import math

from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult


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
    instance = cls.from_mapping(values)
    node.add_on_set_parameters_callback(lambda changes: _refuse(cls, instance, changes))
    return instance


def _refuse(cls, instance, changes):
    """
    `ros2 param set` on a running node: a value outside its range is refused with the reason,
    any other as read-only (a node reads its parameters when it starts; a run's robots, world
    and recorder must agree on them). Parameters of other classes are not this one's to judge.
    """
    from swarm_polar.core.errors import ParameterError
    mine = [change for change in changes if change.name in cls.names()]
    for change in mine:
        try:
            cls.from_mapping({**dataclasses.asdict(instance), change.name: change.value})
        except ParameterError as err:
            return SetParametersResult(successful=False, reason=str(err))
    if mine:
        names = ', '.join(change.name for change in mine)
        return SetParametersResult(successful=False, reason=(
            f'{names}: read-only while the node runs (it reads its parameters when it starts: '
            'start it again with the new value)'))
    return SetParametersResult(successful=True)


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
