"""One owner per file format: the registry of readers, and no second parser of the stage line."""

from __future__ import annotations

import ast
import importlib
import re
from pathlib import Path

import numpy as np
import pytest

import granwave
from granwave.io import FORMATS

SRC = Path(granwave.__file__).parent


def _modules():
    for p in sorted(SRC.rglob("*.py")):
        yield p, ".".join(("granwave", *p.relative_to(SRC).with_suffix("").parts)).removesuffix(".__init__")


def test_every_format_has_one_owner_with_its_readers():
    """The registry lists each format once with the module that owns it, and those functions are there."""
    owners = {}
    for fmt, (module, functions) in FORMATS.items():
        mod = importlib.import_module(module)
        for f in functions:
            assert callable(getattr(mod, f, None)), f"{module}.{f} ({fmt})"
        owners.setdefault(fmt, module)
    assert len(owners) == len(FORMATS)
    print("\n".join(f"{fmt}: {m}" for fmt, (m, _) in FORMATS.items()))


def _string_constants(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    doc_nodes = set()
    for node in ast.walk(tree):  # docstrings say what a line is; they parse nothing
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef)) and node.body:
            first = node.body[0]
            if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant):
                doc_nodes.add(id(first.value))
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in doc_nodes:
            yield node.lineno, node.value


_MATCHERS = {"compile", "search", "match", "fullmatch", "findall", "finditer", "sub", "split", "startswith", "endswith",
             "find", "rfind", "index", "partition", "count"}


def _parsing_constants(path: Path):
    """(line, text) of each string that code matches against: an operand of ``in`` or ``==``, or an argument of a
    regular expression or of a string method that finds, splits or tests a prefix (messages and prints excluded)."""
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        operands = []
        if isinstance(node, ast.Compare):
            operands = [node.left, *node.comparators]
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr in _MATCHERS:
            operands = [*node.args, node.func.value]
        for op in operands:
            for c in ast.walk(op):
                if isinstance(c, ast.Constant) and isinstance(c.value, (str, bytes)):
                    yield c.lineno, c.value if isinstance(c.value, str) else c.value.decode("latin-1")


STAGE_LINE = re.compile(r"^stage[45]\s*$|stage[45]\s+(step|\\S|\()|stage\[45\]")
"""What a parser of the stage lines holds: the tag alone (a prefix test), the tag and its first key, or a
character class of the tags; a scene named ``pack_resume_stage5`` or a file ``stage5.restart`` is not one."""


def test_no_second_parser_of_the_stage_line():
    """The preparation's stage lines ("stage4 step ...", "stage5 step ... sxx ... rest ...") appear, as text to
    print or to match, only in their owner; a regular expression, split or prefix test for them anywhere else
    fails here, naming the file and line."""
    owner = FORMATS["the preparation's stage lines and stage marks"][0]
    found = [f"{p.relative_to(SRC.parent)}:{line}: {text!r}" for p, mod in _modules() if mod != owner
             for line, text in _string_constants(p) if STAGE_LINE.search(text)]
    assert not found, "a second parser of the stage line:\n" + "\n".join(found)


@pytest.mark.parametrize("marker, owner", [("ITEM: TIMESTEP", "granwave.io"), ("ITEM: ATOMS", "granwave.io"),
                                           ("Loop time of", "granwave.io.log"), ("# Chunk Ncount", "granwave.io.chunks"),
                                           ("CPU use with", "granwave.io.log")])
def test_engine_output_markers_are_parsed_in_io_only(marker, owner):
    """The markers by which engine outputs are recognised are matched against only in their owner in io/ (the
    Slurm job's shell script, which checks the ranks on the cluster before any Python runs, is the one
    documented exception, in lammps/jobs.py)."""
    found = [f"{p.relative_to(SRC.parent)}:{line}" for p, mod in _modules() if not mod.startswith(owner)
             and mod != "granwave.lammps.jobs" for line, text in _parsing_constants(p) if marker in text]
    assert not found, f"{marker!r} parsed outside {owner}: {found}"


