"""Faults, each held to its rule on a small sample.

- a run directory is finished only when its outputs are: on a full disk (a small tmpfs, where this
  machine lets root mount one) no directory holds record.json over outputs short of the frames its
  deck writes, and after space is freed the same command completes and equals the uninterrupted run;
- records cannot lie: an edited, truncated or digest-less result, record, spec or sample file is
  refused naming the file (a spec, at a resume, naming the field); an edited number in packing.json
  with a digest made for it is refused too (ψ, Z and p recomputed from the packing's own files);
- an engine that exits 0 is believed only as far as its files go: a garbage log is an unreadable log,
  garbage in an output is refused naming the file, and the same command redoes the run;
- paths reach decks through one function, tested against each engine's tokenizer; a resume under a
  folder named with a space and non-ASCII characters reads its checkpoints back;
- one writer per directory: a second command is refused within a second naming the running PID,
  and neither run is damaged; a lock left by a killed process is taken over;
- signals: SIGINT and SIGTERM during `pack` exit 130/143 with the resume hint, without a crash;
- everything resumes: a preparation whose analysis never ran is finished by `pack --resume`, a
  killed study rerun reuses its finished samples and equals the uninterrupted study (slow tier).
"""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import granwave
from granwave._lock import LOCK_FILE, directory_lock
from granwave.cli import main
from granwave.errors import InputError, ReadError
from granwave.io.local import read_contact_frames

GW = [sys.executable, "-m", "granwave"]
SMALL_PACK = ["--n", "150", "--aspect", "1", "1", "3"]


def _wait_for(predicate, timeout: float = 120.0, what: str = "") -> None:
    t0 = time.monotonic()
    while not predicate():
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


def _log_step(path: Path) -> int:
    """The last thermo step a running deck's log shows (0 before the first)."""
    try:
        rows = [ln.split() for ln in path.read_text(errors="replace").splitlines()]
    except OSError:
        return 0
    steps = [int(r[0]) for r in rows if r and r[0].isdigit() and len(r) > 3]
    return steps[-1] if steps else 0


# --------------------------------------------------------------------------- engine-free


