"""Processes under control, against fake engines (engine-free: small scripts that hang, ignore SIGTERM, die).

- a command told to stop (SIGINT, SIGTERM) ends within seconds whatever its engine does: an engine that
  ignores SIGTERM is killed, with the child it started (exit 130 within 10 s), and the directory's lock
  is free only once no engine process is left;
- an engine that writes nothing to its log for too long is stopped and reported as hung;
- a study killed with SIGKILL takes its sample processes and their engines with it, and a rerun right
  after it is not refused;
- a lock whose command died while its engine ran on is taken over by the next command, which ends that
  engine first;
- a large random insertion runs in a child process; an in-process engine that cannot be stopped in time
  is abandoned by exiting;
- a batch job whose engine failed, or which started one-rank copies, says why in ``failed/`` and in
  ``granwave analyse``.
"""

from __future__ import annotations

import fcntl
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from granwave._lock import LOCK_FILE, directory_lock
from granwave._processes import RUN_MARK, STUDY_MARK, alive, marked
from granwave.lammps.engines import NEEDED_STYLES
from granwave.lammps.runners import _run_process as REAL_RUN_PROCESS  # the engine-free tier stubs it; these fakes may run

GW = [sys.executable, "-m", "granwave"]
SMALL = ["--n", "60", "--aspect", "1", "1", "2", "--no-plots"]


def _help_text() -> str:
    """What a LAMMPS binary answers to -h, as much as granwave's probe reads."""
    lines = ["Large-scale Atomic/Molecular Massively Parallel Simulator - 22 Jul 2025 - Update 4", "",
             "MPI v5.0: MPICH Version:      5.0.2", "", "Installed packages:", "", "GRANULAR MOLECULE EXTRA-FIX OPENMP", ""]
    names = {"pair": "Pair", "bond": "Bond", "fix": "Fix", "compute": "Compute"}
    for cat, styles in NEEDED_STYLES["lammps"].items():
        lines += [f"* {names[cat]} styles:", "", "  " + " ".join(styles), ""]
    lines += ["* Atom styles:", "", "  sphere atomic bond hybrid", ""]
    return "\n".join(lines)


def fake_engine(tmp_path: Path, body: str, name: str = "lmp") -> Path:
    """An executable that answers ``-h`` as LAMMPS does and otherwise runs ``body`` (bash) in the run's
    directory; ``$LOG`` is the log it was asked to write."""
    (tmp_path / "help.txt").write_text(_help_text())
    f = tmp_path / name
    f.write_text(textwrap.dedent(f"""\
        #!/bin/bash
        if [ "$1" = -h ]; then cat {tmp_path / 'help.txt'}; exit 0; fi
        LOG=log.lammps
        while [ $# -gt 0 ]; do [ "$1" = -log ] && LOG="$2"; shift; done
        echo "LAMMPS (22 Jul 2025 - Update 4)" > "$LOG"
        """) + textwrap.dedent(body))
    f.chmod(0o755)
    return f


STUBBORN = """\
trap '' TERM INT
sleep 600 &
echo "     0   0 0 0 0 0" >> "$LOG"
while true; do sleep 0.2; done
"""
"""An engine that ignores SIGTERM and SIGINT and keeps a child of its own."""


def _wait_for(predicate, timeout: float = 60.0, what: str = "") -> None:
    t0 = time.monotonic()
    while not predicate():
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.02)


def _lock_free(d: Path) -> bool:
    try:
        fd = os.open(d / LOCK_FILE, os.O_RDONLY)
    except FileNotFoundError:
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        return True
    except BlockingIOError:
        return False
    finally:
        os.close(fd)


