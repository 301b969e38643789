"""Compiling and evaluating CEL expressions over the blackboard.

Blackboard keys are top-level CEL identifiers, but they are not known when a tree is loaded. So
:func:`compile_expression` only *parses* (the binding's ``compile(..., disable_check=True)``):
every syntactically valid expression compiles, syntax errors raise :class:`CelCompileError`.
Evaluation then runs that unchecked program with the blackboard values the expression can
mention, unpacked by :func:`bt.values.to_cel`. Unchecked evaluation has CEL's dynamic semantics
(``x > 0`` works for a double ``x``, which the type checker would reject) and needs no new CEL
environment per expression.

Only the type checker resolves qualified enum constants
(``s.severity == intrinsic_proto.status.ExtendedStatus.Severity.ERROR``); unchecked evaluation
fails on them. When an unchecked evaluation fails, the expression is type-checked once in an
environment that declares the present blackboard keys as ``dyn``, and the checked program is
used from then on for that set of keys. Unknown identifiers and type errors therefore surface as
:class:`CelEvaluationError` when the expression is evaluated. Besides the standard functions
(``getSeconds()``, ``getMilliseconds()``, ``size``, macros, ...) the environment has the
standard extension libraries: strings, math, lists, optional, encoders and ``cel.bind``.

A condition may also arrive parsed, as a ``cel.expr.Expr`` (``cel_expression_proto``).
:func:`compile_parsed` checks its structure (every part has its kind and what that kind needs,
so a malformed tree is refused on load, naming the part) and hands it to the binding as a
``cel.expr.ParsedExpr`` (``Env.deserialize``): it is evaluated as the syntax tree it is, never
turned into text, which matters because expanded macros (``exists``, ``all``, ``map``,
``filter``) arrive as bare comprehensions with no source form. The binding has no type checker
for parsed trees, so the checked fallback above (qualified enum constants) is text-only; a
parsed tree compares enums as numbers.

Cost, measured on the development machine (2 cores, Python 3.11, cel-expr-python 0.1.4): about
7.5 µs per ``evaluate_bool`` of ``counter < 5`` (``counter`` an ``Int64Value``, 50 keys on the
blackboard) or of ``status.title == 'x'`` over a small packed ``ExtendedStatus``, and about
10 µs per ``evaluate_any`` of ``counter + 1``. Of that, the binding's own ``eval`` takes 2.5 µs
and unpacking a value about 1 µs; the binding copies messages, so big messages cost more (about
20 µs for a 5 kB message). Parsing takes about 7 µs (cached afterwards); the first fallback to
the type checker for a new set of keys takes about 0.6 ms and 130 kB for its environment.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Mapping
from typing import Final

from cel_expr_python import cel
from cel_expr_python.ext import (
    ext_bindings,
    ext_encoders,
    ext_lists,
    ext_math,
    ext_optional,
    ext_strings,
)
from executive_pb.cel.expr import syntax_pb2
from executive_pb.intrinsic.executive import behavior_tree_pb2
from google.protobuf import any_pb2, descriptor_pool

from bt import values

__all__ = [
    "CelCompileError",
    "CelError",
    "CelEvaluationError",
    "CelProgram",
    "compile_condition",
    "compile_expression",
    "compile_parsed",
]

# Over-approximates the identifiers an expression can mention (field names and words inside
# string literals match too). That only costs unpacking a value the expression never reads,
# whereas missing a key would make it undefined.
_IDENTIFIER: Final = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_UNDEFINED: Final = re.compile(r'No value with name "([^"]*)" found in Activation')
_STATUS_PREFIX: Final = re.compile(r"^[A-Z_]+: ")
_STATUS_SUFFIX: Final = re.compile(r"\s*\[[A-Z_]+\]$")
_NO_SUCH_FIELD: Final = re.compile(r"no_such_field : (\S+)")
_TRACE_MARKER: Final = "=== Source Location Trace"
_BOOL: Final = cel.Type.BOOL
_ERROR: Final = cel.Type.ERROR
PARSED_LABEL: Final = "cel_expression_proto"
"""What messages call a parsed expression, which has no source text."""
_PARSED_EXPR_URL: Final = "type.googleapis.com/cel.expr.ParsedExpr"


class CelError(Exception):
    """Base class of CEL errors.

    Attributes:
        source: The expression.
        detail: What is wrong, without the expression.
    """

    def __init__(self, message: str, *, source: str = "", detail: str = "") -> None:
        super().__init__(message)
        self.source = source
        self.detail = detail


class CelCompileError(CelError):
    """The expression is not valid CEL syntax."""


class CelEvaluationError(CelError):
    """The expression failed at evaluation (undefined identifier, type error, ...)."""


class CelProgram:
    """A parsed CEL expression, evaluated against blackboards of packed values.

    Attributes:
        source: The expression text.
    """

    __slots__ = ("_checked", "_identifiers", "_label", "_parsed", "_pool", "_unchecked", "source")

    def __init__(
        self,
        source: str,
        pool: descriptor_pool.DescriptorPool,
        *,
        parsed: syntax_pb2.Expr | None = None,
    ) -> None:
        """Parses ``source``; use :func:`compile_expression`, which caches programs.

        With ``parsed`` (use :func:`compile_parsed`), ``source`` is only a label and the
        program is that syntax tree.

        Raises:
            CelCompileError: ``source`` is not valid CEL syntax, or ``parsed`` is malformed.
        """
        self.source = source
        self._pool = pool
        self._parsed = parsed is not None
        self._label = source if self._parsed else repr(source)
        if parsed is not None:
            problem = _malformed(parsed, "expr")
            if problem:
                raise CelCompileError(
                    f"invalid parsed CEL expression: {problem}", source=source, detail=problem
                )
            self._unchecked = _environment(pool).deserialize(_parsed_expr(parsed))
            self._identifiers = frozenset(_identifiers_of(parsed))
        else:
            try:
                self._unchecked = _environment(pool).compile(source, disable_check=True)
            except RuntimeError as error:
                detail = _clean(str(error))
                raise CelCompileError(
                    f"invalid CEL expression {source!r}: {detail}", source=source, detail=detail
                ) from None
            self._identifiers = frozenset(_IDENTIFIER.findall(source))
        # Keys present -> the type-checked program, or None when the checker rejected it.
        self._checked: dict[frozenset[str], cel.Expression | None] = {}

    def __repr__(self) -> str:
        return f"CelProgram({self._label})"

    def evaluate(self, variables: Mapping[str, any_pb2.Any]) -> object:
        """Evaluates the expression with ``variables`` (the blackboard) as identifiers.

        Args:
            variables: Blackboard key -> packed value. Only keys the expression mentions are
                unpacked.

        Returns:
            The result as plain Python (see :func:`bt.values.from_cel`): ``bool``, ``int``,
            :class:`bt.values.Uint`, ``float``, ``str``, ``bytes``, ``None``, ``list``,
            ``dict``, a protobuf message, ``timedelta``, ``datetime`` or a ``cel.Type``.

        Raises:
            CelEvaluationError: Evaluation failed or a value's type cannot be resolved.
        """
        return values.from_cel(self._evaluate(variables)[0])

    def evaluate_bool(self, variables: Mapping[str, any_pb2.Any]) -> bool:
        """Evaluates a condition; like :meth:`evaluate`, but the result must be a ``bool``.

        Raises:
            CelEvaluationError: Evaluation failed or the result is not a ``bool``.
        """
        result, result_type = self._evaluate(variables)
        if result_type != _BOOL:
            detail = f"returned {_type_label(result_type)}, expected bool"
            raise CelEvaluationError(
                f"expression {self._label} {detail}", source=self.source, detail=detail
            )
        return bool(result.value())

    def evaluate_any(self, variables: Mapping[str, any_pb2.Any]) -> any_pb2.Any:
        """Evaluates the expression and packs the result with :func:`bt.values.to_any`.

        Raises:
            CelEvaluationError: Evaluation failed, or the result cannot be packed.
        """
        result = self.evaluate(variables)
        try:
            return values.to_any(result)
        except values.ConversionError as error:
            raise self._error(str(error)) from error

    def _evaluate(self, variables: Mapping[str, any_pb2.Any]) -> tuple[cel.Value, cel.Type]:
        """Returns the result and its CEL type, which is never ``error``."""
        data, unresolved = self._activation(variables)
        keys = frozenset(data)
        checked = self._checked.get(keys)
        try:
            result = (checked or self._unchecked).eval(data=data)
        except RuntimeError as error:  # a parsed tree the runtime cannot plan
            raise self._error(_clean(str(error))) from None
        result_type = result.type()
        if result_type != _ERROR:
            return result, result_type
        if keys not in self._checked and not self._parsed:
            retry = self._check(keys)
            if retry is not None:
                retried = retry.eval(data=data)
                if retried.type() != _ERROR:
                    return retried, retried.type()
        message = result.value()
        undefined = _UNDEFINED.search(message)
        if undefined and undefined.group(1) in unresolved:
            error = unresolved[undefined.group(1)]
            raise self._error(f"blackboard key {undefined.group(1)!r}: {error}") from error
        raise self._error(_describe_failure(message))

    def _activation(
        self, variables: Mapping[str, any_pb2.Any]
    ) -> tuple[dict[str, object], dict[str, values.UnresolvableTypeError]]:
        """Unpacks the values of the keys the expression may mention.

        Returns:
            The activation, and the keys left out because their type is unknown: the expression
            may mention a key without reading it (in a string literal, as a field name).
        """
        data: dict[str, object] = {}
        unresolved: dict[str, values.UnresolvableTypeError] = {}
        for name in self._identifiers:
            packed = variables.get(name)
            if packed is None:
                continue
            try:
                data[name] = values.to_cel(packed, pool=self._pool)
            except values.UnresolvableTypeError as error:
                unresolved[name] = error
        return data, unresolved

    def _check(self, keys: frozenset[str]) -> cel.Expression | None:
        """Type-checks the expression with ``keys`` declared ``dyn``; None if it is rejected."""
        try:
            program = _checked_environment(self._pool, keys).compile(self.source)
        except RuntimeError:
            program = None  # the runtime error of the unchecked program explains it better
        self._checked[keys] = program
        return program

    def _error(self, detail: str) -> CelEvaluationError:
        return CelEvaluationError(
            f"evaluating {self._label} failed: {detail}", source=self.source, detail=detail
        )


def compile_expression(
    source: str, *, pool: descriptor_pool.DescriptorPool | None = None
) -> CelProgram:
    """Parses a CEL expression; the result is cached by ``(source, pool)``.

    Args:
        source: The expression. Identifiers need not be known yet.
        pool: Resolves message types in the expression and in blackboard values;
            ``descriptor_pool.Default()`` when ``None``.

    Raises:
        CelCompileError: ``source`` is not valid CEL syntax; the message quotes the expression
            and points at the error.
    """
    return _compile(source, pool or descriptor_pool.Default())


@functools.lru_cache(maxsize=4096)
def _compile(source: str, pool: descriptor_pool.DescriptorPool) -> CelProgram:
    return CelProgram(source, pool)


def compile_parsed(
    expr: syntax_pb2.Expr, *, pool: descriptor_pool.DescriptorPool | None = None
) -> CelProgram:
    """Prepares a parsed CEL expression; cached by ``(serialized expr, pool)``.

    Evaluates exactly like the text the tree was parsed from (wire contract §5.18).

    Raises:
        CelCompileError: a part of the tree lacks its kind or what its kind needs; the
            message gives the part's path (``expr.call_expr.args[1]``).
    """
    return _compile_parsed(
        expr.SerializeToString(deterministic=True), pool or descriptor_pool.Default()
    )


@functools.lru_cache(maxsize=1024)
def _compile_parsed(serialized: bytes, pool: descriptor_pool.DescriptorPool) -> CelProgram:
    return CelProgram(PARSED_LABEL, pool, parsed=syntax_pb2.Expr.FromString(serialized))


def compile_condition(
    expression: behavior_tree_pb2.BehaviorTree.Condition.BlackboardExpression,
) -> CelProgram:
    """A blackboard condition's program, from its text or its parsed tree (§5.18).

    Raises:
        CelCompileError: the text is not CEL, the tree is malformed, or neither is set.
    """
    kind = expression.WhichOneof("expression_type")
    if kind == "cel_expression_proto":
        return compile_parsed(expression.cel_expression_proto)
    if kind is None:
        detail = "the condition has neither cel_expression nor cel_expression_proto"
        raise CelCompileError(detail, detail=detail)
    return compile_expression(expression.cel_expression)


def _parsed_expr(expr: syntax_pb2.Expr) -> bytes:
    """``expr`` as the binding's serialized form: an Any holding ``ParsedExpr{expr: expr}``."""
    body = expr.SerializeToString()
    # ParsedExpr field 2 (expr), length-delimited; ParsedExpr is not one of our messages.
    parsed = b"\x12" + _varint(len(body)) + body
    return any_pb2.Any(type_url=_PARSED_EXPR_URL, value=parsed).SerializeToString()


