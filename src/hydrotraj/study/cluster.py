"""The Dask cluster a sweep runs on: a local one only this process can use, or a given one
reached within a bounded time; Dask's own log lines kept off the terminal.

- :func:`local_client`: worker processes on this machine, bound to the loopback interface
  and speaking TLS with credentials made for this run (``Security.temporary``: a fresh
  certificate authority in memory, given to the workers and the client only), so another
  user of the machine can neither submit work to it nor read its data. The scheduler's HTTP
  server (health and metrics routes; no dashboard) listens on a free loopback port, never
  8787.
- :func:`connect`: a given scheduler (``tcp://host:port``, or ``tls://`` with Dask's TLS
  configuration). Dask's ``connect`` times out the TCP connection but not the handshake
  that follows (``distributed.comm.core.connect`` awaits the peer's first message with no
  deadline), so a peer that accepts and never answers would hang the client, and a peer
  that answers in another protocol (a web server) is read as a frame count of exabytes. The
  address is therefore first tried by a handshake in a thread of its own under a hard
  deadline (a refused connection is tried again within it: the scheduler may be starting);
  only a peer that answers as Dask does becomes the client's.
- :func:`quiet_dask`: Dask's loggers and warnings silenced for the run (unless verbose),
  and restored after it.
"""

from __future__ import annotations

import contextlib
import logging
import threading
import warnings
from collections.abc import Iterator
from contextlib import contextmanager

from hydrotraj.errors import InputError

CONNECT_TIMEOUT_S = 10.0
"""How long a given scheduler has to accept and answer (s)."""
QUIET = logging.CRITICAL + 10
"""A level above every record Dask logs."""
DASK_LOGGERS = ("distributed", "bokeh", "tornado", "asyncio")
SCHEMES = ("tcp", "tls")
"""The protocols a given scheduler may speak."""
LOCAL_WORKER_CONFIG = {
    # Dask starts its workers with MALLOC_TRIM_THRESHOLD_=65536, so that glibc hands freed
    # memory back at once. A case allocates and frees thousands of numpy arrays of 10-100 kB
    # in the worker's task thread (a malloc arena of its own): with that setting each one is
    # pages given back and faulted in again, twice the page faults and 7-10 % more CPU a case
    # than the same batch in a plain process (benchmarks/bench_sweep.py). A sweep's worker
    # holds no data that would need trimming: glibc's defaults, as in a plain process.
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    # The statistical profiler samples the task thread's stack every 10 ms (taking the GIL)
    # for the dashboard, which the local cluster does not have.
    "distributed.worker.profile.enabled": False,
}
"""Dask settings of the local cluster's workers (see :func:`local_client`)."""
SOURCE = "command line"
FIELD = "--scheduler"


@contextmanager
def quiet_dask(verbose: bool = False) -> Iterator[None]:
    """Dask's log lines and warnings off the terminal for the body (unless ``verbose``).

    Scoped: the levels of the loggers and handlers changed here and the warning filters are
    restored after the body, so a Python caller's own logging is as it was.
    """
    if verbose:
        yield
        return
    import distributed  # noqa: F401  (its logging is set up when it is imported)

    with contextlib.ExitStack() as stack:
        for name in DASK_LOGGERS:
            logger = logging.getLogger(name)
            stack.callback(logger.setLevel, logger.level)
            logger.setLevel(QUIET)
            for handler in logger.handlers:
                stack.callback(handler.setLevel, handler.level)
                handler.setLevel(QUIET)
        stack.enter_context(warnings.catch_warnings())
        warnings.filterwarnings("ignore", module=r"distributed(\.|$)")
        warnings.filterwarnings("ignore", module=r"dask(\.|$)")
        yield


@contextmanager
def local_client(workers: int, verbose: bool = False) -> Iterator:
    """A ``distributed.Client`` of a local cluster of ``workers`` processes (one thread
    each), started here and stopped when the body ends."""
    import dask
    from distributed import Client, LocalCluster
    from distributed.security import Security

    security = Security.temporary()
    # The workers take their configuration (and environment) from it when they are
    # spawned, in the constructor.
    with dask.config.set(LOCAL_WORKER_CONFIG):
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            protocol="tls://",
            security=security,
            dashboard_address=None,
            scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
            silence_logs=False if verbose else QUIET,
        )
    with cluster, Client(cluster, security=security, set_as_default=False) as client:
        yield client


def connect(address: str, timeout_s: float = CONNECT_TIMEOUT_S):
    """A ``distributed.Client`` of the scheduler at ``address``, within ``timeout_s`` (plus
    the client's own start, itself bounded by ``timeout_s``).

    Raises:
        InputError: an address of another protocol, a peer that cannot be reached, that does
            not answer within ``timeout_s``, or that answers but not as a Dask scheduler.
    """
    from distributed import Client

    scheme, host, port = _parsed(address)
    security = _security(scheme, address)
    _handshake_within(address, host, port, security, timeout_s)
    try:
        return Client(address, timeout=timeout_s, security=security, set_as_default=False)
    except Exception as err:
        raise InputError(
            SOURCE, FIELD, f"cannot use {address} as a Dask scheduler ({_short(err)})"
        ) from None


