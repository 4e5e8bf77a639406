# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Shared fixtures."""

import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture
def root():
    """The repository root."""
    return ROOT
