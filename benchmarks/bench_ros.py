# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
ROS 2 swarm: wall time and lockstep steps/s, start-up, CPU and memory per process, realtime
period accuracy, recording overhead, replay speed.

Run: .venv/bin/python benchmarks/bench_ros.py [--iterations 2000] [--big-iterations 2000]
         [--cases table,recording,live,realtime,replay]
Each case runs scripts/spawn_swarm.py in its own ROS domain; figures are printed as measured.
`recording` and `live` run the same N = 100 swarm without and with --record (--view FILE.rrd)
back to back, so their ratio holds when the machine's speed drifts.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import psutil
from swarm_polar.machine import cpu_ticks, describe, steal_percent
from swarm_polar.recording import mcap_io

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SPAWN = [sys.executable, os.path.join(ROOT, 'scripts', 'spawn_swarm.py')]
DOMAIN = [40]


def run(n, processes, iterations, extra=(), behaviour='aggregation'):
    """One spawner run; returns a dict of figures."""
    DOMAIN[0] += 1
    tmp = tempfile.mkdtemp()
    out = os.path.join(tmp, 'run.json')
    env = dict(os.environ, ROS_DOMAIN_ID=str(DOMAIN[0]),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    cmd = SPAWN + ['--params-file', os.path.join(ROOT, 'config', f'{behaviour}.yaml'),
                   '--with-world', '--robots', str(n), '--processes', str(processes),
                   '--iterations', str(iterations), '--json', out, *extra]
    ticks = cpu_ticks()
    start = time.monotonic()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True)
    parent = psutil.Process(proc.pid)
    peak_rss, cpu = {}, {}
    while proc.poll() is None:
        try:
            for child in parent.children(recursive=True):
                with child.oneshot():
                    peak_rss[child.pid] = max(peak_rss.get(child.pid, 0),
                                              child.memory_info().rss)
                    t = child.cpu_times()
                    cpu[child.pid] = t.user + t.system
        except psutil.Error:
            pass
        time.sleep(0.5)
    wall = time.monotonic() - start
    steal = steal_percent(ticks, cpu_ticks())
    err = proc.stderr.read()
    discovery = None
    for line in err.splitlines():
        if 'all robots connected after' in line:
            discovery = float(line.split('after')[1].split('s')[0])
    doc = None
    if os.path.exists(out):
        with open(out) as stream:
            doc = json.load(stream)
    run_wall = doc['wall_seconds'] if doc else float('nan')
    return {'n': n, 'processes': processes, 'iterations': iterations, 'ok': proc.returncode == 0,
            'wall_total': wall, 'run_seconds': run_wall, 'steps_per_s': iterations / run_wall,
            'discovery': discovery, 'procs': len(peak_rss),
            'rss_mb_per_proc': (sum(peak_rss.values()) / max(len(peak_rss), 1)) / 2 ** 20,
            'cpu_s_per_proc': sum(cpu.values()) / max(len(cpu), 1),
            'cpu_ms_per_step': 1e3 * sum(cpu.values()) / iterations, 'steal': steal,
            'stderr': err,
            'doc': doc}


CASES = ('table', 'recording', 'live', 'realtime', 'replay')


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--iterations', type=int, default=2000, help='N = 10 runs')
    parser.add_argument('--big-iterations', type=int, default=2000,
                        help='N = 100 runs (2000: the paper run)')
    parser.add_argument('--skip-100-processes', action='store_true')
    parser.add_argument('--cases', default=','.join(CASES),
                        help=f'comma-separated, of {", ".join(CASES)}')
    args = parser.parse_args()
    chosen = args.cases.split(',')
    print(describe(), flush=True)
    if 'table' in chosen:
        table(args)
    if 'recording' in chosen:
        side_by_side(args, 'recording', lambda tmp: ('--record', os.path.join(tmp, 'r.mcap')))
    if 'live' in chosen:
        side_by_side(args, 'live view', lambda tmp: ('--view', os.path.join(tmp, 'live.rrd')))
    if 'realtime' in chosen:
        for n in (10, 100):    # how closely the step period is held
            period = realtime_stats(n)
            print(f"realtime N = {n}: target {period['period_target'] * 1e3:.1f} ms, mean "
                  f"{period['period_mean'] * 1e3:.1f} ms, std "
                  f"{period['period_std'] * 1e3:.2f} ms, max {period['period_max'] * 1e3:.1f} "
                  'ms', flush=True)
    if 'replay' in chosen:
        replay_speed()
    return 0