def _engines(work: Path) -> list[int]:
    return marked(RUN_MARK, str(work.resolve()))


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_stop_kills_an_engine_that_ignores_sigterm_and_frees_the_lock_after_it(tmp_path, sig, status):
    engine = fake_engine(tmp_path, STUBBORN)
    out = tmp_path / "p"
    work = out / ".running"
    proc = subprocess.Popen(GW + ["pack", *SMALL, "--lmp", str(engine), "--out", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    _wait_for(lambda: len(_engines(work)) >= 2 or proc.poll() is not None, what="the engine and its child")
    assert proc.poll() is None, proc.communicate()
    t0 = time.monotonic()
    proc.send_signal(sig)
    order = []  # (engine processes alive, lock free), sampled until both are over
    while proc.poll() is None or _engines(work):
        order.append((bool(_engines(work)), _lock_free(out)))
        assert time.monotonic() - t0 < 10.0, "the command did not end within 10 s"
        time.sleep(0.01)  # sampled every 10 ms: a scan of every process without a pause took a core from the stop
    _, err = proc.communicate()
    assert proc.returncode == status, err
    assert time.monotonic() - t0 < 10.0
    assert not _engines(work) and not _engines(out / "failed")
    assert not any(engine_alive and free for engine_alive, free in order), "the lock was free while the engine ran"
    assert _lock_free(out) and (out / "failed").is_dir()


def test_a_hung_engine_is_reported_not_waited_on(tmp_path, monkeypatch):
    import granwave.lammps.runners as runners
    from granwave.errors import RunError
    from granwave.lammps.runners import BinaryRunner
    from granwave.scenes import LatticeSystem, LatticeWave

    monkeypatch.setattr(runners, "_run_process", REAL_RUN_PROCESS)
    engine = fake_engine(tmp_path, "echo '   100  1 2 3' >> \"$LOG\"\nexec sleep 600\n")
    runner = BinaryRunner(progress=False, lmp=str(engine))
    runner.stall_s = 1.0
    deck = LatticeWave(LatticeSystem("sc", (3, 3, 12))).deck("w")
    t0 = time.monotonic()
    with pytest.raises(RunError, match=r"wrote nothing to its log for [0-9] s \(last step 100\): it hangs"):
        runner.run(deck, tmp_path / "w")
    assert time.monotonic() - t0 < 8.0
    assert not _engines(tmp_path / "w" / ".running")


def test_an_engine_that_dies_of_a_signal_says_so(tmp_path, monkeypatch):
    import granwave.lammps.runners as runners
    from granwave.errors import RunError
    from granwave.lammps.runners import BinaryRunner
    from granwave.scenes import LatticeSystem, LatticeWave

    monkeypatch.setattr(runners, "_run_process", REAL_RUN_PROCESS)
    engine = fake_engine(tmp_path, "kill -SEGV $$\n")
    deck = LatticeWave(LatticeSystem("sc", (3, 3, 12))).deck("w")
    with pytest.raises(RunError, match=r"killed by signal 11 \(SIGSEGV\)"):
        BinaryRunner(progress=False, lmp=str(engine)).run(deck, tmp_path / "w")
    assert (tmp_path / "w" / "failed").is_dir() and not (tmp_path / "w" / "record.json").exists()


def test_a_lock_held_by_an_engine_whose_command_died_is_taken_over(tmp_path, capfd):
    d = tmp_path / "d"
    holder = subprocess.Popen([sys.executable, "-c", textwrap.dedent(f"""\
        import sys, time
        from granwave._lock import directory_lock, held_fds
        from granwave._processes import spawn, RUN_MARK
        with directory_lock({str(d)!r}):
            child = spawn(["sleep", "600"], pass_fds=held_fds(), mark=(RUN_MARK, {str(d / '.running')!r}))
            print(child.pid, flush=True)
            time.sleep(600)
        """)], stdout=subprocess.PIPE, text=True)
    engine = int(holder.stdout.readline())
    _wait_for(lambda: Path(f"/proc/{engine}/comm").read_text().strip() == "sleep", 10, "the engine to start")
    holder.kill()  # SIGKILL of the command: its engine would be killed by the parent-death signal ...
    holder.wait()
    _wait_for(lambda: not alive(engine), 10, "the parent-death signal")
    assert not alive(engine)  # ... and is

    # an engine that outlived its command (one started under a wrapper that died: no parent-death signal reaches it)
    holder = subprocess.Popen([sys.executable, "-c", textwrap.dedent(f"""\
        import subprocess, time
        from granwave._lock import directory_lock, held_fds
        with directory_lock({str(d)!r}):
            child = subprocess.Popen(["sleep", "600"], pass_fds=held_fds(), start_new_session=True)
            print(child.pid, flush=True)
            time.sleep(600)
        """)], stdout=subprocess.PIPE, text=True)
    engine = int(holder.stdout.readline())
    holder.kill()
    holder.wait()
    assert alive(engine) and not _lock_free(d)  # the lock outlives its command as long as the engine does
    t0 = time.monotonic()
    with directory_lock(d):
        assert not alive(engine)
    assert time.monotonic() - t0 < 8.0
    assert f"stopped 1 process (PID {engine}) left running there by an earlier command (PID {holder.pid})" in capfd.readouterr().err


def test_a_refused_command_leaves_no_directory(tmp_path):
    d = tmp_path / "new"
    with pytest.raises(RuntimeError):
        with directory_lock(d):
            raise RuntimeError("refused after the lock")
    assert not d.exists()
    with directory_lock(d):
        (d / "kept").write_text("x")
    assert (d / "kept").exists() and (d / LOCK_FILE).exists()


@pytest.mark.lammps  # the study's plan asks the in-process module which pressure servo it has
def test_a_killed_study_takes_its_samples_and_engines_with_it(tmp_path):
    engine = fake_engine(tmp_path, STUBBORN)
    out = tmp_path / "s"
    args = GW + ["study", "random", "--seeds", "1", "2", "--n", "60", "--aspect", "1", "1", "2", "--np", "1", "--jobs", "2",
                 "--lmp", str(engine), "--out", str(out)]
    study = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    started = [study]

    def ours():
        return marked(STUDY_MARK, lambda v: v.endswith(f":{out.resolve()}"))

    try:
        _wait_for(lambda: all(_engines(out / f"seed_{s}" / "pack" / ".running") for s in (1, 2)) or study.poll() is not None,
                  60, "both samples' engines")
        assert study.poll() is None, study.communicate()
        assert len(ours()) >= 4  # two samples, two engines (and the engines' children)
        study.kill()
        study.wait()
        t0 = time.monotonic()
        _wait_for(lambda: not ours(), 20, "the samples and engines to end after the study's SIGKILL")
        took = time.monotonic() - t0
        assert took < 15.0, took
        # the rerun right after: not refused (it starts both samples again; stopped here with SIGINT)
        again = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        started.append(again)
        _wait_for(lambda: all(_engines(out / f"seed_{s}" / "pack" / ".running") for s in (1, 2)) or again.poll() is not None,
                  60, "the rerun's engines")
        assert again.poll() is None, again.communicate()
        again.send_signal(signal.SIGINT)
        _, err = again.communicate(timeout=30)
        assert again.returncode == 130, err
        assert "in use by another granwave command" not in err and not ours()
    finally:  # a failed assertion leaves no study, sample or engine of this test running
        for p in started:
            if p.poll() is None:
                p.kill()
        for pid in ours():
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


def test_a_large_insertion_runs_in_a_child_process(monkeypatch, tmp_path):
    import granwave.lammps.runners as runners
    from granwave.scenes.packing import PackingSpec
    from granwave.lammps.engines import Engine

    calls = []
    monkeypatch.setattr(runners, "module_engine", lambda: Engine("lammps", "x", 20250722, None, "mpich", ("GRANULAR",), {},
                                                                True, ask=lambda c, s: True))
    monkeypatch.setattr(runners, "_run_process", lambda cmd, *a, **k: calls.append(cmd))
    monkeypatch.setattr(runners.LibraryRunner, "_execute_alone", lambda *a: calls.append("in-process"))
    small, large = PackingSpec(n=300, seed=1).deck(), PackingSpec(n=20000, seed=1).deck()
    runner = runners.LibraryRunner(progress=False)
    runner._execute(small, tmp_path, tmp_path / "a.in", tmp_path / "log")
    runner._execute(large, tmp_path, tmp_path / "b.in", tmp_path / "log")
    assert calls[0] == "in-process" and calls[1][1:3] == ["-m", "granwave.lammps._mpi_worker"]


def test_an_in_process_engine_that_does_not_stop_is_abandoned_by_exiting(tmp_path):
    """The in-process engine stuck where it checks no stop request (a stand-in that ignores its timeout):
    SIGINT ends the command within the grace and a second or two, exit 130, with the reason."""
    script = textwrap.dedent(f"""\
        import sys, threading, time
        import granwave.lammps.runners as runners
        from granwave.lammps.engines import Engine

        class Stuck:
            def __init__(self, *a, **k): pass
            def file(self, path):
                print("inside", flush=True)
                time.sleep(600)
            def extract_global(self, name): return 0
            def force_timeout(self): pass
            def close(self): raise AssertionError("closed under a running engine")

        runners.start_lammps = Stuck
        runners.module_engine = lambda: Engine("lammps", "x", 20250722, None, "mpich", ("GRANULAR",), {{}}, True,
                                               ask=lambda c, s: True)
        from granwave.cli import main
        sys.exit(main(["simulate", "wave", "sc", "--shape", "3", "3", "12", "--no-plots", "--out", {str(tmp_path / 'w')!r}]))
        """)
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "inside"
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert time.monotonic() - t0 < 10.0
    assert "did not stop within the grace" in err and "Traceback" not in err, err
    assert (tmp_path / "w" / "failed" / "interrupted.txt").exists()


@pytest.mark.skipif(shutil.which("mpirun", path=str(Path(sys.executable).parent)) is None,
                    reason="no mpirun beside this Python (the mpich wheel)")
def test_a_failed_batch_job_says_why_and_analyse_reports_it(tmp_path, capsys):
    """Without Slurm (bash job.sh runs the stages through mpirun): an engine that dies, and one whose
    log reports one rank of two (one-rank copies), each leave failed/ with the reason, and `granwave
    analyse` names it instead of asking for a run."""
    from granwave.cli import main

    scene = tmp_path / "scene.toml"
    scene.write_text('scene = "lattice-wave"\n[lattice]\nname = "sc"\nshape = [3, 3, 12]\n[run]\nrunner = "mpi"\nranks = 2\n')
    cases = {"dies": ("echo 'ERROR: Lost atoms: original 48 current 40' >> \"$LOG\"\nexit 1\n",
                      "the engine exited with status 1: ERROR: Lost atoms"),
             "copies": ("printf 'Loop time of 0.1 on 1 procs for 10 steps with 48 atoms\\nTotal wall time: 0:00:01\\n' >> \"$LOG\"\n",
                        "rank mismatch: 2 MPI ranks asked, but its log.lammps reports 1")}
    for name, (body, why) in cases.items():
        job = tmp_path / name
        assert main(["deck", str(scene), "-o", str(job), "--job", "slurm", "--nodes", "1", "--ntasks-per-node", "2",
                     "--time", "00:05:00"]) == 0
        capsys.readouterr()
        engine = fake_engine(tmp_path, body, f"lmp-{name}")
        p = subprocess.run(["bash", str(job / "job.sh")], env={**os.environ, "GRANWAVE_LMP": str(engine)}, capture_output=True,
                           text=True, timeout=120)
        assert p.returncode == 1 and why in p.stderr, p.stderr
        assert why in (job / "run" / "failed" / "reason.txt").read_text()
        assert main(["analyse", str(job)]) == 1
        err = capsys.readouterr().err
        assert why in err and "the job ran this stage and it failed" in err, err
        assert "run the job (sbatch job.sh" not in err


def _numbers(obj, path=""):
    """Every number in a JSON document, by its path (NaN as None)."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _numbers(v, f"{path}/{k}")
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _numbers(v, f"{path}/{i}")
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        yield path, obj


@pytest.mark.lammps
@pytest.mark.slow
def test_a_rerun_right_after_sigkill_of_a_two_job_study_continues_and_equals_the_uninterrupted_one(tmp_path):
    """`study random --seeds 1 2 --n 150 --np 1 --jobs 2` killed with SIGKILL while both samples run: no
    sample process is left a few seconds later, the immediate rerun is not refused, and its summary
    equals the uninterrupted study's in every number but the wall times."""
    args = GW + ["study", "random", "--seeds", "1", "2", "--n", "150", "--aspect", "1", "1", "3", "--np", "1", "--jobs", "2",
                 "--json", "-"]
    ref = subprocess.run(args + ["--out", str(tmp_path / "ref")], capture_output=True, text=True, timeout=3000)
    assert ref.returncode == 0, ref.stderr
    out = tmp_path / "killed"
    study = subprocess.Popen(args + ["--out", str(out)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    _wait_for(lambda: all(_engines(out / f"seed_{s}" / "pack" / ".running") for s in (1, 2)) or study.poll() is not None,
              600, "both preparations to run")
    time.sleep(1.0)
    study.kill()
    study.wait()
    _wait_for(lambda: not marked(STUDY_MARK, lambda v: v.endswith(f":{out.resolve()}")), 20, "the samples to die with the study")
    again = subprocess.run(args + ["--out", str(out)], capture_output=True, text=True, timeout=3000)
    assert again.returncode == 0, again.stderr
    assert "in use by another granwave command" not in again.stderr
    a, b = dict(_numbers(json.loads(ref.stdout))), dict(_numbers(json.loads(again.stdout)))
    assert a.keys() == b.keys()
    timed = [k for k in a if "wall" in k or k.endswith("/seconds")]
    differ = {k: (a[k], b[k]) for k in a if k not in timed and a[k] != b[k] and not (math.isnan(a[k]) and math.isnan(b[k]))}
    assert not differ, differ
    assert len(a) - len(timed) > 100