def check_address(address: str) -> None:
    """Refuse at once an address :func:`connect` would refuse without trying it (another
    protocol, no port, TLS without Dask's TLS configuration).

    Raises:
        InputError: naming ``--scheduler`` and what was expected.
    """
    scheme, _, _ = _parsed(address)
    _security(scheme, address)


def _parsed(address: str) -> tuple[str, str, int]:
    """(scheme, host, port) of a scheduler's address; ``host:port`` is TCP."""
    from distributed.comm.addressing import parse_address, parse_host_port

    if not isinstance(address, str) or not address.strip() or len(address) > 300:
        raise InputError(SOURCE, FIELD, "expected an address such as tcp://host:8786")
    try:
        scheme, location = parse_address(address, strict=False)
    except (ValueError, TypeError) as err:
        raise InputError(SOURCE, FIELD, f"{address} is not an address ({err})") from None
    if scheme not in SCHEMES:
        raise InputError(
            SOURCE,
            FIELD,
            f"{scheme}:// is not a protocol hydrotraj sweep speaks; give a tcp:// address "
            "(or tls:// with Dask's TLS configuration), e.g. tcp://host:8786",
        )
    try:
        host, port = parse_host_port(location, default_port=8786)
    except (ValueError, TypeError) as err:
        raise InputError(SOURCE, FIELD, f"{address} is not an address ({err})") from None
    if not host or not 0 < int(port) < 65536:
        raise InputError(SOURCE, FIELD, f"{address}: expected host:port, e.g. tcp://host:8786")
    return scheme, host, int(port)


def _security(scheme: str, address: str):
    """Dask's security settings for the address: its TLS configuration for ``tls://``."""
    from distributed.security import Security

    security = Security()  # from Dask's configuration (distributed.comm.tls.*)
    if scheme == "tls" and not (security.tls_ca_file and security.tls_client_cert):
        raise InputError(
            SOURCE,
            FIELD,
            f"{address} speaks TLS, which needs Dask's TLS configuration (distributed.comm."
            "tls.ca-file, tls.client.cert and tls.client.key); set it, or give a tcp:// address",
        )
    return security


def _handshake_within(address: str, host: str, port: int, security, timeout_s: float) -> None:
    """Connect and exchange Dask's handshake with the peer under a hard deadline, in a thread
    with its own event loop (the caller may be running one: a notebook)."""
    outcome: dict = {}

    def attempt() -> None:
        import asyncio

        try:
            asyncio.run(
                asyncio.wait_for(_handshake(address, host, port, security, outcome), timeout_s)
            )
            outcome["ok"] = True
        except BaseException as err:  # reported in the caller's thread
            outcome["error"] = err

    thread = threading.Thread(target=attempt, name="hydrotraj-scheduler-probe", daemon=True)
    thread.start()
    thread.join(timeout_s + 5.0)
    if outcome.get("ok"):
        return
    err = outcome.get("error")
    if err is None or isinstance(err, TimeoutError):
        stage = outcome.get("stage", "connect")
        refused = f" ({outcome['refused']})" if "refused" in outcome else ""
        problem = (
            f"cannot reach {address}: no connection within {timeout_s:g} s{refused}"
            if stage == "connect"
            else f"{address} accepted the connection but did not answer as a Dask scheduler "
            f"within {timeout_s:g} s"
        )
    elif isinstance(err, _UnreachableError):
        problem = f"cannot reach {address} ({err})"
    elif isinstance(err, MemoryError):  # its first bytes read as a frame count of exabytes
        problem = (
            f"{address} answered, but not in Dask's protocol (its first bytes are not Dask's); "
            "is it a web server or another kind of server?"
        )
    else:
        problem = (
            f"{address} answered, but not as a Dask scheduler ({_short(err)}); is it "
            "another kind of server?"
        )
    raise InputError(SOURCE, FIELD, problem)


class _UnreachableError(OSError):
    """No TCP connection to the peer."""


async def _handshake(address: str, host: str, port: int, security, outcome: dict) -> None:
    """A TCP connection first (so that a silence can be told from no connection), then
    Dask's handshake; ``outcome["stage"]`` says which one is under way."""
    import asyncio
    import socket

    from distributed.comm import connect as dask_connect

    while True:  # a scheduler still starting refuses for a moment: tried until the deadline
        try:
            _, writer = await asyncio.open_connection(host, port)
            break
        except socket.gaierror as err:  # no such host: waiting will not make one
            raise _UnreachableError(err.strerror or str(err)) from None
        except OSError as err:
            outcome["refused"] = err.strerror or str(err)
            await asyncio.sleep(0.2)
    writer.close()
    outcome["stage"] = "handshake"
    comm = await dask_connect(address, **security.get_connection_args("client"))
    await comm.close()


def _short(err: BaseException) -> str:
    """An exception in a few words: its type and the first line of its message."""
    text = str(err).strip().splitlines()[0][:200] if str(err).strip() else ""
    return f"{type(err).__name__}: {text}" if text else type(err).__name__
