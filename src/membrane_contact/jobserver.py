"""A pre-imported forking job server for one local Snakemake run.

A job in a fresh interpreter pays for its imports (numpy, scipy, numba and its CPU target,
xarray with pandas, matplotlib), often more than for its work. The server imports those once and
forks a child per job, which becomes the process of the job's launcher (workflow/scripts/
launch.py: its descriptors 0/1/2, working directory, umask, environment, arguments) and runs the
adapter by the launcher's code, as ``python ADAPTER ARGS`` does; the exit status goes back.

- No stale code: the server never imports this package (it runs as a script, its directory
  dropped from ``sys.path``; third-party modules are imported by name, so that
  :mod:`membrane_contact.jit` does not count this file as a kernel module): every job imports
  ``membrane_contact`` from the files as they are, after ``importlib.invalidate_caches``.
- A job the server was not started for runs in the launcher (reply ``fallback``): another
  interpreter, another value of a variable read at import (:data:`KEYED`), several threads.
- Fork safety: the server has the thread counts of a one-thread Snakemake shell job
  (:data:`THREAD_VARS` = 1, as Snakemake sets them): OpenBLAS starts no threads, so the jobs
  compute as such a job does and the server stays single-threaded (numba starts threads only
  for ``parallel`` kernels); checked on /proc/self/task before every fork.
- Lifetime: :func:`start` hands the server a listening socket; it exits on SIGTERM (:func:`stop`)
  or within :data:`POLL` s of its parent's end, killing its jobs; a job whose launcher is gone
  (Snakemake killed it) is killed (SIGTERM to its process group).
"""
import os
import sys

if __name__ == "__main__":  # the package directory would shadow the standard library (types.py)
    _HERE = os.path.dirname(os.path.realpath(__file__))
    sys.path[:] = [p for p in sys.path if os.path.realpath(p or ".") != _HERE]

import contextlib  # noqa: E402
import gc  # noqa: E402
import json  # noqa: E402
import selectors  # noqa: E402
import signal  # noqa: E402
import socket  # noqa: E402
import subprocess  # noqa: E402
import tempfile  # noqa: E402
from typing import NamedTuple  # noqa: E402

ENV_VAR = "MC_JOBSERVER"  # the socket's path in a job's environment ("0": no server)
THREAD_VARS = ("OMP_NUM_THREADS", "GOTO_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
               "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")  # what Snakemake's shell sets
KEYED = ("PYTHON", "NUMBA_", "OMP_", "OPENBLAS_", "MKL_", "GOTO_", "VECLIB_", "NUMEXPR_", "MPL",
         "MATPLOTLIB", "LC_", "LANG", "HOME", "XDG_", "LD_", "TZ")  # prefixes of variable names
POLL = 1.0  # seconds between checks of the parent process
# What the jobs import, in the order of need: what every solve job needs (jobs start once it is
# in), then plotting and the rest of scipy, one step at a time between jobs (a job forked before
# a step imports that library itself, as a fresh interpreter does).
FIRST = ("numpy", "numba", "numba target", "scipy.linalg.lapack", "pandas", "xarray", "netCDF4",
         "xarray engines", "yaml")
LATER = ("matplotlib Agg", "matplotlib.pyplot", "matplotlib.backends.backend_pdf",
         "matplotlib mathtext", "scipy.interpolate", "scipy.optimize", "scipy.integrate",
         "scipy.special")


class Server(NamedTuple):
    process: subprocess.Popen
    address: str  # the socket, in its own directory


class Job(NamedTuple):
    request: dict  # launcher, adapter, args, cwd, env, umask, prefix, version
    fds: list  # the launcher's 0, 1, 2


def start(threads: int = 1) -> Server:
    """A server for jobs of ``threads`` threads, child of this process (the Snakemake run)."""
    address = os.path.join(tempfile.mkdtemp(prefix="mc-jobserver-"), "socket")
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as listener:
        listener.bind(address)
        listener.listen(64)
        env = {**os.environ, **{v: str(threads) for v in THREAD_VARS}, ENV_VAR: "0"}
        process = subprocess.Popen(
            [sys.executable, os.path.abspath(__file__), str(listener.fileno()), str(os.getpid())],
            pass_fds=[listener.fileno()], env=env, stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL, start_new_session=True)  # no Ctrl-C from the terminal
    return Server(process, address)


