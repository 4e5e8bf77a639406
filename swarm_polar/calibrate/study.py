# Copyright 2026 swarm_polar contributors
# SPDX-License-Identifier: Apache-2.0
"""
The optuna study of a calibration: storage, sampler, the ask-and-tell loop and its workers.

A study lives in optuna storage, so any number of processes, on one machine or many, add
trials to it:

- default: optuna's journal file (`DIR/study.journal`), safe for several local processes;
- `--storage sqlite:///FILE.db`, or any database URL optuna takes (PostgreSQL or MySQL on a
  cluster: the same command on every machine adds its trials to the shared study;
  `postgresql://` is psycopg 3 under SQLAlchemy 2, tested against a real server).

A worker asks the sampler for a generation of trials (TPE, multi-objective when the spec has
several objectives, with the constant liar so that pending trials are not proposed again),
evaluates them as one batch (evaluate.py) and tells the results. `--workers W` starts W such
processes on the same storage, each with its own sampler seed (seed + w, plus the trials the
study holds when the worker joins, plus OPENED for every earlier open). Ctrl-C: trials in
flight are marked failed; every trial told before stays in the storage.
"""

import contextlib
import math
import multiprocessing
import signal
import threading
from collections.abc import Callable

import optuna
from optuna.trial import TrialState

from swarm_polar.calibrate import evaluate
from swarm_polar.calibrate.targets import Dimension, Spec
from swarm_polar.core.errors import InputError

optuna.logging.set_verbosity(optuna.logging.WARNING)


def storage_for(where: 'str | optuna.storages.BaseStorage') -> 'str | optuna.storages.BaseStorage':
    """A database URL or a storage object as it is, or a journal file at a path."""
    if not isinstance(where, str) or '://' in where:
        return where
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend
    return JournalStorage(JournalFileBackend(where))


SCHEMA_LOCK = 0x5357524D   # the PostgreSQL advisory lock key held while a study is opened
OPENED = 100_003           # sampler seeds between two opens of one study (open_study)


@contextlib.contextmanager
def _creating(where):
    """
    For a PostgreSQL URL, hold an advisory lock while optuna creates its schema and the study:
    two `calibrate` commands started together on a new database both created the schema, and
    one failed (a unique violation in pg_type). Nothing to hold for other storages.
    """
    if not isinstance(where, str) or not where.startswith('postgresql'):
        yield
        return
    import sqlalchemy
    engine = sqlalchemy.create_engine(where)
    try:
        with engine.connect() as connection:
            connection.execute(sqlalchemy.text('SELECT pg_advisory_lock(:key)'),
                               {'key': SCHEMA_LOCK})
            try:
                yield
            finally:
                connection.execute(sqlalchemy.text('SELECT pg_advisory_unlock(:key)'),
                                   {'key': SCHEMA_LOCK})
    finally:
        engine.dispose()


def open_study(spec: Spec, where: str, name: str, seed: int) -> optuna.Study:
    """
    Create the study, or load it to add trials (it must have the same objectives).

    The sampler's seed is `seed`, plus the number of trials the study already has, plus
    OPENED times the number of earlier opens: a new study is reproducible, a command run
    again on it does not propose its first trials again, and neither do two commands started
    together on one database (counted under its lock).
    """
    objectives = spec.objectives()
    try:
        with _creating(where):
            storage = storage_for(where)
            study = optuna.create_study(storage=storage, study_name=name, load_if_exists=True,
                                        directions=['minimize'] * len(objectives))
            opened = study.user_attrs.get('opened', 0)
            study.set_user_attr('opened', opened + 1)
        sampler = optuna.samplers.TPESampler(
            seed=seed + len(study.get_trials(deepcopy=False)) + OPENED * opened,
            n_startup_trials=16, multivariate=True, constant_liar=True)
        study = optuna.load_study(storage=storage, study_name=name, sampler=sampler)
    except (ImportError, ValueError, RuntimeError, OSError) as err:
        raise InputError(f'--storage {where}: cannot open the study ({_first_line(err)})') \
            from err
    except Exception as err:      # sqlalchemy's errors (unreachable server, bad credentials)
        if type(err).__module__.startswith('sqlalchemy'):
            raise InputError(f'--storage {where}: cannot open the study '
                             f'({_first_line(err)})') from err
        raise
    _check_objectives(study, spec, where, name)
    return study


