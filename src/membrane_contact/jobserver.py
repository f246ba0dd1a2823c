"""A pre-imported forking job server for one local Snakemake run.

Every job of the workflow is a process running one adapter of workflow/scripts; on its own each
pays ~1.3-1.7 s of CPU for the interpreter and the imports (numpy, scipy, numba and its CPU target
set-up at the first kernel call, xarray with pandas, matplotlib) before 0.5-3 s of work. The
server imports those third-party libraries once, then forks one child per job; the child takes
the job's file descriptors 0/1/2, working directory, umask, environment and arguments from the
launcher (workflow/scripts/launch.py, which the rules run) and runs the adapter as ``__main__``
by the launcher's own :func:`run_here`, so it behaves as ``python ADAPTER ARGS``. The child's
exit status (or its signal) goes back to the launcher, which exits with it.

- No stale code: the server never imports this package (only the standard library and
  third-party code; it runs as a script, its directory dropped from ``sys.path``): every job
  imports ``membrane_contact`` fresh from the files as they are, after
  ``importlib.invalidate_caches``.
- A job the server was not started for runs in the launcher instead (reply ``fallback``): another
  interpreter (``sys.prefix``, version), or an environment that differs in a variable read at
  import time by the pre-imported libraries (``PYTHON*``, ``NUMBA_*``, the BLAS/OpenMP thread
  counts, ``MPL*``, locale, ``HOME``, ``XDG_*``, ``LD_*``, ``TZ``), or a server that is not
  single-threaded (a fork would copy a lock held by another thread).
- Fork safety: the server starts with the thread counts Snakemake gives a one-thread shell job
  (``OMP_NUM_THREADS`` = ``OPENBLAS_NUM_THREADS`` = ... = 1, :data:`THREAD_VARS`): OpenBLAS then
  starts no threads, so its jobs compute as a one-thread shell job does and the server stays
  single-threaded (numba starts no threads before a ``parallel`` kernel runs; checked on
  /proc/self/task before every fork).
- Lifetime: :func:`start` (the Snakefile, main local process) hands the server a listening socket
  bound before it starts, so a job never finds the address missing; the server exits on SIGTERM
  (:func:`stop`) or as soon as its parent process is gone (polled every second), killing the
  jobs still running. A job whose launcher goes away (Snakemake killed it) is killed (SIGTERM to
  its process group).
"""
import os
import sys

if __name__ == "__main__":  # the package directory would shadow the standard library (types.py)
    _HERE = os.path.dirname(os.path.realpath(__file__))
    sys.path[:] = [p for p in sys.path if os.path.realpath(p or ".") != _HERE]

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
         "MATPLOTLIB", "LC_", "LANG", "HOME", "XDG_", "LD_", "TZ")
POLL = 1.0  # seconds between checks of the parent process


class Server(NamedTuple):
    process: subprocess.Popen
    address: str  # the socket
    directory: str  # holding the socket


def start(threads: int = 1) -> Server:
    """Start a server for jobs of ``threads`` threads, child of this process (the Snakemake run)."""
    directory = tempfile.mkdtemp(prefix="mc-jobserver-")
    address = os.path.join(directory, "socket")
    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as listener:
        listener.bind(address)
        listener.listen(64)
        env = {k: v for k, v in os.environ.items() if k != ENV_VAR}
        env.update({v: str(threads) for v in THREAD_VARS})
        process = subprocess.Popen(
            [sys.executable, os.path.abspath(__file__), str(listener.fileno()), str(os.getpid())],
            pass_fds=[listener.fileno()], env=env, stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL, start_new_session=True)  # no Ctrl-C from the terminal
    return Server(process, address, directory)


def stop(server: Server) -> None:
    """Stop the server and wait for it (its CPU time, with its jobs', then counts in this
    process's RUSAGE_CHILDREN)."""
    if server.process.poll() is None:
        server.process.terminate()
    try:
        server.process.wait(timeout=30)
    except subprocess.TimeoutExpired:
        server.process.kill()
        server.process.wait()
    for name in (server.address, server.directory):
        try:
            (os.unlink if name == server.address else os.rmdir)(name)
        except OSError:
            pass


def keyed(env) -> dict:
    """The variables of ``env`` that the pre-imported libraries read when imported."""
    return {k: v for k, v in env.items() if k.startswith(KEYED)}


# What the jobs import, in the order of need: what every solve job needs first (the jobs start
# once it is in), then the plotting side and the rest of scipy one step at a time between jobs (a
# job forked before a step imports that library itself, as a fresh interpreter does).
FIRST = ("numpy", "numba", "numba target", "scipy.linalg.lapack", "pandas", "xarray", "netCDF4",
         "xarray engines", "yaml")
LATER = ("matplotlib Agg", "matplotlib.pyplot", "matplotlib.backends.backend_pdf",
         "matplotlib mathtext", "scipy.interpolate", "scipy.optimize", "scipy.integrate",
         "scipy.special")


