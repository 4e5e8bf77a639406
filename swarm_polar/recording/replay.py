# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
Replay a recorded run (either engine) in Rerun 0.41, on a `sim_time` timeline.

Entities:
  world/robots      Points2D per step, coloured by role (flock leader/followers) or cluster,
                    failed robots grey
  world/headings    Arrows2D per step (0.8 m long)
  world/trails      LineStrips2D, each robot's whole path (static)
  world/zone        the rendezvous zone (static); world/path: the flock's desired path (static)
  world/chain       LineStrips2D per step along the flock's rank order
  metrics/<name>    Scalars per step (everything in /swarm/metrics)
  parameters        TextDocument of the run's parameters
with a blueprint: the map left, metric plots and parameters right.
"""

import json
import math

import numpy as np

from swarm_polar.core import metrics
from swarm_polar.core.errors import InputError
from swarm_polar.core.params import SwarmParams
from swarm_polar.recording import mcap_io
from swarm_polar.sim import scenarios

TIMELINE = 'sim_time'
ROLE_COLOURS = np.array([[230, 60, 50], [60, 120, 230]], dtype=np.uint8)   # leader, follower
FAILED = np.array([150, 150, 150], dtype=np.uint8)
PALETTE = np.array([[31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40],
                    [148, 103, 189], [140, 86, 75], [227, 119, 194], [188, 189, 34],
                    [23, 190, 207]], dtype=np.uint8)


def _table(msg):
    dims = msg.layout.dim
    return np.asarray(msg.data, dtype=float).reshape(dims[0].size, dims[1].size)


def load(path, progress=None):
    """
    Read a run: dict with params, times (T,), poses (T, N, 3), metric names and values,
    failure steps, and whether the file was truncated.
    """
    reader = mcap_io.RunReader(path)
    meta = reader.metadata()
    times, poses, metric_rows, columns, failed = [], [], [], None, {}
    for k, (topic, log_ns, msg) in enumerate(reader.messages(
            topics=[mcap_io.POSES, mcap_io.METRICS, mcap_io.EVENTS])):
        if topic == mcap_io.POSES:
            times.append(log_ns * 1e-9)
            poses.append(_table(msg))
        elif topic == mcap_io.METRICS:
            columns = msg.layout.dim[1].label.split(',')
            metric_rows.append(_table(msg)[0])
        else:
            event = json.loads(msg.data)
            if event.get('event') == 'failed':
                failed[event['index']] = event['step']
        if progress is not None and k % 500 == 0:
            progress(k)
    if not poses:
        raise InputError(f'{path}: no /swarm/poses messages: not a swarm_polar run')
    params = SwarmParams.from_mapping(meta['parameters']) if 'parameters' in meta else None
    return {'params': params, 'meta': meta, 'times': np.array(times), 'poses': np.array(poses),
            'columns': columns or [], 'metrics': np.array(metric_rows), 'failed': failed,
            'truncated': reader.truncated, 'error': reader.error}


def _colours(run):
    """(T, N, 3) colours: role for flocking, cluster otherwise; grey once failed."""
    params, poses = run['params'], run['poses']
    t, n = poses.shape[:2]
    out = np.empty((t, n, 3), dtype=np.uint8)
    if params is not None and params.behaviour == 'flocking':
        start = scenarios.landmarks(params, params.seed)[0]
        ranks = metrics.ranks_by_distance(poses[0, :, :2], start)
        out[:] = np.where((ranks == 1)[:, None], ROLE_COLOURS[0], ROLE_COLOURS[1])
    else:
        t_close = params.t_close if params is not None else 1.0
        for k in range(t):
            labels = metrics.cluster_labels(poses[k, :, :2], t_close)
            sizes = np.bincount(labels)
            order = np.argsort(-sizes, kind='stable')
            rank = np.empty_like(order)
            rank[order] = np.arange(len(order))
            out[k] = PALETTE[rank[labels] % len(PALETTE)]
    steps = np.round(run['times'] / (params.t_s if params else 0.22)).astype(int)
    for i, step in run['failed'].items():
        out[steps >= step, i] = FAILED
    return out


def _circle(centre, radius, n=128):
    a = np.linspace(0.0, 2.0 * math.pi, n)
    return np.column_stack([centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a)])


def blueprint():
    """Map on the left; metrics and parameters on the right."""
    import rerun.blueprint as rrb
    return rrb.Blueprint(rrb.Horizontal(
        rrb.Spatial2DView(origin='/world', name='swarm'),
        rrb.Vertical(rrb.TimeSeriesView(origin='/metrics', name='metrics'),
                     rrb.TextDocumentView(origin='/parameters', name='parameters'),
                     row_shares=[3, 1]),
        column_shares=[3, 2]))


def send(run, rec):
    """Log a loaded run into a Rerun RecordingStream."""
    import rerun as rr
    params, poses, times = run['params'], run['poses'], run['times']
    t, n = poses.shape[:2]
    index = [rr.TimeColumn(TIMELINE, duration=times)]
    xy = poses[..., :2].reshape(-1, 2)
    heading = poses[..., 2].reshape(-1)
    colours = _colours(run).reshape(-1, 3)
    rec.send_columns('world/robots', indexes=index, columns=rr.Points2D.columns(
        positions=xy, colors=colours, radii=np.full(len(xy), 0.3)).partition([n] * t))
    vectors = 0.8 * np.column_stack([np.cos(heading), np.sin(heading)])
    rec.send_columns('world/headings', indexes=index, columns=rr.Arrows2D.columns(
        origins=xy, vectors=vectors, colors=colours).partition([n] * t))
    rec.log('world/trails', rr.LineStrips2D([poses[:, i, :2] for i in range(n)],
                                            radii=0.05, colors=[120, 120, 120]), static=True)
    if params is not None:
        lms = scenarios.landmarks(params, params.seed)
        if params.behaviour == 'rendezvous':
            rec.log('world/zone', rr.LineStrips2D([_circle(lms[0], params.zone_radius)],
                                                  colors=[230, 60, 50]), static=True)
            rec.log('world/rendezvous_point', rr.Points2D([lms[0]], radii=0.5,
                                                          colors=[230, 60, 50]), static=True)
        elif params.behaviour == 'flocking':
            period = 2 * math.pi / params.trajectory_omega
            path = scenarios.desired_point(params, np.linspace(0, period, 400))
            rec.log('world/path', rr.LineStrips2D([path], colors=[230, 60, 50], radii=0.08),
                    static=True)
            ranks = metrics.ranks_by_distance(poses[0, :, :2], lms[0])
            order = metrics.chain_order(ranks)
            for k in range(t):
                rec.set_time(TIMELINE, duration=times[k])
                rec.log('world/chain', rr.LineStrips2D([poses[k, order, :2]],
                                                       colors=[60, 120, 230], radii=0.04))
        rows = ['| parameter | value |', '|---|---|']
        rows += [f'| {k} | {v} |' for k, v in params.as_dict().items()]
        engine = run['meta'].get('engine', '?')
        rec.log('parameters', rr.TextDocument(f'**{params.behaviour}**, {engine} engine\n\n'
                                              + '\n'.join(rows), media_type='text/markdown'),
                static=True)
    if len(run['metrics']):
        m_times = run['metrics'][:, 0]
        for j, name in enumerate(run['columns']):
            if name == 'time':
                continue
            rec.send_columns(f'metrics/{name}', indexes=[rr.TimeColumn(TIMELINE,
                                                                       duration=m_times)],
                             columns=rr.Scalars.columns(scalars=run['metrics'][:, j]))


WEB_PORT = 9090


def replay(path, save=None, spawn=False, serve_web=False, progress=None):
    """
    Load a run and send it to Rerun: an .rrd file, a spawned viewer, or the web viewer.

    With serve_web the viewer is served on http://localhost:9090 (no browser is opened) and the
    data on a gRPC port; the caller keeps the process alive.
    """
    import rerun as rr
    run = load(path, progress)
    rec = rr.RecordingStream('swarm_polar')
    run['web_url'] = None
    if save:
        rec.save(save, default_blueprint=blueprint())
    elif spawn:
        rec.spawn(default_blueprint=blueprint())
    elif serve_web:
        uri = rec.serve_grpc(default_blueprint=blueprint())
        rr.serve_web_viewer(web_port=WEB_PORT, open_browser=False, connect_to=uri)
        run['web_url'] = f'http://localhost:{WEB_PORT}/?url={uri}'
        run['grpc_url'] = uri
    send(run, rec)
    rec.flush()
    if save:
        rec.disconnect()
    return run


def inspect(path):
    """Summary of a recording: topics and counts, duration, parameters, final metrics."""
    reader = mcap_io.RunReader(path)
    counts, first, last, final_metrics, columns = {}, None, None, None, None
    for topic, ns, msg in reader.messages():
        counts[topic] = counts.get(topic, 0) + 1
        first = ns if first is None else min(first, ns)
        last = ns if last is None else max(last, ns)
        if topic == mcap_io.METRICS:
            columns = msg.layout.dim[1].label.split(',')
            final_metrics = _table(msg)[0]
    return {'path': path, 'topics': counts, 'duration': (last - first) * 1e-9 if counts else 0,
            'metadata': reader.metadata(), 'truncated': reader.truncated,
            'error': reader.error,
            'final_metrics': dict(zip(columns, final_metrics.tolist())) if columns else {}}
