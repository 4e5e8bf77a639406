# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""Error hierarchy: every user mistake is one of these, and the CLI prints it as one line."""


class SwarmPolarError(Exception):
    """Base class of every error swarm_polar raises on purpose."""


class ParameterError(SwarmPolarError, ValueError):
    """A parameter is unknown or outside its allowed range."""


class InputError(SwarmPolarError, ValueError):
    """An input file (initial postures, parameter YAML, recording) is malformed."""