def stop(server: Server) -> None:
    """Stop the server and wait for it (its CPU and its jobs' count in our RUSAGE_CHILDREN)."""
    if server.process.poll() is None:
        server.process.terminate()
    try:
        server.process.wait(timeout=30)
    except subprocess.TimeoutExpired:
        server.process.kill()
        server.process.wait()
    remove(server.address)


def remove(address: str) -> None:
    """Remove the socket and its directory (by :func:`stop`, and by the server as it exits)."""
    with contextlib.suppress(OSError):
        os.unlink(address)
        os.rmdir(os.path.dirname(address))


def keyed(env) -> dict:  # the variables the pre-imported libraries read when imported
    return {k: v for k, v in env.items() if k.startswith(KEYED)}


def preimport(step: str) -> None:
    """One step of :data:`FIRST` or :data:`LATER`: import a module, or set up what its first use
    costs every process."""
    from importlib import import_module

    if step == "numba target":  # numba's work at a process's first kernel call: the lowering and
        # typing registries of its CPU target (numba.np.arraymath and its BLAS check importing
        # scipy.linalg, the typing templates), and the code generator of a first compilation
        import_module("numba").njit(cache=False)(lambda x: x + 1.0)(1.0)
        registry = import_module("numba.core.registry")
        registry.cpu_target.target_context.refresh()
        registry.cpu_target.typing_context.refresh()
    elif step == "xarray engines":
        import_module("xarray").backends.list_engines()  # the entry points, read once a process
    elif step == "matplotlib Agg":
        import_module("matplotlib").use("Agg")  # as membrane_contact.plotting does
    elif step == "matplotlib mathtext":  # the parser of $...$ labels, built at its first use
        import_module("matplotlib.mathtext").MathTextParser("path").parse("$x$")
    else:
        import_module(step)


def single_threaded() -> bool:  # /proc/self/task; without /proc, Python's own threads
    if os.path.isdir("/proc/self/task"):
        return len(os.listdir("/proc/self/task")) == 1
    return __import__("threading").active_count() == 1


def receive(conn):
    """The launcher's :class:`Job` (``None``: a broken request)."""
    conn.settimeout(10)
    try:
        head, fds, _, _ = socket.recv_fds(conn, 8, 3)
        while len(head) < 8 and (more := conn.recv(8 - len(head))):
            head += more
        size, body = int.from_bytes(head, "big"), b""
        while len(body) < size and (more := conn.recv(min(size - len(body), 1 << 20))):
            body += more
        return Job(json.loads(body), fds) if len(fds) == 3 and len(body) == size else None
    except (OSError, ValueError):
        return None
    finally:
        conn.settimeout(None)


def declined(request, origin) -> str:
    """Why this server must not run ``request`` ('' if it may)."""
    if request["prefix"] != sys.prefix or request["version"] != list(sys.version_info):
        return f"another interpreter ({request['prefix']})"
    mine, theirs = origin["keyed"], keyed(request["env"])
    differ = sorted(k for k in mine.keys() | theirs.keys() if mine.get(k) != theirs.get(k))
    if differ:
        return f"the environment differs in {', '.join(differ)}"
    paths = request["env"].get("PYTHONPATH", "").split(os.pathsep)
    if request["cwd"] != origin["cwd"] and any(p and not os.path.isabs(p) for p in paths):
        return "a relative PYTHONPATH in another working directory"
    return "" if single_threaded() else "the server is not single-threaded"