def _varint(number: int) -> bytes:
    out = bytearray()
    while True:
        low, number = number & 0x7F, number >> 7
        out.append(low | (0x80 if number else 0))
        if not number:
            return bytes(out)


_NEEDS: Final[dict[str, tuple[str, ...]]] = {
    "select_expr": ("operand", "field"),
    "call_expr": ("function",),
    "comprehension_expr": (
        "iter_var",
        "iter_range",
        "accu_var",
        "accu_init",
        "loop_condition",
        "loop_step",
        "result",
    ),
}


def _malformed(expr: syntax_pb2.Expr, path: str) -> str:
    """What is wrong with the first malformed part of ``expr`` (depth first), or ""."""
    kind = expr.WhichOneof("expr_kind")
    if kind is None:
        return f"{path} has no expression kind"
    part = getattr(expr, kind)
    where = f"{path}.{kind}"
    if kind == "const_expr" and part.WhichOneof("constant_kind") is None:
        return f"{where} has no constant kind"
    if kind == "ident_expr" and not part.name:
        return f"{where} has no name"
    for name in _NEEDS.get(kind, ()):
        present = part.HasField(name) if name in _MESSAGE_FIELDS else bool(getattr(part, name))
        if not present:
            return f"{where} has no {name}"
    if kind == "struct_expr":
        for i, entry in enumerate(part.entries):
            if entry.WhichOneof("key_kind") is None:
                return f"{where}.entries[{i}] has no field_key or map_key"
            if not entry.HasField("value"):
                return f"{where}.entries[{i}] has no value"
    for sub_path, sub in _sub_expressions(expr):
        problem = _malformed(sub, f"{where}.{sub_path}")
        if problem:
            return problem
    return ""


