"""The cluster a sweep runs on: a given scheduler that is silent, speaks HTTP or another
protocol is one line within a bounded time; the local cluster is bound to the loopback
interface and speaks TLS with this run's credentials only; Dask's own lines stay off the
terminal unless --verbose, and the logging a Python caller had is restored."""

from __future__ import annotations

import contextlib
import logging
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from hydrotraj.errors import InputError
from hydrotraj.files.examples import write_example
from hydrotraj.study.cluster import check_address, local_client
from hydrotraj.study.spec import load_study
from hydrotraj.study.store import Store
from hydrotraj.study.sweep import run_sweep

HYDROTRAJ = [sys.executable, "-m", "hydrotraj"]
STUDY = """
machine: machine.yaml
task: task.yaml
axes:
  - path: task.load.mass
    values: [400 kg, 800 kg]
  - path: task.duration
    values: [6 s, 10 s]
batch: 1
"""


@pytest.fixture()
def folder(tmp_path: Path) -> Path:
    write_example(tmp_path, False)
    (tmp_path / "study.yaml").write_text(STUDY)
    return tmp_path


@contextlib.contextmanager
def _peer(answer: bytes | None) -> Iterator[int]:
    """A TCP server on a free loopback port that accepts every connection and then sends
    ``answer`` once whatever it is sent (None: never anything)."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(16)
    held: list[socket.socket] = []

    def serve() -> None:
        with contextlib.suppress(OSError):
            while True:
                conn, _ = server.accept()
                held.append(conn)
                if answer is not None:
                    conn.settimeout(5)
                    with contextlib.suppress(OSError):
                        conn.recv(65536)
                        conn.sendall(answer)

    threading.Thread(target=serve, daemon=True).start()
    try:
        yield server.getsockname()[1]
    finally:
        server.close()
        for conn in held:
            conn.close()


def _sweep(
    folder: Path, *options: str, out: str = "out", timeout: float = 300
) -> subprocess.CompletedProcess:
    return subprocess.run(
        [*HYDROTRAJ, "sweep", str(folder / "study.yaml"), "--out", str(folder / out), *options],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def _error_line(result: subprocess.CompletedProcess) -> str:
    """The one line of the error (the progress bar aside)."""
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.startswith("error:")]
    assert len(lines) == 1, result.stderr
    return lines[0]


def test_a_peer_that_accepts_and_never_answers_fails_within_the_timeout(folder: Path) -> None:
    """Dask's own connect timeout covers the TCP connection, not the handshake after it:
    this hung for minutes."""
    with _peer(None) as port:
        start = time.monotonic()
        result = _sweep(folder, "--scheduler", f"tcp://127.0.0.1:{port}", timeout=120)
        elapsed = time.monotonic() - start
    assert elapsed < 30  # a hang guard, not a performance figure: the timeout is 10 s
    assert _error_line(result) == (
        f"error: command line: --scheduler: tcp://127.0.0.1:{port} accepted the connection "
        "but did not answer as a Dask scheduler within 10 s"
    )
    assert not (folder / "out").exists()


def test_a_web_server_is_one_line_not_an_exabyte_allocation(folder: Path) -> None:
    http = b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\nConnection: close\r\n\r\n"
    with _peer(http) as port:
        result = _sweep(folder, "--scheduler", f"tcp://127.0.0.1:{port}", timeout=120)
    line = _error_line(result)
    assert f"tcp://127.0.0.1:{port} answered, but not in Dask's protocol" in line
    assert "EiB" not in result.stderr


@pytest.mark.parametrize(
    ("address", "problem"),
    [
        ("ucx://127.0.0.1:8786", "ucx:// is not a protocol hydrotraj sweep speaks"),
        ("inproc://127.0.0.1/1/2", "inproc:// is not a protocol hydrotraj sweep speaks"),
        ("ws://127.0.0.1:8786", "ws:// is not a protocol hydrotraj sweep speaks"),
        ("gopher://x:1", "gopher:// is not a protocol hydrotraj sweep speaks"),
        ("tls://127.0.0.1:8786", "speaks TLS, which needs Dask's TLS configuration"),
        ("tcp://127.0.0.1:99999", "expected host:port"),
        ("tcp://[::1", "is not an address"),
        ("", "expected an address"),
    ],
)
def test_an_address_of_another_protocol_is_refused_before_anything(
    address: str, problem: str
) -> None:
    with pytest.raises(InputError) as err:
        check_address(address)
    assert err.value.field == "--scheduler" and problem in err.value.problem


@pytest.mark.parametrize("address", ["ucx://127.0.0.1:8786", "tls://127.0.0.1:8786"])
def test_ucx_and_tls_are_one_line_on_the_command_line(folder: Path, address: str) -> None:
    """Both gave TypeError tracebacks."""
    assert "--scheduler" in _error_line(_sweep(folder, "--scheduler", address))


def test_nothing_listening_is_one_line(folder: Path) -> None:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]  # free once closed: nothing listens there
    line = _error_line(_sweep(folder, "--scheduler", f"tcp://127.0.0.1:{port}"))
    # Refused connections are tried again until the timeout (a scheduler may be starting).
    assert f"cannot reach tcp://127.0.0.1:{port}: no connection within 10 s (" in line


def test_a_scheduler_that_starts_after_the_sweep_is_waited_for(folder: Path) -> None:
    """A script may start the scheduler and the sweep together: a refused connection is
    tried again within the 10 s (this made the lost-scheduler test fail under load)."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    dask = str(Path(sys.executable).parent / "dask")
    address = f"tcp://127.0.0.1:{port}"
    sweep = subprocess.Popen(
        [*HYDROTRAJ, "sweep", str(folder / "study.yaml"), "--out", str(folder / "out"),
         "--scheduler", address],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    scheduler = [dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"]
    worker = [dask, "worker", address, "--nthreads", "1", "--no-nanny"]
    started = []
    try:
        time.sleep(2)  # the sweep is trying, and refused, meanwhile
        started += [subprocess.Popen(scheduler, **quiet), subprocess.Popen(worker, **quiet)]
        _, err = sweep.communicate(timeout=300)
    finally:
        for process in started:
            process.kill()
            process.wait()
    assert sweep.returncode == 0, err


def test_the_local_cluster_admits_only_this_runs_credentials() -> None:
    """Bound to 127.0.0.1, TLS only: a client without this run's certificates (plain TCP,
    or TLS with other temporary credentials, as another local user would have) is turned
    away; the run's own client works."""
    from distributed import Client
    from distributed.security import Security

    with local_client(1) as client:
        address = client.scheduler.address
        assert address.startswith("tls://127.0.0.1:")
        workers = list(client.scheduler_info()["workers"])
        assert len(workers) == 1 and all(w.startswith("tls://127.0.0.1:") for w in workers)
        assert client.submit(sum, [1, 2]).result() == 3
        port = address.rsplit(":", 1)[1]
        for intruder in (
            {"address": f"tcp://127.0.0.1:{port}"},
            {"address": address, "security": Security.temporary()},
        ):
            start = time.monotonic()
            with pytest.raises((OSError, TimeoutError)):
                Client(**intruder, timeout=3, set_as_default=False)
            assert time.monotonic() - start < 30  # a hang guard


def test_dask_lines_stay_off_the_terminal_unless_verbose(folder: Path) -> None:
    """Dask printed "Port 8787 is already in use" when it was, and heartbeat tracebacks."""
    with contextlib.ExitStack() as stack:
        try:  # the dashboard's default port taken, as on a machine running another cluster
            busy = stack.enter_context(socket.socket())
            busy.bind(("127.0.0.1", 8787))
            busy.listen(1)
        except OSError:
            pass  # taken already
        quiet = _sweep(folder, "--workers", "1")
        assert quiet.returncode == 0, quiet.stderr
        others = [line for line in quiet.stderr.splitlines() if not line.startswith("cases")]
        assert others == []
        loud = _sweep(folder, "--workers", "1", "--verbose", out="loud")
    assert loud.returncode == 0 and "distributed." in loud.stderr


def test_a_python_caller_keeps_its_logging(folder: Path) -> None:
    dask_logger = logging.getLogger("distributed")
    before = (
        dask_logger.level,
        [h.level for h in dask_logger.handlers],
        logging.getLogger().level,
    )
    study = load_study(folder / "study.yaml")
    run_sweep(study, Store(folder / "api", study), workers=1)
    after = (
        dask_logger.level,
        [h.level for h in dask_logger.handlers],
        logging.getLogger().level,
    )
    assert after == before
