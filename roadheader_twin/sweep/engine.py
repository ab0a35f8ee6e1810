# distributed annotates only part of its API (Client, LocalCluster, as_completed are untyped calls).
# mypy: disable-error-code="no-untyped-call"
"""The Dask side of a sweep: an embedded LocalCluster or an existing scheduler, bounded submission, retries.

Each run is one task (`task.evaluate_run`), keyed by its run_key. The driver keeps at most `max_in_flight`
tasks submitted (default four per worker thread), so a 10,000-run sweep never holds 10,000 futures and the
driver's memory is its rows. A task never raises for a bad run (it returns a `failed` row); when a worker dies,
the scheduler gives its tasks to other workers, up to `distributed.scheduler.allowed-failures` (3) times, after
which the run is recorded as `failed` (the next sweep tries it again). Workers run one thread each: the numba
kernels hold the GIL, so processes, not threads, give the parallelism.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import threading
from collections.abc import Callable, Iterable, Iterator
from types import FrameType, TracebackType
from typing import Any

from distributed import Client, LocalCluster, as_completed
from distributed.scheduler import KilledWorker

from roadheader_twin.checks import scheduler_problem
from roadheader_twin.errors import TwinError
from roadheader_twin.sweep.design import RunSpec, SweepSettings
from roadheader_twin.sweep.task import CompileKernels, Row, empty_row, evaluate_run

TaskFunction = Callable[[SweepSettings, RunSpec], Row]
IN_FLIGHT_PER_THREAD = 4
CONNECT_TIMEOUT_S = 30.0
WORKER_WAIT_S = 120.0


def quiet_logs() -> None:
    """Run on a worker: from now on log only critical messages of distributed."""
    logging.getLogger("distributed").setLevel(logging.CRITICAL)


class EngineError(TwinError):
    """The Dask cluster cannot be reached or cannot run the twin (one line, exit 2)."""

    exit_code = 2


def default_workers() -> int:
    """The machine's cores (the CPUs this process may use)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


