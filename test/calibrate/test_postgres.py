# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The cluster route of `swarm-polar calibrate` (README): commands on several machines share one
study in a PostgreSQL database, here a real server the test starts (helpers.Postgres), with
the driver and URL the README gives (psycopg, postgresql://).
"""

import csv
import subprocess
import sys

from helpers import Postgres
from test_calibrate import _known_spec, _target_file


def _calibrate(storage, spec_file, out, trials):
    return subprocess.Popen([sys.executable, '-m', 'swarm_polar', 'calibrate', '--target',
                             str(spec_file), '--trials', str(trials), '--batch', '3',
                             '--storage', storage, '--out', str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_two_commands_started_together_on_a_new_database_share_one_study(tmp_path):
    # Started together on an empty database, both create optuna's schema at once: without
    # the study's advisory lock one failed with a unique violation in pg_type.
    spec_file = _target_file(tmp_path / 'targets.yaml', _known_spec(seeds=2))
    with Postgres() as db:
        both = [_calibrate(db.url, spec_file, tmp_path / f'out{k}', 6) for k in range(2)]
        for proc in both:
            _, err = proc.communicate(timeout=300)
            assert proc.returncode == 0, err
        third = _calibrate(db.url, spec_file, tmp_path / 'out2', 4)   # resumes the study
        out, err = third.communicate(timeout=300)
        assert third.returncode == 0, err
    with open(tmp_path / 'out2' / 'trials.csv') as stream:
        rows = list(csv.DictReader(stream))
    assert sorted(int(r['trial']) for r in rows) == list(range(16))   # each numbered once
    assert len({(r['k1'], r['sensing_radius']) for r in rows}) == 16
    assert 'best of 16 trials' in out


def test_a_server_that_went_away_is_one_line(tmp_path):
    spec_file = _target_file(tmp_path / 'targets.yaml', _known_spec(seeds=2))
    with Postgres() as db:
        url = db.url
    proc = _calibrate(url, spec_file, tmp_path / 'out', 2)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 2 and err.count('\n') == 1, err
    assert f'--storage {url}: cannot open the study' in err