def _check_objectives(study, spec, where, name):
    """A new study records its objectives; an old one must have the same."""
    objectives = spec.objectives()
    known = study.user_attrs.get('objectives')
    if known is None:
        study.set_user_attr('objectives', objectives)
        study.set_user_attr('targets', [t.name for t in spec.targets])
        study.set_user_attr('spec', spec.name)
    elif known != objectives:
        raise InputError(f'study {name!r} in {where} has the objectives {known}, not '
                         f'{objectives}: choose another --study name')


def _first_line(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return f'{type(err).__name__}: {text[0]}' if text else type(err).__name__


def suggest(trial: optuna.Trial, dim: Dimension) -> float:
    """A value of one searched parameter; an unbounded range may also give inf."""
    if math.isinf(dim.high) and trial.suggest_categorical(f'{dim.name}_is_inf', [False, True]):
        return math.inf
    return trial.suggest_float(dim.name, dim.low, dim.finite_high, log=dim.log)


@contextlib.contextmanager
def _uninterrupted():
    """Hold Ctrl-C back while optuna writes its storage, and raise it afterwards: inside the
    journal file's lock release it left a FileNotFoundError (a traceback) instead."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught = []
    previous = signal.signal(signal.SIGINT, lambda *_: caught.append(True))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def run_generation(study: optuna.Study, spec: Spec, size: int,
                   label: Callable | None = None) -> int:
    """Ask `size` trials, evaluate them as one batch, tell them; returns how many were told."""
    with _uninterrupted():
        asked = [study.ask() for _ in range(size)]
    try:
        with _uninterrupted():
            trials = [{d.name: suggest(t, d) for d in spec.space} for t in asked]
        measured = evaluate.evaluate(spec, trials, progress=label)
    except BaseException:
        with _uninterrupted():
            for t in asked:
                study.tell(t, state=TrialState.FAIL)
        raise
    with _uninterrupted():
        return _tell(study, spec, asked, trials, measured)


def _tell(study, spec, asked, trials, measured):
    """Tell the evaluated trials, with what was measured; how many."""
    for t, params, m in zip(asked, trials, measured, strict=True):
        loss = evaluate.losses(spec, m)
        t.set_user_attr('parameters', {k: _plain(v) for k, v in params.items()})
        t.set_user_attr('measured', {k: _plain(v) for k, v in m.items()})
        t.set_user_attr('loss', loss)
        study.tell(t, evaluate.objective_values(spec, loss))
    return len(asked)


def _plain(value: float) -> float | str:
    """Numbers as JSON keeps them in optuna's storage (inf as the string 'inf')."""
    return 'inf' if math.isinf(value) else ('nan' if math.isnan(value) else float(value))


def work(spec: Spec, where: str, name: str, trials: int, batch: int, seed: int,
         tick: Callable | None = None) -> int:
    """One worker: add `trials` trials to the study, `batch` at a time."""
    study = open_study(spec, where, name, seed)
    done = 0
    while done < trials:
        done += run_generation(study, spec, min(batch, trials - done))
        if tick is not None:
            tick(study)
    return done


def _child(spec, where, name, trials, batch, seed):
    try:
        work(spec, where, name, trials, batch, seed)
    except KeyboardInterrupt:
        pass


def run_workers(spec: Spec, where: str, name: str, trials: int, batch: int, seed: int,
                workers: int, tick: Callable | None = None) -> None:
    """
    Add `trials` trials to the study with `workers` processes on the same storage: this
    process is one of them (and reports progress), each worker with the sampler seed seed + w.
    """
    open_study(spec, where, name, seed)        # create it once, before the workers race
    shares = [trials // workers + (w < trials % workers) for w in range(workers)]
    context = multiprocessing.get_context('spawn')
    children = [context.Process(target=_child, args=(spec, where, name, shares[w], batch,
                                                     seed + w))
                for w in range(1, workers) if shares[w]]
    for child in children:
        child.start()
    try:
        work(spec, where, name, shares[0], batch, seed, tick)
    finally:
        for child in children:
            child.join()