class SweepEngine:
    """A Dask client for sweeps; use as a context manager. `scheduler` is an address such as tcp://host:8786."""

    def __init__(
        self,
        workers: int | None = None,
        scheduler: str | None = None,
        *,
        dashboard: bool = True,
        compile_on_start: bool = True,
    ) -> None:
        if workers is not None and scheduler is not None:
            raise EngineError("--workers and --scheduler exclude each other (the scheduler's workers run it)")
        if workers is not None and workers < 1:
            raise EngineError(f"--workers {workers}: expected at least 1")
        problem = None if scheduler is None else scheduler_problem(scheduler)
        if problem is not None:  # before distributed parses it (a ValueError, and a client that hangs at exit)
            raise EngineError(f"--scheduler: {problem}")
        self.workers = workers
        self.scheduler = scheduler
        self.dashboard = dashboard
        self.compile_on_start = compile_on_start
        self._cluster: LocalCluster | None = None
        self._client: Client | None = None
        self._closer: threading.Thread | None = None  # close_in_background's thread
        self._close_error: BaseException | None = None

    @property
    def client(self) -> Client:
        """The connected client (inside the context)."""
        if self._client is None:
            raise EngineError("the sweep engine is not started")
        return self._client

    def __enter__(self) -> SweepEngine:
        try:
            if self.scheduler is not None:
                self._client = Client(self.scheduler, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
                self._client.wait_for_workers(1, timeout=WORKER_WAIT_S)
            else:
                self._cluster = LocalCluster(
                    n_workers=self.workers or default_workers(),
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    scheduler_port=0,
                    dashboard_address="127.0.0.1:0",  # a free port: never 8787, which others may hold
                    silence_logs=logging.ERROR,
                )
                self._client = Client(self._cluster, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:  # ValueError: an address distributed cannot parse
            self.close()
            where = f"--scheduler {self.scheduler}" if self.scheduler else "local Dask cluster"
            raise EngineError(f"{where}: cannot start or connect ({' '.join(str(exc).split())})") from None
        if self.compile_on_start:
            self._client.register_plugin(CompileKernels(ignore_interrupt=self._cluster is not None))
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def close_in_background(self) -> None:
        """Start close() in a thread: the driver writes the results while the workers shut down (a serial part
        of the sweep, ~1 s quiet); close() then waits for it and raises what it raised."""
        if self._closer is None and (self._client is not None or self._cluster is not None):
            self._closer = threading.Thread(target=self._close_capturing, name="sweep-engine-close", daemon=True)
            self._closer.start()

    def _close_capturing(self) -> None:
        try:
            self._close_now()
        except BaseException as error:  # raised again by close() in the driver's thread
            self._close_error = error

    def close(self) -> None:
        """Disconnect; stop the embedded cluster (an external one keeps running); after close_in_background,
        wait for it."""
        if self._closer is not None:
            self._closer.join()
            self._closer = None
            error, self._close_error = self._close_error, None
            if error is not None:
                raise error
        self._close_now()

    def _close_now(self) -> None:
        """Disconnect; stop the embedded cluster (an external one keeps running).

        The embedded cluster's logs are silenced first: its workers otherwise report the scheduler going away
        before them (a heartbeat race of distributed's shutdown) as errors on the user's terminal."""
        driver_log = logging.getLogger("distributed")
        level = driver_log.level
        try:
            if self._client is not None and self._cluster is not None:
                with contextlib.suppress(Exception):
                    self._client.run(quiet_logs)
                driver_log.setLevel(logging.CRITICAL)
            if self._client is not None:
                self._client.close()
                self._client = None
            if self._cluster is not None:
                self._cluster.close()
                self._cluster = None
        finally:
            driver_log.setLevel(level)

    @property
    def dashboard_link(self) -> str | None:
        """The Dask dashboard's address, if it serves one."""
        if self._client is None or not self.dashboard:
            return None
        try:
            link: str = self._client.dashboard_link
        except (KeyError, AttributeError):
            return None
        return link

    def threads(self) -> int:
        """Worker threads in the cluster now."""
        return max(1, sum(self.client.nthreads().values()))

    def address(self) -> str:
        """The scheduler's address."""
        info: dict[str, Any] = self.client.scheduler_info()
        return str(info.get("address", self.scheduler or ""))

    def map_rows(
        self,
        settings: SweepSettings,
        specs: Iterable[RunSpec],
        on_row: Callable[[Row], None],
        *,
        function: TaskFunction = evaluate_run,
        max_in_flight: int | None = None,
    ) -> None:
        """Run every spec and call on_row(row) in completion order, keeping at most max_in_flight submitted.

        Ctrl-C raises KeyboardInterrupt at the next finished run, between rows (a second one at once): an
        interrupt inside distributed's own calls can leave its event loop with half-cancelled callbacks."""
        with _InterruptBetweenRows() as interrupt:
            self._map_rows(settings, specs, on_row, function, max_in_flight, interrupt)

    def _map_rows(
        self,
        settings: SweepSettings,
        specs: Iterable[RunSpec],
        on_row: Callable[[Row], None],
        function: TaskFunction,
        max_in_flight: int | None,
        interrupt: _InterruptBetweenRows,
    ) -> None:
        client = self.client
        limit = max_in_flight or IN_FLIGHT_PER_THREAD * self.threads()
        pending: Iterator[RunSpec] = iter(specs)
        by_key: dict[Any, list[RunSpec]] = {}  # a task key -> the specs it answers (equal run keys run once)
        completed = as_completed(loop=client.loop)

        def submit_next() -> None:
            for spec in pending:
                key = f"roadheader-run-{spec.run_key}"
                if key in by_key:  # the same run (settings, parameters, seed) in flight: share its row
                    by_key[key].append(spec)
                    continue
                future = client.submit(function, settings, spec, key=key, pure=False)
                by_key[future.key] = [spec]
                completed.add(future)
                return

        for _ in range(limit):
            submit_next()
        for future in completed:
            spec, *same = by_key.pop(future.key)
            try:
                row: Row = future.result()
            except KilledWorker as error:
                row = empty_row(spec, "failed", f"lost its worker too often ({' '.join(str(error).split())})"[:300])
            except Exception as error:
                raise EngineError(
                    f"run {spec.run_id} (seed {spec.seed}): the cluster could not run it: "
                    f"{type(error).__name__}: {' '.join(str(error).split())} "
                    "(every worker host needs roadheader_twin installed, see docs/sweeps.md)"
                ) from None
            finally:
                future.release()
            on_row(row)
            for twin_spec in same:
                on_row({**row, "run_id": twin_spec.run_id, "point": twin_spec.point})
            interrupt.check()
            submit_next()


class _InterruptBetweenRows:
    """While active (main thread only), the first SIGINT only sets a flag that `check()` turns into
    KeyboardInterrupt; a second SIGINT raises at once."""

    def __init__(self) -> None:
        self.requested = False
        self._previous: Any = None
        self._active = threading.current_thread() is threading.main_thread()

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def check(self) -> None:
        """Raise KeyboardInterrupt if Ctrl-C was pressed."""
        if self.requested:
            raise KeyboardInterrupt

    def __enter__(self) -> _InterruptBetweenRows:
        if self._active:
            self._previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if self._active:
            signal.signal(signal.SIGINT, self._previous)