def serve(listener, parent):
    """Accept jobs until SIGTERM or the parent's end: ``None`` in the server, the :class:`Job`
    in each forked child."""
    origin = {"keyed": keyed(os.environ), "cwd": os.getcwd()}
    wake_r, wake_w = os.pipe()
    os.set_blocking(wake_w, False)
    signal.set_wakeup_fd(wake_w)  # a signal (SIGCHLD, SIGTERM) wakes the select
    stopping = []
    signal.signal(signal.SIGCHLD, lambda *_: None)
    signal.signal(signal.SIGTERM, lambda *_: stopping.append(True))
    sel = selectors.DefaultSelector()
    sel.register(listener, selectors.EVENT_READ)
    sel.register(wake_r, selectors.EVENT_READ)
    jobs = {}  # pid -> the launcher's connection (None once it is gone)
    later = list(LATER)
    while not (stopping and not jobs):
        if (stopping or os.getppid() != parent) and listener.fileno() >= 0:
            stopping.append(True)
            sel.unregister(listener)
            listener.close()  # launchers still queued get no reply: they run their jobs
            for pid in jobs:
                _kill(pid)
        events = sel.select(0 if later and not stopping else POLL)
        if later and not events and not stopping:
            preimport(later.pop(0))
        for key, _ in events:
            if key.fileobj is listener:
                conn, _ = listener.accept()
                job = receive(conn)
                reason = "a broken request" if job is None else declined(job.request, origin)
                if reason:
                    _decline(conn, job, reason)
                    continue
                gc.freeze()  # all objects so far: never collected, so their pages stay shared
                pid = os.fork()
                if pid == 0:
                    _leave(sel, [listener, conn, *filter(None, jobs.values())], wake_r, wake_w)
                    return job
                list(map(os.close, job.fds))
                _setpgid(pid)
                jobs[pid] = conn
                sel.register(conn, selectors.EVENT_READ, pid)
                _send(conn, b"run\n")
            elif key.fileobj == wake_r:
                os.read(wake_r, 4096)
            elif not _alive(key.fileobj):  # the launcher went away: so does its job
                sel.unregister(key.fileobj)
                key.fileobj.close()
                jobs[key.data] = None
                _kill(key.data)
        _reap(jobs, sel)
    return None


def _decline(conn, job, reason):
    if job is not None:
        list(map(os.close, job.fds))
        print(f"jobserver: {job.request['adapter']} runs without the server: {reason}",
              file=sys.stderr, flush=True)
    _send(conn, f"fallback {reason}\n".encode())
    conn.close()


def _send(conn, data):
    with contextlib.suppress(OSError):  # a launcher gone: its job is killed at its EOF
        conn.sendall(data)


def _alive(conn) -> bool:  # readable: EOF or an error (a launcher sends nothing more)
    try:
        return bool(conn.recv(1, socket.MSG_PEEK | socket.MSG_DONTWAIT))
    except OSError as err:
        return isinstance(err, BlockingIOError)


def _setpgid(pid):
    with contextlib.suppress(OSError):  # in the child and the server: whichever is first
        os.setpgid(pid, pid)


def _kill(pid):
    with contextlib.suppress(OSError):  # the job's whole process group
        os.killpg(pid, signal.SIGTERM)


def _reap(jobs, sel):
    """Report every finished job to its launcher (``exit N`` or ``signal N``)."""
    while jobs:
        try:
            pid, status = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return
        conn = jobs.pop(pid, None)
        if conn is not None:
            code = os.waitstatus_to_exitcode(status)
            _send(conn, b"exit %d\n" % code if code >= 0 else b"signal %d\n" % -code)
            sel.unregister(conn)
            conn.close()


def _leave(sel, sockets, *fds):
    """In a forked child: drop every descriptor and signal handler of the server."""
    signal.set_wakeup_fd(-1)
    for sig in (signal.SIGCHLD, signal.SIGTERM):
        signal.signal(sig, signal.SIG_DFL)
    sel.close()
    for s in sockets:
        s.close()
    list(map(os.close, fds))
    _setpgid(0)  # its own process group: killed as one job


def run_job(job: Job) -> None:
    """In a forked child: the launcher's ``run_forked`` makes this the job's process, runs the
    adapter and exits."""
    launcher = __import__("runpy").run_path(job.request["launcher"], run_name="mc_launch")
    launcher["run_forked"](job.request, job.fds, BASE_PATH, SERVER)


BASE_PATH, SERVER = list(sys.path), os.getpid()  # without a script's directory; this process


def main(argv) -> None:
    listener = socket.socket(fileno=int(argv[0]))
    address = listener.getsockname()
    for step in FIRST:
        preimport(step)
    job = serve(listener, int(argv[1]))
    if job is not None:
        run_job(job)  # never returns
    remove(address)  # also when the parent is gone without stop()
    sys.stderr.flush()
    os._exit(0)  # no teardown of every module: nothing is left to finalize


if __name__ == "__main__":
    main(sys.argv[1:])
