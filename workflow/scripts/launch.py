"""Run one workflow adapter, through the run's job server if there is one (stdlib only).

    python launch.py ADAPTER [ARGS ...]

behaves as ``python ADAPTER ARGS ...``: the same stdout, stderr and exit status. If
``$MC_JOBSERVER`` names the socket of a live job server (``membrane_contact.jobserver``, started
by the Snakefile for a local run), the adapter runs in a process forked from the server, which
has imported numpy, scipy, numba, xarray and matplotlib once for the whole run: this process
sends its arguments, working directory, environment, umask and file descriptors 0, 1, 2, waits
and exits with the job's status (dying of the job's signal if it was killed by one). Without a
server (``MC_JOBSERVER`` unset, empty or ``0``; a cluster job; a run by hand), if the socket is
dead, or if the server declines the job (an environment it was not started for), the adapter
runs here, by :func:`run_here`, which the server's jobs also use (through :func:`run_forked`).
Nothing outside the standard library is imported, so that starting this process is cheap.
"""
import os
import sys

ENV_VAR = "MC_JOBSERVER"  # = membrane_contact.jobserver.ENV_VAR (not imported: stdlib only here)


def run_here(adapter, args):
    """Run ``adapter`` as ``__main__`` as ``python adapter args`` does (sys.argv, sys.path[0] the
    script's directory, ``__file__`` absolute); an uncaught exception prints the traceback from
    the adapter's own frames on (as the interpreter prints it) and exits 1."""
    import runpy

    path = os.path.abspath(adapter)
    sys.argv = [adapter, *args]
    sys.path[0] = os.path.dirname(os.path.realpath(path))
    try:
        runpy.run_path(path, run_name="__main__")
    except (SystemExit, KeyboardInterrupt):
        raise
    except BaseException as exc:  # noqa: BLE001 - the interpreter's handling of any error
        tb = exc.__traceback__
        while tb is not None and tb.tb_frame.f_code.co_filename != path:
            tb = tb.tb_next
        exc.__traceback__ = tb or exc.__traceback__  # the interpreter's hook prints this one
        sys.excepthook(type(exc), exc, exc.__traceback__)
        sys.exit(1)


def run_forked(request, fds, base_path, server):
    """In a process forked from the job server (pid ``server``): become the
    launcher's process (its descriptors 0-2, working directory, umask, environment, standard
    streams as the interpreter makes them, ``sys.path``), run the adapter by :func:`run_here`
    and end as the interpreter ends a process (:func:`finish`)."""
    import importlib
    import io
    import tempfile

    if sys.platform.startswith("linux"):  # a server that dies (killed, crashed) takes its jobs
        import ctypes  # (llvmlite's: imported in the server already)
        import signal

        ctypes.CDLL(None).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
        if os.getppid() != server:  # it died before: the launcher runs the job or fails it
            os._exit(1)
    for target, fd in enumerate(fds):
        os.dup2(fd, target)
        os.close(fd)
    os.chdir(request["cwd"])
    os.umask(request["umask"])
    os.environ.clear()
    os.environ.update(request["env"])
    streams = []
    for fd, old in enumerate((sys.stdin, sys.stdout, sys.stderr)):
        raw = io.open(fd, "rb" if fd == 0 else "wb", closefd=False)
        streams.append(io.TextIOWrapper(raw, encoding=old.encoding, errors=old.errors,
                                        newline="\n", line_buffering=fd > 0 and os.isatty(fd),
                                        write_through=fd > 0 and old.write_through))
    sys.stdin, sys.stdout, sys.stderr = sys.__stdin__, sys.__stdout__, sys.__stderr__ = streams
    tempfile.tempdir = None  # $TMPDIR of the job
    importlib.invalidate_caches()  # the package's files as they are now
    if "numpy" in sys.modules:
        sys.modules["numpy"].random.seed()  # a fresh process's global generator state
    sys.path[:] = ["", *base_path]  # [0]: the adapter's directory, set by run_here
    try:
        run_here(request["adapter"], request["args"])  # prints an uncaught exception
        code = 0
    except SystemExit as exc:  # as the interpreter reads it
        code = exc.code if isinstance(exc.code, int) else 0 if exc.code is None else 1
        if not isinstance(exc.code, (int, type(None))):
            print(exc.code, file=sys.stderr)
    finish(code)


def finish(code: int) -> None:
    """End a forked job as the interpreter's finalization ends a process, less the teardown of
    every module (in a forked child it writes the reference counts of all the server's
    pre-imported objects, copying their pages: most of a small job's cost): join the non-daemon
    threads, run the ``atexit`` callbacks (``logging.shutdown`` among them), collect the garbage,
    flush stdout (a failed flush exits 120, as the interpreter does) and stderr, ``os._exit``."""
    import atexit
    import gc
    import threading

    for thread in threading.enumerate():
        if thread is not threading.main_thread() and not thread.daemon:
            thread.join()
    atexit._run_exitfuncs()  # noqa: SLF001 - the interpreter's own exit step, no public name
    gc.collect()
    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        code = code or 120
    try:
        sys.stderr.flush()
    except (OSError, ValueError):
        pass
    os._exit(code & 0xFF)


def request(adapter, args) -> bytes:
    import json

    return json.dumps({"launcher": os.path.abspath(__file__), "adapter": adapter, "args": args,
                       "cwd": os.getcwd(), "env": dict(os.environ), "umask": _umask(),
                       "prefix": sys.prefix, "version": list(sys.version_info)}).encode()


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def via_server(address, adapter, args):
    """The job's status through the server (``None``: not run there, run it here)."""
    import socket

    msg = request(adapter, args)
    try:
        conn = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        conn.connect(address)
        socket.send_fds(conn, [len(msg).to_bytes(8, "big")], [0, 1, 2])
        conn.sendall(msg)
    except OSError:
        return None  # no server (gone, never started, or not ours): nothing ran
    with conn, conn.makefile("rb") as replies:
        try:
            first = replies.readline().split()
        except OSError:
            first = []
        if first[:1] != [b"run"]:
            return None  # declined, or the server stopped before taking the job: nothing ran
        try:
            last = replies.readline().split()
        except OSError:
            last = []
    if len(last) == 2 and last[0] in (b"exit", b"signal"):
        return last[0].decode(), int(last[1])
    print(f"launch.py: the job server ({address}) closed the connection while running "
          f"{adapter} (the server was stopped or died)", file=sys.stderr)
    return "exit", 1


def main():
    if len(sys.argv) < 2:
        sys.exit("usage: launch.py ADAPTER [ARGS ...]")
    adapter, args = sys.argv[1], sys.argv[2:]
    address = os.environ.get(ENV_VAR, "")
    status = via_server(address, adapter, args) if address not in ("", "0") else None
    if status is None:
        run_here(adapter, args)
        return
    kind, value = status
    if kind == "signal":
        import signal

        signal.signal(value, signal.SIG_DFL)
        os.kill(os.getpid(), value)
    sys.exit(value)


if __name__ == "__main__":
    main()
