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
runs here, by :func:`run_here`, which the server's jobs also use. Nothing outside the standard
library is imported, so that starting this process costs ~20-30 ms.
"""
import os
import sys

ENV_VAR = "MC_JOBSERVER"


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