def test_lock_refuses_a_second_writer_and_is_taken_over_when_its_holder_dies(tmp_path):
    holder = subprocess.Popen([sys.executable, "-c", "import sys, time; from granwave._lock import directory_lock\n"
                               f"with directory_lock({str(tmp_path)!r}):\n    print('held', flush=True); time.sleep(60)"],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        t0 = time.monotonic()
        with pytest.raises(InputError, match=rf"in use by another granwave command \(PID {holder.pid}\)"):
            with directory_lock(tmp_path):
                pass
        assert time.monotonic() - t0 < 1.0
    finally:
        holder.kill()
        holder.wait()
    with directory_lock(tmp_path) as d:  # the dead holder's lock is taken over
        assert (d / LOCK_FILE).read_text().strip() == str(os.getpid())
        with directory_lock(tmp_path):  # re-entrant within one process
            pass


def test_edited_or_truncated_result_files_are_refused_naming_the_file(tmp_path):
    from granwave.results import SceneResult, Speed

    SceneResult("sc", "lattice-wave", {"wave": Speed("wave", 218.44, 0.02, reference=218.51)}, 1047.2, tmp_path).save()
    f = tmp_path / "result.json"
    assert granwave.load(tmp_path).speeds["wave"].value == 218.44
    f.write_text(f.read_text().replace("218.44", "228.44"))
    with pytest.raises(ReadError, match=r"result.json was changed after granwave wrote it"):
        granwave.load(tmp_path)
    f.write_text(f.read_text()[:200])
    with pytest.raises(ReadError, match=r"result.json is not valid JSON"):
        granwave.load(tmp_path)


def test_contact_dump_cut_short_in_its_last_frame(tmp_path):
    frame = "ITEM: TIMESTEP\n{s}\nITEM: NUMBER OF ENTRIES\n2\nITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\nITEM: ENTRIES c_1[1] c_1[2]\n1 2\n2 3\n"
    whole = frame.format(s=100) + frame.format(s=200)
    (tmp_path / "c.dump").write_text(whole[: len(whole) - 5])  # the kill landed in the last frame's entries
    with pytest.raises(ReadError, match="cut short"):
        read_contact_frames(tmp_path / "c.dump")
    frames = read_contact_frames(tmp_path / "c.dump", partial_last=True)
    assert [s for s, _ in frames] == [100] and np.array_equal(frames[0][1], [[1, 2], [2, 3]])


def test_a_wave_column_too_short_for_the_front_fit_is_refused_before_the_run(tmp_path, capsys):
    out = tmp_path / "w"
    assert main(["simulate", "wave", "fcc", "--contact", "hertz", "--layers", "8", "--out", str(out)]) == 2
    assert "at least 9 layers" in capsys.readouterr().err and not out.exists()


# --------------------------------------------------------------------------- with the engine


@pytest.fixture
def tmpfs(tmp_path):
    """A 4 MB tmpfs (root only); skipped where this machine does not allow the mount."""
    mnt = tmp_path / "tmpfs"
    mnt.mkdir()
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs needs root")
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=4m", "tmpfs", str(mnt)], capture_output=True, text=True)
    if p.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {p.stderr.strip()}")
    yield mnt
    _unmount(mnt)


def _unmount(mnt: Path) -> None:
    """Unmount a test's tmpfs; lazily where a file on it is still open (an engine's log not yet closed), so
    that no mount outlives the test run."""
    if subprocess.run(["umount", str(mnt)], capture_output=True).returncode != 0:
        subprocess.run(["umount", "-l", str(mnt)], capture_output=True)


def _fill(mnt: Path, leave_kb: int) -> Path:
    free_kb = shutil.disk_usage(mnt).free // 1024
    filler = mnt / "filler"
    with open(filler, "wb") as fh:
        fh.write(b"\0" * max(0, free_kb - leave_kb) * 1024)
    return filler


@pytest.mark.lammps
@pytest.mark.parametrize("leave_kb", [40, 20, 6])
def test_full_disk_never_leaves_a_finished_marker_over_missing_outputs(tmpfs, tmp_path, leave_kb, capsys):
    args = ["simulate", "wave", "sc", "--layers", "10", "--json", "--out"]
    filler = _fill(tmpfs, leave_kb)
    out = tmpfs / "w"
    assert main(args + [str(out)]) == 1
    err = capsys.readouterr().err
    assert "No space left on device" in err or "incomplete" in err, err
    assert "rerun the same command" in err.lower()
    rec = out / "record.json"
    assert not (out / "result.json").exists()
    if rec.exists():  # a record only over outputs that are all there and non-empty
        held = json.loads(rec.read_text())
        assert all((out / f).stat().st_size > 0 for f in held["outputs_sha256"])
    filler.unlink()  # space freed: the same command completes and equals an uninterrupted run
    assert main(args + [str(out)]) == 0
    again = json.loads(capsys.readouterr().out)
    assert main(args + [str(tmp_path / "ref")]) == 0
    ref = json.loads(capsys.readouterr().out)
    assert [r["v"] for r in again] == [r["v"] for r in ref]


@pytest.mark.lammps
@pytest.mark.parametrize("sig, status, word", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")])
def test_a_signal_during_pack_exits_cleanly_with_the_resume_hint(tmp_path, sig, status, word):
    out = tmp_path / "p"
    proc = subprocess.Popen(GW + ["pack", *SMALL_PACK, "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    _wait_for(lambda: _log_step(out / ".running" / "log.lammps") >= 2000 or proc.poll() is not None, what="the run to start")
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == status, err
    assert f"granwave: {word}; what ran is kept in {out}; continue with: granwave pack --resume {out}" in err
    assert "Fatal Python error" not in err and (out / "failed" / "interrupted.txt").exists()


@pytest.mark.lammps
def test_one_writer_per_directory_and_records_that_cannot_lie(tmp_path, capsys):
    """A second `pack` on a busy directory is refused at once naming the PID, and the first finishes; then
    the finished packing's record is edited, truncated and stranded, each refused or recovered by its rule."""
    out = tmp_path / "p"
    first = subprocess.Popen(GW + ["pack", *SMALL_PACK, "--out", str(out), "--json"], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    _wait_for(lambda: (out / LOCK_FILE).exists() and (out / LOCK_FILE).read_text().strip(), what="the lock")
    t0 = time.monotonic()
    assert main(["pack", *SMALL_PACK, "--out", str(out)]) == 2
    assert time.monotonic() - t0 < 1.0
    assert f"in use by another granwave command (PID {first.pid})" in capsys.readouterr().err
    stdout, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    state = json.loads(stdout)
    assert state["relaxed"] is True and granwave.Packing.load(out).state.volume_fraction == state["volume_fraction"]
    # an edited number: refused naming the file, by its digest ...
    rec_path = out / "packing.json"
    original = rec_path.read_text()
    rec = json.loads(original)
    rec["result"]["volume_fraction"] += 0.1
    rec_path.write_text(json.dumps(rec))
    assert main(["probe", str(out)]) == 2
    assert "packing.json was changed after granwave wrote it" in capsys.readouterr().err
    # ... without it: refused, naming the file (nothing tells it from an edit) ...
    del rec["digest"]
    rec_path.write_text(json.dumps(rec))
    assert main(["probe", str(out)]) == 2
    assert f"{rec_path} carries no digest" in capsys.readouterr().err
    # ... and with a digest made for the edit: psi recomputed from the packing's data file
    from granwave.io.jsonfile import envelope

    rec_path.write_text(json.dumps(envelope(rec)))
    assert main(["probe", str(out)]) == 2
    assert "packing.json states volume_fraction" in capsys.readouterr().err
    # a truncated record: an input error naming the file, not an internal error
    rec_path.write_text(original[: len(original) // 2])
    assert main(["wave", str(out)]) == 2
    assert f"{rec_path} is not valid JSON" in capsys.readouterr().err
    # a replaced restart file: refused naming it
    rec_path.write_text(original)
    restart = (out / "packing.restart").read_bytes()
    (out / "packing.restart").write_bytes(restart[:-10] + b"0123456789")
    with pytest.raises(InputError, match="packing.restart is not the file"):
        granwave.Packing.load(out).restart_files()
    (out / "packing.restart").write_bytes(restart)
    # stranded: the run finished, its analysis did not (a kill between record.json and packing.json)
    rec_path.unlink()
    assert main(["probe", str(out)]) == 2
    assert f"granwave pack --resume {out}" in capsys.readouterr().err
    assert main(["pack", "--resume", str(out), "--json"]) == 0
    back = json.loads(capsys.readouterr().out)
    assert back["volume_fraction"] == state["volume_fraction"] and back["resumed_from"] == "the analysis of its finished run"


@pytest.mark.lammps
@pytest.mark.slow
def test_killed_study_resumes_without_redoing_finished_samples(tmp_path, capsys):
    """`study random --seeds 1 2` killed in seed 2 and rerun: seed 1 is reused (said so), and the study
    equals the uninterrupted one to 1e-9 in every speed."""
    # sample after sample (--jobs 1): seed 1 has finished when seed 2 starts
    args = ["study", "random", "--seeds", "1", "2", "--n", "200", "--aspect", "1", "1", "3", "--jobs", "1", "--json", "-"]
    ref_dir, dir_ = tmp_path / "ref", tmp_path / "killed"
    assert main(args[:2] + args[2:] + ["--out", str(ref_dir)]) == 0
    ref = json.loads(capsys.readouterr().out)
    proc = subprocess.Popen(GW + args + ["--out", str(dir_)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for(lambda: (dir_ / "seed_2" / "pack" / ".running" / "log.lammps").exists() or proc.poll() is not None,
              timeout=600, what="seed 2 to start")
    time.sleep(0.5)
    proc.kill()
    proc.wait()
    assert not (dir_ / "summary.json").exists()
    assert main(args + ["--out", str(dir_)]) == 0
    captured = capsys.readouterr()
    again = json.loads(captured.out)
    assert f"granwave study: reusing 1 finished of 2 samples in {dir_.resolve()}" in captured.err
    for kind in ("methods", "methods_S"):
        for m, row in ref[kind].items():
            a, b = row.get("v_P", row.get("v_S")), again[kind][m].get("v_P", again[kind][m].get("v_S"))
            same_nan = a is None and b is None or a is not None and b is not None and math.isnan(a) and math.isnan(b)
            assert same_nan or abs(a - b) <= 1e-9 * abs(a), (kind, m, a, b)


# --------------------------------------------------------------------------- every file has one owner
# The seven cases of validation/reliability/faults.py's "one owner per file format" rows, each against its rule.


def test_an_edited_sample_without_its_digest_is_refused_naming_the_file(tmp_path):
    """A study rerun reads each finished sample's sample.json through the JSON envelope: a number edited and
    the digest deleted is refused naming the file (it was taken as a result: the probe mean 706 instead of
    566 m/s); edited with the digest kept, refused as changed; cut short, the sample is rebuilt from its runs."""
    from granwave.io.jsonfile import write_json
    from granwave.studies.parallel import Sample, StudyPlan, finished

    plan = StudyPlan("random", {"n": 150}, (Sample("seed_1", "seed 1", {"seed": 1}),))
    f = tmp_path / "seed_1" / "sample.json"
    write_json(f, {"kind": "random", "sample": "seed 1", "settings": plan.settings, "args": {"seed": 1},
                   "result": {"v_P": {"probe": 566.0}}})
    assert finished(plan, 0, tmp_path) == {"v_P": {"probe": 566.0}}
    d = json.loads(f.read_text())
    d["result"]["v_P"]["probe"] *= 1.5
    f.write_text(json.dumps(d))
    with pytest.raises(InputError, match=rf"{f} was changed after granwave wrote it"):
        finished(plan, 0, tmp_path)
    del d["digest"]
    f.write_text(json.dumps(d))
    with pytest.raises(InputError, match=rf"{f} carries no digest"):
        finished(plan, 0, tmp_path)
    f.write_text(f.read_text()[:40])
    assert finished(plan, 0, tmp_path) is None  # rebuilt from its finished runs


def test_deck_paths_are_quoted_or_staged_under_a_safe_name(tmp_path):
    """Known answer of which path reaches a deck as what: a path of the characters every engine opens in
    double quotes goes there quoted; one with a '$', a quote or a non-ASCII character goes as a link."""
    from granwave.lammps.deck import deck_path

    plain = tmp_path / "a b#c" / "f.restart"
    assert deck_path(plain, tmp_path, "x.restart") == f'"{plain}"'
    for odd in ("sp ace/ü ñ", "a$b", 'a"b', "a'b"):
        target = tmp_path / odd / "f.restart"
        target.parent.mkdir(parents=True)
        target.write_bytes(b"restart")
        assert deck_path(target, tmp_path, "x.restart") == "x.restart"
        assert (tmp_path / "x.restart").read_bytes() == b"restart"
    with pytest.raises(InputError, match="file name"):
        deck_path(plain, tmp_path, "../x")


ENGINES = {"wheel": None, "lammps-2021": "/usr/bin/lmp", "liggghts": "/usr/bin/liggghts"}


@pytest.mark.lammps
@pytest.mark.parametrize("engine", list(ENGINES))
def test_every_engine_opens_what_deck_path_writes(engine, tmp_path):
    """Each engine's tokenizer against deck_path: a file in folders whose names hold every printable ASCII
    character, a space and non-ASCII ones, included by the deck line deck_path writes, is opened (the file
    prints a marker). Measured one character at a time on 2026-12-25 (see lammps.deck._PORTABLE_PATH);
    here in four folders."""
    import string

    from granwave.lammps.deck import deck_path
    from granwave.lammps.engines import _venv_tool

    exe = ENGINES[engine] or _venv_tool("lmp")
    if exe is None or not Path(exe).exists():
        pytest.skip(f"{engine} is not installed here")
    ascii_ = [c for c in string.printable if c not in "/\n\r\x0b\x0c"]
    names = ["".join(ascii_[:32]), "".join(ascii_[32:64]), "".join(ascii_[64:]), "sp ace/ü ñ é"]
    failed = []
    for k, c in enumerate(names):
        inc = tmp_path / f"d{k} a{c}b" / "inc.in"
        inc.parent.mkdir(parents=True)
        inc.write_text('print "INCLUDED-OK"\n')
        work = tmp_path / f"w{k}"
        work.mkdir()
        (work / "deck.in").write_text(f"include {deck_path(inc, work, 'inc.in')}\n", encoding="ascii")
        p = subprocess.run([exe, "-in", "deck.in", "-log", "none"], cwd=work, capture_output=True, timeout=60)
        if p.returncode != 0 or b"INCLUDED-OK" not in p.stdout:
            failed.append(c)
    assert not failed, f"{engine} could not open a path with {failed!r}"


def _interrupted_pack(out: Path) -> None:
    """A 150-bead `granwave pack` into ``out``, killed (SIGKILL) once it has written a checkpoint."""
    proc = subprocess.Popen(GW + ["pack", *SMALL_PACK, "--out", str(out), "--no-plots"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        _wait_for(lambda: any((out / ".running").glob("ckpt.*")) or proc.poll() is not None, timeout=300,
                  what="the first checkpoint")
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    assert not (out / "record.json").exists(), "the preparation finished before it could be interrupted"


@pytest.mark.lammps
def test_a_resume_refuses_an_edited_or_truncated_spec_and_resumes_under_a_space_and_non_ascii(tmp_path, capsys):
    """A preparation killed under `sp ace/ü ñ`: its spec.json edited (pressure 2e5 -> 4e5) without the
    digest is refused naming the file; with a digest made for the edit, refused naming the field; cut
    short, an input error naming the file. Each time the checkpoints stay. Restored, `pack --resume`
    reads them back through a path LAMMPS cannot tokenize (the check stages it under a safe name) and
    finishes the preparation."""
    from granwave.io.jsonfile import envelope

    out = tmp_path / "sp ace" / "ü ñ"
    _interrupted_pack(out)
    spec_path = out / "spec.json"
    original = spec_path.read_text()
    ckpts = sorted(p.name for p in (out / ".running").glob("ckpt.*"))
    edited = json.loads(original)
    edited["pressure"] = 4e5
    forged = envelope({k: v for k, v in edited.items() if k != "digest"})
    del edited["digest"]
    for text, said in ((json.dumps(edited), f"{spec_path} carries no digest"),
                       (json.dumps(forged), "pressure 400000.0 in spec.json, 200000.0 in the deck's"),
                       (original[: len(original) // 2], f"{spec_path} is not valid JSON")):
        spec_path.write_text(text)
        assert main(["pack", "--resume", str(out)]) == 2
        err = capsys.readouterr().err
        assert said in err, err
        assert "start the preparation again" not in err and "kept" in err  # never advice to discard the checkpoints
        assert sorted(p.name for p in (out / ".running").glob("ckpt.*")) == ckpts  # nothing discarded
    spec_path.write_text(original)
    assert main(["pack", "--resume", str(out), "--json", "--no-plots"]) == 0
    back = json.loads(capsys.readouterr().out)
    assert back["resumed"] is True and back["relaxed"] is True and back["resumed_from"].startswith("checkpoint ckpt.")
    assert granwave.load(out).stress_ratio == 1.0 and math.isfinite(granwave.load(out).max_shear)


def _fault_engine(tmp_path: Path, damage: str) -> tuple[Path, dict]:
    """An engine that exits 0 after damaging one of its files once: the wheel's lmp run, then ``damage``
    (a file name in the run's working directory; the log is replaced by random bytes, any other file gets
    12 bytes of garbage in its middle). Returns its path and the environment it reads."""
    from granwave.lammps.engines import _venv_tool

    script = tmp_path / "faulty" / "lmp"
    script.parent.mkdir()
    script.write_text(f"""#!/bin/sh
"{_venv_tool('lmp')}" "$@"
rc=$?
if [ -f "$GW_DAMAGE" ] && [ ! -e "$GW_ONCE" ]; then
  "{sys.executable}" - "$GW_DAMAGE" <<'PY'
import os, sys
p = sys.argv[1]
b = bytearray(open(p, "rb").read())
if p.endswith("log.lammps"):
    b = bytearray(os.urandom(len(b)))
else:
    b[len(b) // 2: len(b) // 2 + 12] = b"#garbage!#@!"
open(p, "wb").write(bytes(b))
PY
  touch "$GW_ONCE"
fi
exit $rc
""")
    script.chmod(0o755)
    return script, {"GW_DAMAGE": damage, "GW_ONCE": str(tmp_path / "faulty" / "done")}


@pytest.mark.lammps
@pytest.mark.parametrize("damage, said", [("log.lammps", "is unreadable: it holds bytes that are not text"),
                                          ("layers.txt", "layers.txt is short or damaged: malformed ave/chunk data")])
def test_an_engine_that_exits_0_over_a_garbage_file_is_refused_naming_it(tmp_path, monkeypatch, capsys, damage, said):
    """A one-rank binary run whose engine exits 0 after writing garbage: a garbage log is reported as an
    unreadable log (not as a rank mismatch: the log is read before its rank count), garbage in the middle
    of an output is refused naming the file; nothing is adopted, and the same command redoes the run and
    equals an uninterrupted one."""
    lmp, env = _fault_engine(tmp_path, damage)
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    args = ["simulate", "wave", "sc", "--layers", "10", "--runner", "binary", "--json", "--lmp", str(lmp), "--out"]
    out = tmp_path / "w"
    assert main(args + [str(out)]) == 1
    err = capsys.readouterr().err
    assert said in err and "rank mismatch" not in err and "rerun the same command" in err.lower(), err
    assert not (out / "record.json").exists() and not (out / "result.json").exists()
    assert main(args + [str(out)]) == 0  # the engine damages once: the rerun is whole
    again = json.loads(capsys.readouterr().out)
    assert main(args + [str(tmp_path / "ref")]) == 0
    assert [r["v"] for r in again] == [r["v"] for r in json.loads(capsys.readouterr().out)]


@pytest.fixture
def tmpfs8(tmp_path):
    """An 8 MB tmpfs (root only); skipped where this machine does not allow the mount."""
    mnt = tmp_path / "tmpfs8"
    mnt.mkdir()
    if os.geteuid() != 0 or shutil.which("mount") is None:
        pytest.skip("mounting a tmpfs needs root")
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=8m", "tmpfs", str(mnt)], capture_output=True, text=True)
    if p.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {p.stderr.strip()}")
    yield mnt
    _unmount(mnt)


@pytest.fixture(scope="module")
def packing150(tmp_path_factory):
    """A 150-bead packing (seed 1) and the uninterrupted wave of it, as `granwave wave --json` prints it."""
    d = tmp_path_factory.mktemp("p150")
    pack = d / "pack"
    subprocess.run(GW + ["pack", *SMALL_PACK, "--seed", "1", "--out", str(pack), "--no-plots"], check=True,
                   capture_output=True, timeout=600)
    ref = subprocess.run(GW + ["wave", str(pack), "--out", str(d / "wave"), "--no-plots", "--json"], check=True,
                         capture_output=True, text=True, timeout=600)
    return pack, json.loads(ref.stdout)["rows"]


@pytest.mark.lammps
@pytest.mark.slow
def test_a_wave_on_a_full_disk_is_not_finished_and_the_same_command_redoes_it(packing150, tmpfs8, capsys):
    """`granwave wave` with 1590 kB free: LAMMPS exits 0 with a whole log over a slab file cut short (it
    reports no failed write): the run is not finished, the message names the file, its frames, its size and
    the free space; after space is freed the same command equals the uninterrupted wave in all 49 rows."""
    pack, ref = packing150
    filler = _fill(tmpfs8, 1590)  # the slab file's last part: 1530-1620 kB do it (the run's outputs are 1.84 MB)
    args = ["wave", str(pack), "--out", str(tmpfs8 / "w"), "--no-plots", "--json"]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert "_slabs.txt is short or damaged: it holds" in err and " the deck writes" in err and "kB free" in err, err
    assert not (tmpfs8 / "w" / "wave.json").exists() and not (tmpfs8 / "w" / "excited" / "record.json").exists()
    filler.unlink()
    assert main(args) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert [(r["method"], r["v"]) for r in rows] == [(r["method"], r["v"]) for r in ref] and len(rows) == 49


@pytest.mark.lammps
@pytest.mark.slow
@pytest.mark.parametrize("damage", ["excited_slabs.txt", "excited.dump"])
def test_garbage_in_a_wave_output_is_refused_naming_it_and_redone(packing150, tmp_path, monkeypatch, capsys, damage):
    """The wave of a packing whose engine exits 0 with garbage in the middle of its slab file or its
    per-particle dump: refused naming the file (the dump no longer reaches an internal error), and the same
    command redoes the run and equals the uninterrupted wave."""
    pack, ref = packing150
    lmp, env = _fault_engine(tmp_path, damage)
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    args = ["wave", str(pack), "--out", str(tmp_path / "w"), "--no-plots", "--json", "--lmp", str(lmp)]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert f"{damage} is short or damaged" in err and "internal error" not in err, err
    assert main(args) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert [(r["method"], r["v"]) for r in rows] == [(r["method"], r["v"]) for r in ref]
