"""Mutants of a Python source file, generated on its abstract syntax tree (``ast``): no text editing.

A mutant is one small change at one node: an arithmetic operator swapped, a comparison negated, a boolean
operator swapped, a ``not`` or a unary minus dropped, a number changed, a boolean flipped. Its code is
compiled from the changed tree, so the file on disk is never touched and line numbers stay those of the
source.

Operators (each eligible node gives exactly one mutant):

==============  =============================================================
node            mutant
==============  =============================================================
``a + b``       ``a - b``            (and ``+=`` -> ``-=``, likewise below)
``a - b``       ``a + b``
``a * b``       ``a / b``
``a / b``       ``a * b``
``a // b``      ``a * b``
``a % b``       ``a // b``
``a ** b``      ``a * b``
``a < b``       ``a >= b``           (a comparison is negated, not shifted by
``a <= b``      ``a > b``             one boundary: on continuous floats ``<``
``a > b``       ``a <= b``            and ``<=`` differ only at exact ties, so
``a >= b``      ``a < b``             boundary shifts would be equivalent
``==`` / ``!=`` ``!=`` / ``==``       mutants almost always)
``is`` / ``in`` ``is not`` / ``not in`` (and back)
``and`` / ``or``  ``or`` / ``and``
``not x``       ``x``
``-x``          ``x``
int ``n``       ``n + 1``
float ``x``     ``2 x`` (``0.0`` -> ``1.0``)
``True``        ``False`` (and back)
==============  =============================================================

Not mutated (each is text or structure, not a number the physics depends on, or it is held elsewhere):
strings and f-strings (messages, deck keywords), docstrings, annotations, decorators, ``__all__``,
``raise`` statements, ``assert`` statements, calls that build an exception or a warning (a name ending in
``Error``, ``Exception`` or ``Warning``, and ``warnings.warn``), deck comments (``b.comment(...)``,
``*.comment(...)``), ``if TYPE_CHECKING:`` blocks, and string concatenation or ``%`` formatting.

A file's mutants can be limited to a *scope*: the qualified names of the functions (``write_lattice``,
``LatticeWave.deck``) whose bodies are mutated; the rest of the file is then left alone.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass

BINOPS = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult, ast.FloorDiv: ast.Mult,
          ast.Mod: ast.FloorDiv, ast.Pow: ast.Mult}
CMPOPS = {ast.Lt: ast.GtE, ast.LtE: ast.Gt, ast.Gt: ast.LtE, ast.GtE: ast.Lt, ast.Eq: ast.NotEq, ast.NotEq: ast.Eq,
          ast.Is: ast.IsNot, ast.IsNot: ast.Is, ast.In: ast.NotIn, ast.NotIn: ast.In}
BOOLOPS = {ast.And: ast.Or, ast.Or: ast.And}
SYMBOL = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.FloorDiv: "//", ast.Mod: "%", ast.Pow: "**",
          ast.Lt: "<", ast.LtE: "<=", ast.Gt: ">", ast.GtE: ">=", ast.Eq: "==", ast.NotEq: "!=", ast.Is: "is",
          ast.IsNot: "is not", ast.In: "in", ast.NotIn: "not in", ast.And: "and", ast.Or: "or"}


@dataclass(frozen=True)
class Mutant:
    """One mutant: ``index`` among its file's mutants (the order of :func:`_eligible`), the source line and
    column, the statement line (``stmt_line``: where coverage reports the statement that holds it),
    ``scope`` (qualified name of the enclosing function, or ``<module>``), ``import_time`` (the node runs
    when the module is imported: module level, class bodies, default arguments), and ``description``."""

    file: str
    index: int
    line: int
    col: int
    stmt_line: int
    scope: str
    import_time: bool
    description: str

    @property
    def id(self) -> str:
        return f"{self.file}:{self.index}"


def _is_docstring(node: ast.AST, parent: ast.AST | None) -> bool:
    return (isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str)
            and isinstance(parent, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)))


def _call_name(call: ast.Call) -> str:
    f = call.func
    if isinstance(f, ast.Name):
        return f.id
    if isinstance(f, ast.Attribute):
        base = f.value.id if isinstance(f.value, ast.Name) else ""
        return f"{base}.{f.attr}" if base else f".{f.attr}"
    return ""


def _excluded_call(call: ast.Call) -> bool:
    name = _call_name(call)
    last = name.rsplit(".", 1)[-1]
    return (last.endswith(("Error", "Exception", "Warning")) or name in ("warnings.warn", "warn")
            or last == "comment")


def _stringy(node: ast.AST) -> bool:
    return isinstance(node, ast.JoinedStr) or (isinstance(node, ast.Constant) and isinstance(node.value, (str, bytes)))


class _Walker:
    """Visits the tree in a fixed order and yields (node, kind, statement line, scope, import_time) for
    every eligible node."""

    def __init__(self, scope_filter: tuple[str, ...] | None):
        self.scope_filter = scope_filter
        self.found: list[tuple[ast.AST, str, int, str, bool]] = []

    def walk(self, tree: ast.Module) -> list:
        self._visit(tree, None, tree.body[0].lineno if tree.body else 1, [], True, False)
        return self.found

    def _in_scope(self, names: list[str]) -> bool:
        if self.scope_filter is None:
            return True
        q = ".".join(names)
        return any(q == s or q.startswith(s + ".") for s in self.scope_filter)

    def _visit(self, node, parent, stmt_line, names, import_time, skip):
        if isinstance(node, ast.stmt):
            stmt_line = node.lineno
            if _is_docstring(node, parent) or isinstance(node, (ast.Raise, ast.Assert)):
                return
            if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
                return
            if isinstance(node, (ast.Assign, ast.AnnAssign)):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
                    return
        if isinstance(node, ast.Call) and _excluded_call(node):
            return
        if isinstance(node, ast.JoinedStr):
            return
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            # decorators are structure; defaults of a function run at import, in the enclosing scope
            if not isinstance(node, ast.ClassDef):
                for d in node.args.defaults + [d for d in node.args.kw_defaults if d is not None]:
                    self._visit(d, node, stmt_line, names, import_time, skip)
                inner_names = names + [node.name]
                for child in node.body:
                    self._visit(child, node, stmt_line, inner_names, False, skip)
            else:
                for child in node.body:
                    self._visit(child, node, stmt_line, names + [node.name], import_time, skip)
            return
        if isinstance(node, ast.AnnAssign):
            if node.value is not None:
                self._visit(node.value, node, stmt_line, names, import_time, skip)
            return
        active = not skip and self._in_scope(names)
        scope = ".".join(names) or "<module>"
        if active:
            kind = self._kind(node, parent)
            if kind:
                self.found.append((node, kind, stmt_line, scope, import_time))
        for field, value in ast.iter_fields(node):
            if field in ("annotation", "returns", "type_comment", "decorator_list"):
                continue
            children = value if isinstance(value, list) else [value]
            for child in children:
                if isinstance(child, ast.AST):
                    self._visit(child, node, stmt_line, names, import_time, skip)

    @staticmethod
    def _kind(node, parent) -> str | None:
        if isinstance(node, ast.BinOp) and type(node.op) in BINOPS:
            if _stringy(node.left):
                return None
            if isinstance(node.op, ast.Add) and _stringy(node.right):
                return None
            return "binop"
        if isinstance(node, ast.AugAssign) and type(node.op) in BINOPS:
            return None if _stringy(node.value) else "augassign"
        if isinstance(node, ast.Compare):
            return "compare"
        if isinstance(node, ast.BoolOp) and type(node.op) in BOOLOPS:
            return "boolop"
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.Not, ast.USub)):
            return "unary"
        if isinstance(node, ast.Constant):
            v = node.value
            if isinstance(v, bool):
                return "bool"
            if isinstance(v, (int, float)):
                return "number"
        return None


def _describe(node, kind) -> str:
    if kind in ("binop", "augassign"):
        return f"{SYMBOL[type(node.op)]} -> {SYMBOL[BINOPS[type(node.op)]]}"
    if kind == "compare":
        op = node.ops[0]
        return f"{SYMBOL[type(op)]} -> {SYMBOL[CMPOPS[type(op)]]}"
    if kind == "boolop":
        return f"{SYMBOL[type(node.op)]} -> {SYMBOL[BOOLOPS[type(node.op)]]}"
    if kind == "unary":
        return "not x -> x" if isinstance(node.op, ast.Not) else "-x -> x"
    if kind == "bool":
        return f"{node.value} -> {not node.value}"
    v = node.value
    return f"{v!r} -> {_new_number(v)!r}"


def _new_number(v):
    if isinstance(v, int):
        return v + 1
    return 2.0 * v if v != 0.0 else 1.0


def _apply(node, kind) -> None:
    if kind in ("binop", "augassign"):
        node.op = BINOPS[type(node.op)]()
    elif kind == "compare":
        node.ops = [CMPOPS[type(node.ops[0])]()] + node.ops[1:]
    elif kind == "boolop":
        node.op = BOOLOPS[type(node.op)]()
    elif kind == "bool":
        node.value = not node.value
    elif kind == "number":
        node.value = _new_number(node.value)
    else:
        raise AssertionError(kind)


class _DropUnary(ast.NodeTransformer):
    """Replaces the one UnaryOp node ``target`` by its operand."""

    def __init__(self, target):
        self.target = target

    def generic_visit(self, node):
        super().generic_visit(node)
        return node

    def visit_UnaryOp(self, node):
        self.generic_visit(node)
        return node.operand if node is self.target else node


def mutants(path: str, source: str, scope: tuple[str, ...] | None = None) -> list[Mutant]:
    """Every mutant of ``source`` (the text of the file ``path``, a path relative to the repository)."""
    tree = ast.parse(source)
    out = []
    for i, (node, kind, stmt_line, sc, imp) in enumerate(_Walker(scope).walk(tree)):
        out.append(Mutant(path, i, node.lineno, node.col_offset, stmt_line, sc, imp, _describe(node, kind)))
    return out


def mutated_tree(source: str, index: int, scope: tuple[str, ...] | None = None) -> ast.Module:
    """The tree of ``source`` with mutant ``index`` applied."""
    tree = ast.parse(source)
    found = _Walker(scope).walk(tree)
    node, kind, *_ = found[index]
    if kind == "unary":
        tree = _DropUnary(node).visit(tree)
    else:
        _apply(node, kind)
    return ast.fix_missing_locations(tree)


def mutated_code(path: str, source: str, index: int, scope: tuple[str, ...] | None = None):
    """The code object of mutant ``index`` (compiled with the file's own name and line numbers)."""
    return compile(mutated_tree(source, index, scope), path, "exec", dont_inherit=True)
