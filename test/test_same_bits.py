# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The same bits on every CPU (docs/ARCHITECTURE.md, "The same bits").

numpy picks its SIMD kernels by CPU: on AVX-512 its atan2 rounds differently from the C library
that numba's kernels call. So every function that more than one path evaluates has one
implementation: numpy's ufunc, elementwise, and the kernels use only correctly rounded
arithmetic. These tests check the two halves of that rule on any CPU, and run the equality
tests again in every narrower numpy dispatch this CPU allows.
"""

import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest
from numpy._core import _multiarray_umath as umath

from conftest import ROOT

# The C library's functions that are not correctly rounded: a kernel calling one gives bits
# that depend on the library (and numpy's SIMD kernels do not call it on every CPU).
INEXACT = ('atan2', 'atan', 'asin', 'acos', 'sin', 'cos', 'tan', 'sinh', 'cosh', 'tanh',
           'asinh', 'acosh', 'atanh', 'exp', 'exp2', 'expm1', 'log', 'log2', 'log10', 'log1p',
           'pow', 'hypot', 'cbrt', 'erf', 'erfc', 'lgamma', 'tgamma', 'sincos')
_CALL = re.compile(r'call [^@]*@"?(?:llvm\.)?([A-Za-z_]\w*?)(?:\.f64|\.f32)?"?\(\w+ (%[\w.]+)')
_FROM_INT = re.compile(r'(%[\w.]+) = sitofp ')

# What the equality tests are: kernels against numpy, the world's kernel-built rab tables (450
# robots: cell lists), and a ROS run over 3 robot processes against the batch engine.
EQUALITY = ['test/sim/test_kernels.py', 'test/test_same_bits.py::test_numpy_is_elementwise',
            'test/sim/test_bodies.py::'
            'test_avoidance_finds_the_same_neighbours_with_and_without_the_kernels',
            'test/nodes/test_world_node.py::test_rab_rows_hold_each_robots_readings_then_its_'
            'beacons',
            'test/nodes/test_equivalence.py::test_lockstep_ros_run_equals_batch_engine'
            '[aggregation.yaml-3]']


def _inputs(n=4099):
    rng = np.random.default_rng(7)
    return rng.normal(scale=3.0, size=n), rng.normal(scale=3.0, size=n)


@pytest.mark.parametrize('name', ['arctan2', 'hypot', 'remainder', 'sin', 'cos', 'sqrt',
                                  'sinc'])
def test_numpy_is_elementwise(name):
    # The rule's first half: a numpy function gives an element the same bits whatever array
    # it comes in (a robot node's few readings, a batch of swarms, a strided view, a scalar,
    # in place), so one process's paths agree in any dispatch. Each length up to 33 covers
    # every SIMD tail a vector of up to 8 doubles leaves.
    f = getattr(np, name)
    a, b = _inputs()
    args = (a, b) if name in ('arctan2', 'hypot', 'remainder') else (a,)
    whole = f(*args)
    for length in range(1, 34):
        parts = [f(*(x[k:k + length] for x in args)) for k in range(0, 700, length)]
        assert np.concatenate(parts)[:700].tobytes() == whole[:700].tobytes(), length
    assert f(*(x[::3] for x in args)).tobytes() == whole[::3].tobytes()
    scalars = np.array([f(*(float(x[k]) for x in args)) for k in range(300)])
    assert scalars.tobytes() == whole[:300].tobytes()
    if isinstance(f, np.ufunc):
        inplace = a.copy()
        f(inplace, *args[1:], out=inplace)
        assert inplace.tobytes() == whole.tobytes()


def _libm_calls(source):
    """
    The inexact C-library functions the LLVM IR of njit functions calls on a float. Of an
    integer converted to float they count no result: numba's int-to-str counts digits with
    log10 (an error message's).
    """
    ints = set(_FROM_INT.findall(source))
    return sorted({name for name, arg in _CALL.findall(source)
                   if name in INEXACT and arg not in ints})


def test_the_kernels_call_no_inexact_function_of_the_c_library(tmp_path):
    # The rule's second half, on any CPU: no compiled kernel's LLVM IR calls a transcendental
    # function on a float (numba's np.arctan2 is the C library's atan2, which numpy's SIMD
    # kernels do not equal on AVX-512). A fresh numba cache: cached code has no IR.
    # The negative control: a kernel calling np.arctan2 is caught by the same scan.
    script = """
import json, numba, numpy as np
from swarm_polar.sim import _jit, kernels
kernels.load()
xy, alive = np.random.default_rng(1).uniform(0, 30, (1, 401, 2)), np.ones((1, 401), bool)
kernels.select(xy, 2.0, alive)                     # the cell lists' kernels
kernels.first_with(xy, 2.0, alive, np.zeros((1, 401)), np.ones((1, 401)))
ir = {}
for name, f in sorted(vars(_jit).items()):
    if isinstance(f, numba.core.registry.CPUDispatcher):
        ir[name] = '\\n'.join(f.inspect_llvm(sig) for sig in f.signatures)
control = numba.njit(lambda y, x: np.arctan2(y, x) + np.hypot(y, x))
control(1.0, 2.0)
ir['control'] = control.inspect_llvm(control.signatures[0])
print(json.dumps(ir))
"""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    r = subprocess.run([sys.executable, '-c', script], env=env, capture_output=True, text=True,
                       timeout=300, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-2000:]
    ir = json.loads(r.stdout)
    assert _libm_calls(ir.pop('control')) == ['atan2', 'hypot']
    assert {'neighbour_lists', 'readings_within', 'relative_bearings', 'project_all'} <= set(ir)
    assert all(ir.values())               # every kernel was compiled and read
    assert {name: _libm_calls(text) for name, text in ir.items() if _libm_calls(text)} == {}


def _narrower_dispatches():
    """
    NPY_DISABLE_CPU_FEATURES values for the narrower numpy dispatches of this CPU that other
    machines run in: numpy's baseline (every target disabled), then, on an AVX-512 CPU, an
    AVX2 machine's (X86_V4 and every target after it disabled).
    """
    found = [t for t in umath.__cpu_dispatch__ if umath.__cpu_features__.get(t)]
    return [' '.join(found[k:]) for k, t in enumerate(found) if k == 0 or t == 'X86_V4']


def _found(env):
    r = subprocess.run([sys.executable, '-c', 'from numpy._core import _multiarray_umath as u;'
                        'print(" ".join(t for t in u.__cpu_dispatch__ '
                        'if u.__cpu_features__.get(t)))'],
                       env=env, capture_output=True, text=True, check=True)
    return r.stdout.split()


def test_every_path_agrees_in_every_narrower_numpy_dispatch(tmp_path, ros_env):
    # The suite runs in this CPU's widest numpy dispatch; here the equality tests run again
    # in each narrower one, down to numpy's baseline (which calls the C library's atan2, as
    # numba does). On an AVX-512 CPU this covers an AVX2 machine's configuration and the
    # baseline, where numpy's arctan2 bits differ from the widest one's (asserted below, so
    # the runs test different implementations). On a CPU without AVX-512 the widest and the
    # narrower dispatches all take the C library's atan2: then these runs prove only that the
    # engines agree there, and the kernels' IR test above is what would catch a kernel
    # computing its own atan2.
    levels = _narrower_dispatches()
    assert levels or umath.__cpu_dispatch__ == []
    a, b = _inputs()
    widest = np.arctan2(a, b)
    np.save(tmp_path / 'inputs.npy', np.stack([a, b]))
    for disabled in levels:
        env = dict(ros_env, NPY_DISABLE_CPU_FEATURES=disabled)
        assert not set(_found(env)) & set(disabled.split()), disabled
        if umath.__cpu_features__.get('AVX512_SKX') and disabled == levels[0]:
            r = subprocess.run([sys.executable, '-c', 'import sys, numpy as np; a, b = np.load('
                                'sys.argv[1]); sys.stdout.buffer.write(np.arctan2(a, b).'
                                'tobytes())', str(tmp_path / 'inputs.npy')], env=env,
                               capture_output=True, check=True)
            assert r.stdout != widest.tobytes()      # this CPU's SIMD atan2 really differs
        r = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider',
                            *EQUALITY], env=env, capture_output=True, text=True, timeout=600,
                           cwd=ROOT)
        assert r.returncode == 0, (disabled, r.stdout[-3000:])
        assert ' passed' in r.stdout.splitlines()[-1] and 'failed' not in r.stdout