_MESSAGE_FIELDS: Final = frozenset(
    {"operand", "iter_range", "accu_init", "loop_condition", "loop_step", "result"}
)


def _sub_expressions(expr: syntax_pb2.Expr) -> list[tuple[str, syntax_pb2.Expr]]:
    """The direct sub-expressions of ``expr`` with their paths inside its kind."""
    kind = expr.WhichOneof("expr_kind")
    part = getattr(expr, kind) if kind else None
    if kind == "select_expr":
        return [("operand", part.operand)]
    if kind == "call_expr":
        target = [("target", part.target)] if part.HasField("target") else []
        return target + [(f"args[{i}]", arg) for i, arg in enumerate(part.args)]
    if kind == "list_expr":
        return [(f"elements[{i}]", e) for i, e in enumerate(part.elements)]
    if kind == "struct_expr":
        found: list[tuple[str, syntax_pb2.Expr]] = []
        for i, entry in enumerate(part.entries):
            if entry.HasField("map_key"):
                found.append((f"entries[{i}].map_key", entry.map_key))
            found.append((f"entries[{i}].value", entry.value))
        return found
    if kind == "comprehension_expr":
        names = ("iter_range", "accu_init", "loop_condition", "loop_step", "result")
        return [(name, getattr(part, name)) for name in names]
    return []


