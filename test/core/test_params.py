# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Parameters: one source of defaults, validation with the name, value and allowed range."""

import math

import pytest

from swarm_polar.core.errors import InputError, ParameterError
from swarm_polar.core.params import SwarmParams, WorldParams
from swarm_polar.core.params_file import read_sections


@pytest.mark.parametrize('name, value, message', [
    ('k1', -0.5, r"'k1': -0.5 is out of range \(allowed: \(0.0, inf\)"),
    ('eps', 1.0, r"'eps': 1.0 is out of range \(allowed: \(0.0, 1.0\)"),
    ('robots', 0, r"'robots': 0 is out of range"),
    ('behaviour', 'swim', r"'behaviour': 'swim' is not allowed \(allowed: one of aggregation"),
    ('dropout', 1.0, r"'dropout'"),
    ('k2', 'abc', r"'k2': 'abc' is not a float"),
    ('k3', math.nan, r"'k3': NaN"),
])
def test_bad_values_are_refused_naming_the_parameter(name, value, message):
    with pytest.raises(ParameterError, match=message):
        SwarmParams(**{name: value})


def test_unknown_parameter_is_refused():
    with pytest.raises(ParameterError, match="unknown parameter 'kk1'"):
        SwarmParams.from_mapping({'kk1': 1.0})


def test_values_are_coerced_and_inf_allowed():
    p = SwarmParams.from_mapping({'robots': '12', 'k1': '0.7', 'sensing_radius': 'inf'})
    assert p.robots == 12 and p.k1 == 0.7 and math.isinf(p.sensing_radius)
    assert WorldParams(mode='realtime').mode == 'realtime'


def test_every_parameter_is_documented():
    for name, default, unit, allowed, doc in SwarmParams.describe():
        assert doc and allowed, name


def test_params_file_merges_wildcard_and_node_sections(root):
    values = read_sections(root / 'config' / 'flocking_circle.yaml')
    assert values['behaviour'] == 'flocking' and values['mode'] == 'lockstep'
    assert math.isinf(values['sensing_radius'])
    SwarmParams.from_mapping(values, ignore_unknown=True)


def test_params_file_errors(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('world:\n  robots: 3\n')
    with pytest.raises(InputError, match='no ros__parameters'):
        read_sections(bad)
    bad.write_text('a: [\n')
    with pytest.raises(InputError, match='not valid YAML'):
        read_sections(bad)
    with pytest.raises(InputError, match='cannot read'):
        read_sections(tmp_path / 'missing.yaml')


def test_parameter_reference_matches_the_code(root):
    import importlib.util
    spec = importlib.util.spec_from_file_location('gen', root / 'docs' / 'gen_parameters.py')
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    text = (root / 'docs' / 'PARAMETERS.md').read_text()
    assert gen.render(text) == text, 'run: python docs/gen_parameters.py'
