# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Shared paths and fixtures of the whole suite.

The tests mirror the package (core/, sim/, nodes/, recording/, paper/; the entry points and
the repository's own checks at the top). Shared helpers live in helpers.py beside this file.
"""

import os
import pathlib
import sys

import pytest

TESTS = pathlib.Path(__file__).resolve().parent
ROOT = TESTS.parent            # the repository
CONFIG = ROOT / 'config'       # the shipped params files
sys.path.insert(0, str(TESTS))   # `import helpers` from every test folder


def pytest_sessionfinish(session, exitstatus):
    """Remove the shared-memory segments of the node processes the tests killed (SIGKILL leaves
    them in /dev/shm, ~33 MB each: 11 GB of memory on a developer machine after a few dozen
    runs, which slowed it)."""
    from helpers import zombie_segments
    zombie_segments()   # best effort: without the fastdds tool nothing is cleaned


@pytest.fixture
def root():
    """The repository root."""
    return ROOT


@pytest.fixture
def ros_env(monkeypatch):
    """Environment with a private ROS_DOMAIN_ID and localhost-only discovery."""
    from helpers import new_domain
    domain = new_domain()
    monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    return dict(os.environ)