def preimport(step: str) -> None:
    """Import one library of :data:`FIRST` or :data:`LATER`, or set up what its
    first use costs every process (by module name: this module holds no kernel and imports no
    package code, and :mod:`membrane_contact.jit`'s scan of import statements must not take it
    for a kernel module)."""
    from importlib import import_module

    if step == "numba target":  # what numba does at a process's first kernel call: its CPU
        # target's lowering and typing registries (numba.np.arraymath, its BLAS check importing
        # scipy.linalg, the typing templates) and the code generator of a first compilation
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


def single_threaded() -> bool:
    try:
        return len(os.listdir("/proc/self/task")) == 1
    except OSError:  # no /proc: threading's own count (the C libraries' threads unseen)
        import threading

        return threading.active_count() == 1


class Job(NamedTuple):
    request: dict
    fds: list


def receive(conn):
    """The launcher's request and its three descriptors (``None``: a broken request)."""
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
    """Accept jobs until SIGTERM or the parent's end; returns ``None`` in the server and the
    :class:`Job` in each forked child."""
    origin = {"keyed": keyed(os.environ), "cwd": os.getcwd()}
    wake_r, wake_w = os.pipe()
    os.set_blocking(wake_w, False)
    signal.set_wakeup_fd(wake_w)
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
                _close_fds(job.fds)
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
        _close_fds(job.fds)
        print(f"jobserver: {job.request['adapter']} runs without the server: {reason}",
              file=sys.stderr, flush=True)
    _send(conn, f"fallback {reason}\n".encode())
    conn.close()


def _send(conn, data):
    try:
        conn.sendall(data)
    except OSError:
        pass  # the launcher is gone; its job (if any) is killed when its socket reads EOF


def _alive(conn) -> bool:
    try:
        return bool(conn.recv(1, socket.MSG_PEEK | socket.MSG_DONTWAIT))
    except BlockingIOError:
        return True
    except OSError:
        return False


def _setpgid(pid):
    try:  # also in the child (_leave): whichever runs first
        os.setpgid(pid, pid)
    except OSError:
        pass


def _kill(pid):
    try:
        os.killpg(pid, signal.SIGTERM)
    except OSError:
        pass


def _close_fds(fds):
    for fd in fds:
        os.close(fd)


def _reap(jobs, sel):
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
    _close_fds(fds)
    _setpgid(0)  # its own process group: killed as one job


def run_job(job: Job) -> None:
    """In a forked child: become the job's process, run its adapter and exit (:func:`finish`)."""
    import importlib
    import io
    import runpy

    import numpy

    req = job.request
    for target, fd in enumerate(job.fds):
        os.dup2(fd, target)
    _close_fds(job.fds)
    os.chdir(req["cwd"])
    os.umask(req["umask"])
    os.environ.clear()
    os.environ.update(req["env"])
    streams = []
    for fd, old in enumerate((sys.stdin, sys.stdout, sys.stderr)):
        raw = io.open(fd, "rb" if fd == 0 else "wb", closefd=False)
        streams.append(io.TextIOWrapper(raw, encoding=old.encoding, errors=old.errors,
                                        newline="\n", line_buffering=fd > 0 and os.isatty(fd),
                                        write_through=fd > 0 and old.write_through))
    sys.stdin, sys.stdout, sys.stderr = sys.__stdin__, sys.__stdout__, sys.__stderr__ = streams
    tempfile.tempdir = None  # $TMPDIR of the job
    importlib.invalidate_caches()  # the package's files as they are now
    numpy.random.seed()  # a fresh process's global generator state
    sys.path[:] = ["", *BASE_PATH]  # [0]: the adapter's directory, set by run_here
    launcher = runpy.run_path(req["launcher"], run_name="mc_launch")
    try:
        launcher["run_here"](req["adapter"], req["args"])  # prints an uncaught exception
        code = 0
    except SystemExit as exc:  # as the interpreter reads it
        code = exc.code if isinstance(exc.code, int) else 0 if exc.code is None else 1
        if not isinstance(exc.code, (int, type(None))):
            print(exc.code, file=sys.stderr)
    finish(code)


def finish(code: int) -> None:
    """End a job as the interpreter's finalization ends a process, less the teardown of every
    module (which in a forked child writes the reference counts of all the pre-imported objects:
    ~0.13 s of CPU per job, most of a small job's cost): wait for the non-daemon threads, run the
    ``atexit`` callbacks (``logging.shutdown`` among them), collect the garbage (finalizers of
    unreachable objects), flush stdout and stderr (a failed flush of stdout exits 120, as the
    interpreter does), then ``os._exit``."""
    import atexit
    import threading

    for thread in threading.enumerate():
        if thread is not threading.main_thread() and not thread.daemon:
            thread.join()
    atexit._run_exitfuncs()  # noqa: SLF001 - the interpreter's own exit step, no public name
    gc.collect()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            code = 120 if stream is sys.stdout and code == 0 else code
    os._exit(code & 0xFF)


BASE_PATH = list(sys.path)  # the interpreter's path without a script directory


def main(argv) -> int:
    listener = socket.socket(fileno=int(argv[0]))
    for step in FIRST:
        preimport(step)
    job = serve(listener, int(argv[1]))
    if job is not None:
        run_job(job)  # never returns
    sys.stderr.flush()
    os._exit(0)  # no teardown of every module (~0.2 s): nothing left to finalize


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