def _identifiers_of(expr: syntax_pb2.Expr) -> set[str]:
    """Every identifier name in the tree (over-approximates the blackboard keys it reads)."""
    found: set[str] = set()
    stack = [expr]
    while stack:
        current = stack.pop()
        if current.WhichOneof("expr_kind") == "ident_expr":
            found.add(current.ident_expr.name)
        stack.extend(sub for _, sub in _sub_expressions(current))
    return found


def _extensions() -> list[cel.CelExtensionBase]:
    """The standard CEL extension libraries (strings, math, lists, optional, ...)."""
    return [
        ext_strings.ExtStrings(),
        ext_math.ExtMath(),
        ext_lists.ExtLists(),
        ext_optional.ExtOptional(),
        ext_encoders.ExtEncoders(),
        ext_bindings.ExtBindings(),
    ]


@functools.cache
def _environment(pool: descriptor_pool.DescriptorPool) -> cel.Env:
    return cel.NewEnv(pool, extensions=_extensions())


@functools.lru_cache(maxsize=256)
def _checked_environment(pool: descriptor_pool.DescriptorPool, keys: frozenset[str]) -> cel.Env:
    variables = {key: cel.Type.DYN for key in keys}
    return cel.NewEnv(pool, variables=variables, extensions=_extensions())


def _describe_failure(message: str) -> str:
    undefined = _UNDEFINED.search(message)
    if undefined:
        return f"undefined identifier {undefined.group(1)!r} (no such blackboard key)"
    no_such_field = _NO_SUCH_FIELD.search(message)
    if no_such_field:
        return f"no such field {no_such_field.group(1)!r}"
    return _clean(message)


def _clean(message: str) -> str:
    """Strips the binding's status code and C++ source trace from an error message."""
    message = message.split(_TRACE_MARKER, 1)[0].strip()
    message = _STATUS_SUFFIX.sub("", _STATUS_PREFIX.sub("", message))
    return message.replace("ERROR: <input>:", "")


def _type_label(cel_type: cel.Type) -> str:
    """CEL's spelling of a type: ``int``, ``list<dyn>``, or a message's full name."""
    name = cel_type.name()
    return name if "." in name else name.lower()