def test_json_is_parsed_only_by_the_envelope():
    """json.loads / json.load are called only in granwave.io.jsonfile: every JSON granwave reads is verified."""
    found = []
    for p, mod in _modules():
        if mod == "granwave.io.jsonfile":
            continue
        for node in ast.walk(ast.parse(p.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Attribute) and node.attr in ("loads", "load") and isinstance(node.value, ast.Name) \
                    and node.value.id == "json":
                found.append(f"{p.relative_to(SRC.parent)}:{node.lineno}")
    allowed = {"granwave/cli/_common.py"}  # it round-trips a --json export through json to plain values, reads no file
    assert {f.split(":")[0] for f in found} <= allowed, found


def test_the_stage_line_the_deck_prints_is_the_one_the_reader_reads():
    """Known answer: the stage-5 print of each dialect's preparation deck, its $(...) replaced by numbers as the
    engine would, parses back into those numbers (all six stresses and the rest flag)."""
    from granwave.scenes.packing import PackingSpec
    from granwave.io.packing_lines import parse_stage_line

    for dialect in ("lammps", "lammps-2021", "liggghts"):
        servo = "press/berendsen" if dialect == "lammps-2021" else "deform/pressure"
        text = PackingSpec(n=300, insertion="granwave", pressure_control=servo).deck(dialect=dialect).text
        line = next(ln for ln in text.splitlines() if ln.startswith('print "stage5'))
        printed = line.split('"')[1]
        values = iter(["120", "200012.5", "1.5e-13", "0.6213", "5.9", "0.003", "0.0031", "0.009",
                       "199900", "200100", "200037.5", "12", "-3", "4", "1"])
        got = parse_stage_line(re.sub(r"\$\([^)]*\)", lambda m: next(values), printed))
        assert got is not None, (dialect, printed)
        assert (got.step, got.p, got.ke, got.psi, got.Z, got.box) == (120, 200012.5, 1.5e-13, 0.6213, 5.9, (0.003, 0.0031, 0.009))
        assert got.stress == (199900.0, 200100.0, 200037.5, 4.0, -3.0, 12.0) and got.rest is True, dialect


def _layout1(path: Path, content: dict) -> None:
    """A file as granwave wrote it before layout 2: its content and digest, no ``format``."""
    import json

    from granwave.io.jsonfile import content_digest

    body = {"granwave": "0.1.0", **content}
    path.write_text(json.dumps({**body, "digest": content_digest(body)}))


def test_an_older_layout_is_migrated_in_one_place_or_refused_naming_it(tmp_path):
    """packing.json of layout 1 comes through its migration: the normal stresses from the anisotropic
    preparation's stage line beside it, the shear ones unknown, targets and K from its spec; a record of
    layout 1 (which no migration reads), a file of an unknown layout and one without a digest are refused
    naming the file and the layout."""
    import math

    from granwave.errors import ReadError
    from granwave.io.jsonfile import FORMAT, MIGRATIONS, read_json, write_json
    from granwave.measure.packing import _spec_dict
    from granwave.scenes.packing import PackingSpec

    spec = PackingSpec(n=300, stress_ratio=1.5)
    old = {"n": 300, "pressure": 233313.0, "volume_fraction": 0.62, "Z": 5.9, "Z_mech": 5.8, "rattler_fraction": 0.03,
           "wall_s": 20.0, "kinetic": 1e-12, "box": [3e-3, 3e-3, 9e-3], "steps": 1000, "relaxed": True, "seed": 1}
    _layout1(tmp_path / "packing.json", {"kind": "packing", "result": old, "history": {}, "spec": _spec_dict(spec)})
    (tmp_path / "pack_result.txt").write_text("stage5 step 1000 p 233313 ke 1e-12 psi 0.62 Z 5.9 lx 0.003 ly 0.003 "
                                              "lz 0.009 sxx 199700 syy 200400 szz 299800\n")
    got = granwave.load(tmp_path)
    assert ("packing", 1) in MIGRATIONS and FORMAT == 2
    assert got.stress[:3] == (199700.0, 200400.0, 299800.0) and all(math.isnan(x) for x in got.stress[3:])
    assert got.targets == (2e5, 2e5, 3e5) and got.stress_ratio == 1.5 and math.isnan(got.max_shear)
    assert round(got.measured_ratio, 6) == round(2 * 299800 / (199700 + 200400), 6)
    _layout1(tmp_path / "record.json", {"outputs_sha256": {}, "run": {}})
    with pytest.raises(ReadError, match=r"record.json is a record file of layout 1 .* no longer reads"):
        read_json(tmp_path / "record.json", "record")
    write_json(tmp_path / "x.json", {"a": 1})
    text = (tmp_path / "x.json").read_text().replace('"format": 2', '"format": 3')
    import json

    d = json.loads(text)
    from granwave.io.jsonfile import content_digest

    d["digest"] = content_digest(d)
    (tmp_path / "x.json").write_text(json.dumps(d))
    with pytest.raises(ReadError, match=r"x.json has layout 3, which this granwave .* does not know"):
        read_json(tmp_path / "x.json", "x")
    (tmp_path / "y.json").write_text(json.dumps({"pressure": 4e5}))
    with pytest.raises(ReadError, match=r"y.json carries no digest \(granwave \?, layout 1\)"):
        read_json(tmp_path / "y.json", "spec")


_GARBAGE = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\nITEM: ATOMS id x\n1 0.5\n2 x#y\n"


@pytest.mark.parametrize("reader", ["read_json", "read_record", "read_slabs", "scan_dump", "read_dump",
                                    "read_contact_frames", "scan_local", "read_frame", "read_local_entries", "read_ave_time",
                                    "read_sphere_data", "read_hooke_result", "read_final_stage"])
def test_every_reader_error_names_the_file(reader, tmp_path):
    """Each format's reader, given a damaged file of it (or a file of another format), raises a ReadError that
    names the file, never an internal error (the log's reader judges a garbage log without raising; the runner
    names it, tests/test_faults.py)."""
    from granwave.errors import ReadError
    from granwave.io import avetime, chunks, data, dump, jsonfile, local, records, results
    from granwave.io import packing_lines

    p = tmp_path / "x.out"
    texts = {"read_json": '{"a": 1', "read_slabs": "# a\n# b\n# Chunk Ncount vz\n0 2 4\n1 2 x\n",
             "read_record": '{"a": 1}', "read_ave_time": "# t\n0 1 2\n100 1 x\n", "read_final_stage": "stage5 step 1 p x\n"}
    p.write_text(texts.get(reader, _GARBAGE))
    calls = {"read_json": lambda: jsonfile.read_json(p, "x"), "read_record": lambda: records.read_record(tmp_path),
             "read_slabs": lambda: chunks.read_slabs(p, 1.0),
             "scan_dump": lambda: dump.scan_dump(p), "read_dump": lambda: dump.read_dump(p, ["x"], 1.0),
             "read_contact_frames": lambda: local.read_contact_frames(p), "scan_local": lambda: local.scan_local(p),
             "read_frame": lambda: local.read_frame(p), "read_local_entries": lambda: local.read_local_entries(p),
             "read_ave_time": lambda: avetime.read_ave_time(p, ("a", "b")), "read_sphere_data": lambda: data.read_sphere_data(p),
             "read_hooke_result": lambda: results.read_hooke_result(p),
             "read_final_stage": lambda: packing_lines.read_final_stage(p)}
    if reader == "read_record":
        (tmp_path / "record.json").write_text('{"outputs_sha256": {}}')
        p = tmp_path / "record.json"
    with pytest.raises(ReadError) as exc:
        calls[reader]()
    assert str(p) in str(exc.value), str(exc.value)


def _chunk_text(values) -> str:
    """A ``fix ave/chunk ... ave one`` file of two chunks and one value column, one frame per value pair."""
    lines = ["# Chunk-averaged data for fix slab_out and group all", "# Timestep Number-of-chunks Total-count",
             "# Chunk Ncount vz"]
    for step, (a, b) in enumerate(values):
        lines += [f"{5 * step} 2 4", f"1 2 {a!r}", f"2 2 {b!r}"]
    return "\n".join(lines) + "\n"


def test_a_slab_file_is_parsed_once_per_version_and_read_only(tmp_path):
    """The verification and the analysis read the same slab file in one process: the second read is the
    first's parse, read-only; a rename keeps it; the same file rewritten (same size, new numbers) is
    parsed again and gives the new numbers."""
    import os

    from granwave.io.chunks import read_ave_chunk, scan_slabs

    f = tmp_path / "slabs.txt"
    f.write_text(_chunk_text([(1.5, 2.5), (3.5, 4.5)]))
    assert scan_slabs(f) == (2, 2, False)
    a = read_ave_chunk(f, 1e-8)
    np.testing.assert_array_equal(a["vz"], [[1.5, 2.5], [3.5, 4.5]])
    with pytest.raises(ValueError):
        a["vz"][0, 0] = 0.0
    g = tmp_path / "moved.txt"
    os.replace(f, g)
    assert read_ave_chunk(g, 1e-8)["vz"] is not None
    st = os.stat(g)
    g.write_text(_chunk_text([(1.5, 2.5), (3.5, 9.5)]))
    os.utime(g, ns=(st.st_atime_ns, st.st_mtime_ns + 1000))
    np.testing.assert_array_equal(read_ave_chunk(g, 1e-8)["vz"], [[1.5, 2.5], [3.5, 9.5]])
