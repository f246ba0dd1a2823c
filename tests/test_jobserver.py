"""The job server (membrane_contact.jobserver) and its launcher (workflow/scripts/launch.py): a job
run through the server is indistinguishable from ``python ADAPTER ARGS`` (stdout, stderr, exit
status), sees every edit of the code it imports, dies with its launcher or its server (and the
launcher then fails); the server dies with its parent; a dead or foreign server makes the launcher run the job itself. Each job reports the pid
of its parent process, so that every test knows where the job ran (forked from the server, or in
the launcher)."""
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from membrane_contact import jobserver

ROOT = Path(__file__).resolve().parents[1]
LAUNCH = ROOT / "workflow" / "scripts" / "launch.py"

ADAPTERS = {  # name -> source; argv[1] is the file the job writes its parent's pid to
    "ok": """
        import os, sys
        open(sys.argv[1], "w").write(str(os.getppid()))
        print("out", sys.argv[2:], sys.path[0] == os.path.dirname(__file__), __name__)
        print("err", os.environ.get("PROBE"), os.getcwd(), file=sys.stderr)
        sys.exit(3)
        """,
    "raises": """
        import os, sys
        open(sys.argv[1], "w").write(str(os.getppid()))
        def inner():
            raise ValueError("a failing adapter")
        print("before the error", flush=True)
        inner()
        """,
    "exit_message": """
        import os, sys
        open(sys.argv[1], "w").write(str(os.getppid()))
        sys.exit("stopped with a message")
        """,
    "stale": """
        import os, sys
        open(sys.argv[1], "w").write(str(os.getppid()))
        print(sorted(m for m in sys.modules if m.startswith("membrane_contact")))
        sys.path.insert(0, sys.argv[2])
        import probe_pkg.values
        print(probe_pkg.values.VALUE)
        """,
    "sleeps": """
        import os, sys, time
        open(sys.argv[1], "w").write(str(os.getppid()))
        open(sys.argv[2], "w").write(str(os.getpid()))
        time.sleep(60)
        """,
}


@pytest.fixture(scope="module")
def scripts(tmp_path_factory):
    d = tmp_path_factory.mktemp("adapters")
    for name, src in ADAPTERS.items():
        (d / f"{name}.py").write_text(textwrap.dedent(src))
    return d


# the jobs run in other directories than the server: an absolute PYTHONPATH (a relative one
# would make the server decline them, rightly)
PYTHONPATH = os.pathsep.join(os.path.abspath(p) for p in
                             os.environ.get("PYTHONPATH", "").split(os.pathsep) if p)


def _start():
    saved = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = PYTHONPATH
    try:
        return jobserver.start()
    finally:
        if saved is None:
            del os.environ["PYTHONPATH"]
        else:
            os.environ["PYTHONPATH"] = saved


@pytest.fixture(scope="module")
def server():
    srv = _start()
    yield srv
    jobserver.stop(srv)
    assert srv.process.returncode == 0


def job_env(address):
    env = {**os.environ, jobserver.ENV_VAR: address, "PROBE": "probe value",
           "PYTHONPATH": PYTHONPATH}
    env.update({v: "1" for v in jobserver.THREAD_VARS})  # as Snakemake's shell sets them
    return env


def run(cmd, env, tmp_path, **kw):
    """``(stdout, stderr, exit code, parent pid of the job)``."""
    pidfile = tmp_path / f"ppid-{time.monotonic_ns()}"
    out = subprocess.run([sys.executable, *map(str, cmd[:1]), str(pidfile), *cmd[1:]], env=env,
                         cwd=tmp_path, capture_output=True, text=True, timeout=120, **kw)
    return out.stdout, out.stderr, out.returncode, int(pidfile.read_text())


def launched(adapter, env, tmp_path, *args):
    """Through the launcher: the adapter's path is the launcher's first argument."""
    pidfile = tmp_path / f"ppid-{time.monotonic_ns()}"
    out = subprocess.run([sys.executable, str(LAUNCH), str(adapter), str(pidfile), *args],
                         env=env, cwd=tmp_path, capture_output=True, text=True, timeout=120)
    return out.stdout, out.stderr, out.returncode, int(pidfile.read_text())