def table(args):
    """Lockstep steps/s, start-up, memory and CPU for N = 10 and 100 over P processes."""
    print(f"{'N':>4}{'P':>5}{'iters':>7}{'ok':>4}{'steps/s':>9}{'run s':>8}{'total s':>9}"
          f"{'start+stop s':>14}{'discovery s':>13}{'MB/proc':>9}{'CPU s/proc':>11}"
          f"{'steal %':>9}", flush=True)
    cases = [(10, 1, args.iterations), (10, 4, args.iterations), (10, 10, args.iterations),
             (100, 1, args.big_iterations), (100, 4, args.big_iterations)]
    if not args.skip_100_processes:
        cases.append((100, 100, args.big_iterations))
    for n, p, iters in cases:
        r = run(n, p, iters)
        print(f"{n:>4}{p:>5}{iters:>7}{'y' if r['ok'] else 'N':>4}{r['steps_per_s']:>9.1f}"
              f"{r['run_seconds']:>8.1f}{r['wall_total']:>9.1f}"
              f"{r['wall_total'] - r['run_seconds']:>14.1f}{r['discovery'] or 0:>13.1f}"
              f"{r['rss_mb_per_proc']:>9.0f}{r['cpu_s_per_proc']:>11.1f}{r['steal']:>9.0f}",
              flush=True)


def side_by_side(args, label, extra):
    """The same run (N = 100, P = 4) without and with extra options, back to back; CPU per
    step of all processes too, which the machine's steal does not change."""
    tmp = tempfile.mkdtemp()
    plain = run(100, 4, args.big_iterations)
    other = run(100, 4, args.big_iterations, extra=extra(tmp))
    slow = plain['steps_per_s'] / other['steps_per_s'] - 1
    print(f'{label}, N = 100, P = 4: {plain["steps_per_s"]:.1f} steps/s without, '
          f'{other["steps_per_s"]:.1f} with ({100 * slow:+.0f}% slower; steal '
          f'{plain["steal"]:.0f}% / {other["steal"]:.0f}%); CPU of all processes '
          f'{plain["cpu_ms_per_step"]:.1f} / {other["cpu_ms_per_step"]:.1f} ms a step',
          flush=True)


def replay_speed():
    """Replay speed of a 100-robot, 2000-step file (written by the batch engine)."""
    tmp = tempfile.mkdtemp()
    mcap = os.path.join(tmp, 'big.mcap')
    subprocess.run([sys.executable, '-m', 'swarm_polar', 'sim', '--robots', '100', '--mcap',
                    mcap], check=True, capture_output=True)
    t0 = time.monotonic()
    subprocess.run([sys.executable, '-m', 'swarm_polar', 'replay', mcap, '--save',
                    os.path.join(tmp, 'big.rrd')], check=True, capture_output=True)
    print(f'replay of a 100-robot, 2000-step file to .rrd: {time.monotonic() - t0:.1f} s '
          f'(file {os.path.getsize(mcap) / 2**20:.1f} MiB)', flush=True)


def realtime_stats(n, steps=200):
    """Run realtime mode and read the world's period statistics from the recording."""
    tmp = tempfile.mkdtemp()
    path = os.path.join(tmp, 'rt.mcap')
    run(n, min(n, 4), steps, extra=('--set', 'mode=realtime', '--record', path))
    for topic, _, msg in mcap_io.RunReader(path).messages(topics=[mcap_io.EVENTS]):
        event = json.loads(msg.data)
        if event.get('event') == 'finished':
            return event
    return {'period_target': float('nan'), 'period_mean': float('nan'),
            'period_std': float('nan'), 'period_max': float('nan')}


if __name__ == '__main__':
    sys.exit(main())
