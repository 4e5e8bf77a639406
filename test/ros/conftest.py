# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Fixtures for tests that run ROS 2: a private domain per test."""

import os

import pytest
from ros_helpers import new_domain


@pytest.fixture
def ros_env(monkeypatch):
    """Environment with a private ROS_DOMAIN_ID and localhost-only discovery."""
    domain = new_domain()
    monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    return dict(os.environ)