@pytest.mark.parametrize("name", ["ok", "raises", "exit_message"])
def test_a_job_through_the_server_is_python_adapter(server, scripts, tmp_path, name):
    adapter = scripts / f"{name}.py"
    env = job_env(server.address)
    direct = run([adapter, "a b", "--x"], env, tmp_path)
    here = launched(adapter, {**env, jobserver.ENV_VAR: "0"}, tmp_path, "a b", "--x")
    served = launched(adapter, env, tmp_path, "a b", "--x")
    assert served[3] == server.process.pid  # forked from the server
    assert here[3] != server.process.pid  # in the launcher's own process
    assert direct[:3] == here[:3] == served[:3]
    assert direct[2] == {"ok": 3, "raises": 1, "exit_message": 1}[name]
    if name == "raises":  # the traceback starts at the adapter, as the interpreter prints it
        assert served[1].splitlines()[1].startswith(f'  File "{adapter}", line ')
        assert served[1].endswith("ValueError: a failing adapter\n")


def test_an_edit_between_two_jobs_is_seen(server, scripts, tmp_path):
    """The server holds no code of ours: the second job imports the edited module."""
    pkg = tmp_path / "pkg" / "probe_pkg"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    values = pkg / "values.py"
    env = job_env(server.address)
    outs = []
    for value in ("1", "22", "333"):
        values.write_text(f"VALUE = {value}\n")
        out, err, code, ppid = launched(scripts / "stale.py", env, tmp_path, str(pkg.parent))
        assert (code, ppid) == (0, server.process.pid), err
        outs.append(out.split("\n")[:2])
    assert outs == [["[]", "1"], ["[]", "22"], ["[]", "333"]]  # no membrane_contact in the server


def test_a_dead_socket_or_a_foreign_environment_runs_the_job_in_the_launcher(server, scripts,
                                                                             tmp_path):
    adapter = scripts / "ok.py"
    want = run([adapter], job_env(server.address), tmp_path)[:3]
    dead = tmp_path / "dead.socket"
    import socket

    with socket.socket(socket.AF_UNIX) as s:
        s.bind(str(dead))  # a socket file nobody listens on
    cases = [str(tmp_path / "missing" / "socket"), str(dead)]
    for address in cases:
        got = launched(adapter, job_env(address), tmp_path)
        assert got[:3] == want and got[3] == os.getpid(), address
    foreign = {**job_env(server.address), "OPENBLAS_NUM_THREADS": "2"}  # not the server's
    got = launched(adapter, foreign, tmp_path)
    assert got[:3] == want and got[3] == os.getpid()
    assert launched(adapter, job_env(server.address), tmp_path)[3] == server.process.pid


def _gone(pid) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, IndexError):
        return True
    return state in ("Z", "X")  # a zombie has ended (its new parent may never reap it here)


def _wait_gone(pid, timeout) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if _gone(pid):
            return True
        time.sleep(0.1)
    return False


def _sleeping_job(server, scripts, tmp_path):
    """A launcher whose job (forked from ``server``) sleeps: ``(launcher process, job pid)``."""
    pidfile, jobfile = tmp_path / "ppid", tmp_path / "job-pid"
    proc = subprocess.Popen([sys.executable, str(LAUNCH), str(scripts / "sleeps.py"),
                             str(pidfile), str(jobfile)], env=job_env(server.address),
                            cwd=tmp_path, stderr=subprocess.PIPE, text=True)
    end = time.monotonic() + 60
    while not jobfile.exists() or not jobfile.read_text():
        assert time.monotonic() < end and proc.poll() is None
        time.sleep(0.05)
    job = int(jobfile.read_text())
    assert int(pidfile.read_text()) == server.process.pid and not _gone(job)
    return proc, job


def test_a_killed_launcher_kills_its_job(server, scripts, tmp_path):
    proc, job = _sleeping_job(server, scripts, tmp_path)
    proc.kill()
    proc.wait()
    assert _wait_gone(job, 10)


def test_a_killed_server_kills_its_jobs_and_fails_them(scripts, tmp_path):
    srv = _start()
    try:
        proc, job = _sleeping_job(srv, scripts, tmp_path)
        srv.process.kill()  # no SIGTERM handling: as a crash
        assert _wait_gone(job, 10)
        assert proc.wait(timeout=10) == 1 and "closed the connection" in proc.stderr.read()
    finally:
        jobserver.stop(srv)


def test_the_server_exits_when_its_parent_dies(tmp_path):
    parent = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from membrane_contact import jobserver; "
         "s = jobserver.start(); print(s.process.pid, s.address, flush=True); time.sleep(120)"],
        stdout=subprocess.PIPE, text=True, env={**os.environ, "PYTHONPATH": str(ROOT / "src")})
    pid, address = parent.stdout.readline().split()
    time.sleep(0.5)
    assert not _gone(int(pid)) and Path(address).exists()
    parent.send_signal(signal.SIGKILL)  # no onsuccess/onerror, no atexit: a crash
    parent.wait()
    assert _wait_gone(int(pid), 30)  # its imports, then at most jobserver.POLL seconds
    assert not Path(address).parent.exists()  # it removed its socket
