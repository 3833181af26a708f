"""docs/endpoints.md's tables are the served API: every operation, field, default and type.

The tables of its "Requests and answers" section are read as written: a row
per operation (`POST /v1/...`), a field named `name`, `name`? when it may be
left out, `name`? = `default` where it has a default, and parentheses for
notes, which are not read. They are compared with the served spec
(``app.openapi()``) and with the request models, whose defaults the spec
states only in words:

- the operations table has a row for each operation of the spec, and for
  nothing else;
- a JSON operation's row names exactly its request's fields (required ones
  unmarked, the others marked ?, each default as the model has it) and its
  answer's members, and says `.npy` in its answer exactly where the
  operation answers one when ``Accept`` asks (tried on the app);
- a binary form's row (``<path>/npy``) names exactly its header parameters,
  takes a `.npy` body, answers as its JSON operation, and says `.npy` in its
  answer where that one does;
- every rotation ``type`` of the spec has a row with its object's fields and
  its answer's members; every field of ``output`` a row with its default;
  every other object within a request (``output.euler``, the algebra's
  quaternions, ...) a row with its fields;
- ``convention``, whose default the section states once, is taken by the
  operations under /v1/rotations/ and by no other, as it says.
"""

from __future__ import annotations

import json
import re
import typing
from collections.abc import Iterator
from dataclasses import dataclass
from functools import cache
from typing import Any

import pytest
from fastapi.testclient import TestClient
from pydantic import BaseModel
from pydantic.fields import FieldInfo

from service.api.endpoint import BINARY_FORM_SUFFIX, Operation
from service.api.representations import BY_MODEL, REGISTRY, Representation, RotationResult
from service.api.schemas.rotations import OutputSpec
from service.app import OPERATIONS, app
from tests.docs import pages

PAGE = pages.DOCS / "endpoints.md"
SECTION = "## Requests and answers"
# The tables of the section, by the first cell of their header row.
OPERATIONS_TABLE = "operation"
TYPES_TABLE = "`type`"
OUTPUT_TABLE = "field"
OBJECTS_TABLE = "object"
OPERATION = re.compile(r"`(GET|POST) (/\S*)`")
FIELD = re.compile(r"`([A-Za-z_][\w\-]*)`(\?)?(?:\s*=\s*`([^`]*)`)?")
NOTE = re.compile(r"\([^()]*\)")
TABLE = re.compile(r"(?:^\|.*\|[ \t]*\n)+", re.MULTILINE)
NPY = "application/x-npy"

GET_PATHS = [path for path, item in app.openapi()["paths"].items() if "get" in item]
JSON_OPERATIONS = [operation for operation in OPERATIONS if not operation.binary_only]
BINARY_FORMS = [operation for operation in OPERATIONS if operation.binary_only]


def name_of(operation: Operation) -> str:
    return operation.name


# -- the page ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Documented:
    """How a cell names a field: marked ? (may be left out), with its default or none."""

    optional: bool
    default: str | None


def without_notes(text: str) -> str:
    """The text without its parentheses (innermost first, so that links inside go too)."""
    while NOTE.search(text):
        text = NOTE.sub("", text)
    return text


def fields(cell: str) -> dict[str, Documented]:
    """The fields a cell names outside its notes, each once."""
    found: dict[str, Documented] = {}
    for name, mark, default in FIELD.findall(without_notes(cell)):
        assert name not in found, f"{name} named twice in {cell!r}"
        found[name] = Documented(bool(mark), default or None)
    return found


@cache
def section() -> str:
    return pages.section(pages.read(PAGE), SECTION)


@cache
def tables() -> dict[str, list[list[str]]]:
    """The section's tables, by the first cell of their header row: their rows of cells."""
    found: dict[str, list[list[str]]] = {}
    for block in TABLE.findall(section()):
        lines = block.splitlines()
        rows = [[cell.strip() for cell in line.strip()[1:-1].split("|")] for line in lines]
        header, rule, *body = rows
        assert set("".join(rule)) <= set("-: "), f"not a table: {block}"
        assert header[0] not in found, f"two tables headed {header[0]!r}"
        found[header[0]] = body
    return found


@cache
def shared_defaults() -> dict[str, str]:
    """The defaults the section's text states outside its tables (`convention`? = ...)."""
    prose = without_notes(TABLE.sub("", section()))
    return {name: default for name, _, default in FIELD.findall(prose) if default}


@cache
def operation_rows() -> dict[str, list[str]]:
    """The operations table's rows, by "METHOD path"."""
    rows: dict[str, list[str]] = {}
    for row in tables()[OPERATIONS_TABLE]:
        match = OPERATION.fullmatch(row[0])
        assert match is not None, f"the first cell is not `METHOD /path`: {row[0]}"
        key = f"{match[1]} {match[2]}"
        assert key not in rows, f"two rows for {key}"
        rows[key] = row
    return rows


def row_of(key: str) -> list[str]:
    row = operation_rows().get(key)
    assert row is not None, f"docs/endpoints.md has no row for {key}"
    return row


def names_in(cell: str) -> list[str]:
    """Every field a cell names, notes included."""
    return [name for name, _, _ in FIELD.findall(cell)]


def rows_by_field(table: str) -> dict[str, list[str]]:
    """The rows of a table whose first cell is one field, by its name."""
    rows: dict[str, list[str]] = {}
    for row in tables()[table]:
        names = list(fields(row[0]))
        assert len(names) == 1, f"the first cell names one field: {row[0]}"
        rows[names[0]] = row
    return rows


# -- the code ------------------------------------------------------------------------------


@cache
def spec() -> dict[str, Any]:
    return app.openapi()


def resolved(schema: dict[str, Any]) -> dict[str, Any]:
    reference = schema.get("$ref")
    if reference is None:
        return schema
    return spec()["components"]["schemas"][reference.rsplit("/", 1)[1]]  # type: ignore[no-any-return]


def spec_operation(method: str, path: str) -> dict[str, Any]:
    return spec()["paths"][path][method.lower()]  # type: ignore[no-any-return]


def answer_schema(method: str, path: str) -> dict[str, Any]:
    content = spec_operation(method, path)["responses"]["200"]["content"]
    return resolved(content["application/json"]["schema"])


class Absent:
    """What a field left out means when it has no value to document (None: not given)."""


REQUIRED, NOT_GIVEN, AN_OBJECT = Absent(), Absent(), Absent()


def default_of(field: FieldInfo) -> Any:
    """The field's default as JSON text, or what its absence means."""
    if field.is_required():
        return REQUIRED
    default = field.get_default(call_default_factory=True)
    if default is None:
        return NOT_GIVEN
    if isinstance(default, BaseModel):
        return AN_OBJECT  # its fields are documented in a table of their own
    return json.dumps(default)


def problems(cell: str, model: type[BaseModel], leave_out: tuple[str, ...] = ()) -> list[str]:
    """How a cell's fields differ from the model's: names, marks and defaults."""
    documented = fields(cell)
    expected = {name: field for name, field in model.model_fields.items() if name not in leave_out}
    found = []
    if set(documented) != set(expected):
        missing, extra = set(expected) - set(documented), set(documented) - set(expected)
        found.append(f"{model.__name__}: missing {sorted(missing)}, not fields {sorted(extra)}")
    for name in set(documented) & set(expected):
        given, default = documented[name], default_of(expected[name])
        if default is REQUIRED and given.optional:
            found.append(f"{name} is required: no ?")
        elif default is NOT_GIVEN and given.default is not None:
            found.append(f"{name} has no default, not {given.default}")
        elif default is AN_OBJECT and not given.optional:
            found.append(f"{name} may be left out: mark it ?")
        elif isinstance(default, str):
            stated = given.default or shared_defaults().get(name)
            if not given.optional or stated != default:
                found.append(f"{name}? = `{default}`, not {'?' if given.optional else ''}{stated}")
    return found


def models_in(annotation: Any) -> list[type[BaseModel]]:
    """The models an annotation holds: itself, or in its union, list, alias or Annotated."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    found = [model for argument in typing.get_args(annotation) for model in models_in(argument)]
    alias = getattr(annotation, "__value__", None)  # a TypeAliasType
    return found + (models_in(alias) if alias is not None else [])


def nested_models(model: type[BaseModel], path: str = "") -> Iterator[tuple[str, type[BaseModel]]]:
    """(dotted path, model) of each object within a request but its rotations."""
    for name, field in model.model_fields.items():
        for inner in models_in(field.annotation):
            if inner not in BY_MODEL:  # a rotation: the types table
                yield f"{path}{name}", inner
                yield from nested_models(inner, f"{path}{name}.")


@cache
def client() -> TestClient:
    return TestClient(app)


@cache
def answers_npy(path: str) -> bool:
    """Whether the operation answers a .npy where Accept asks: its spec example, with one
    representation asked for where it has an output, sent with Accept: application/x-npy."""
    body = spec_operation("POST", path)["requestBody"]["content"]["application/json"]["schema"]
    request = dict(resolved(body)["examples"][0])
    output = resolved(body)["properties"].get("output")
    if output is not None and "include" in resolved(output)["properties"]:
        request["output"] = {"include": ["quaternion"]}
    response = client().post(path, json=request, headers={"Accept": NPY})
    assert response.status_code in (200, 406), (path, response.text)
    return bool(response.status_code == 200 and response.headers["content-type"] == NPY)


# -- the tests -----------------------------------------------------------------------------


def test_every_operation_of_the_spec_has_a_row() -> None:
    paths = spec()["paths"].items()
    served = {f"{method.upper()} {path}" for path, item in paths for method in item}
    documented = set(operation_rows())
    assert sorted(served - documented) == [], "operations missing from docs/endpoints.md"
    assert sorted(documented - served) == [], "rows that are no operation of the spec"


@pytest.mark.parametrize("operation", JSON_OPERATIONS, ids=name_of)
def test_a_json_operation_names_its_fields_defaults_and_answer(operation: Operation) -> None:
    _, request, answer = row_of(f"POST {operation.path}")
    body = spec_operation("POST", operation.path)["requestBody"]["content"]["application/json"]
    assert set(resolved(body["schema"])["properties"]) == set(operation.request.model_fields)
    assert problems(request, operation.request) == []
    assert set(fields(answer)) == set(answer_schema("POST", operation.path)["properties"])
    npy_answer = operation.binary is not None and answers_npy(operation.path)
    assert (".npy" in answer) == npy_answer, "a .npy answer is said where there is one"


@pytest.mark.parametrize("operation", BINARY_FORMS, ids=name_of)
def test_a_binary_form_names_its_headers_and_answers_as_its_operation(
    operation: Operation,
) -> None:
    _, request, answer = row_of(f"POST {operation.path}")
    json_path = operation.path.removesuffix(BINARY_FORM_SUFFIX)
    parameters = spec_operation("POST", operation.path)["parameters"]
    headers = {parameter["name"]: not parameter["required"] for parameter in parameters}
    assert {name: given.optional for name, given in fields(request).items()} == headers
    assert ".npy" in request
    assert f"as `POST {json_path}`" in answer
    assert (".npy" in answer) == answers_npy(json_path), "a .npy answer is said where there is one"


@pytest.mark.parametrize("path", GET_PATHS)
def test_a_get_operation_names_its_answer(path: str) -> None:
    _, request, answer = row_of(f"GET {path}")
    assert fields(request) == {}
    assert set(fields(answer)) == set(answer_schema("GET", path)["properties"])


def test_every_rotation_type_has_a_row() -> None:
    union = spec()["components"]["schemas"]["Rotation"]["discriminator"]["mapping"]
    assert sorted(rows_by_field(TYPES_TABLE)) == sorted(union)
    # The answer's rotation: a member per type, degrees and axes (said in the section's text).
    assert set(RotationResult.model_fields) == {*union, "degrees", "axes"}
    assert "and `degrees`" in section()
    assert "says the one it is written in, as\n`axes`" in section()


@pytest.mark.parametrize("representation", REGISTRY, ids=lambda rep: rep.tag)
def test_a_rotation_type_names_its_fields_defaults_and_answer(
    representation: Representation,
) -> None:
    _, request, answer = rows_by_field(TYPES_TABLE)[representation.tag]
    schema = spec()["components"]["schemas"][representation.model.__name__]
    assert set(schema["properties"]) == set(representation.model.model_fields)
    assert problems(request, representation.model, leave_out=("type",)) == []
    output = representation.output_model
    is_object = isinstance(output, type) and issubclass(output, BaseModel)
    assert set(fields(answer)) == set(output.model_fields if is_object else ())


def test_every_output_field_has_a_row_with_its_default() -> None:
    rows = rows_by_field(OUTPUT_TABLE)
    assert set(spec()["components"]["schemas"]["OutputSpec"]["properties"]) == set(rows)
    assert set(OutputSpec.model_fields) == set(rows)
    for name, field in OutputSpec.model_fields.items():
        default = default_of(field)
        if isinstance(default, str):
            assert rows[name][1] == f"`{default}`", name
        else:
            assert default is NOT_GIVEN and rows[name][1].startswith("none"), name


def request_objects() -> list[tuple[str, type[BaseModel]]]:
    """(path, model) of every object within a request but ``output`` (its own table)."""
    found = {pair for operation in JSON_OPERATIONS for pair in nested_models(operation.request)}
    found -= {("output", OutputSpec)}
    return sorted(found, key=lambda pair: (pair[0], pair[1].__name__))


OBJECTS = request_objects()


@pytest.mark.parametrize(("path", "model"), OBJECTS, ids=[f"{p}-{m.__name__}" for p, m in OBJECTS])
def test_every_object_within_a_request_has_its_fields(path: str, model: type[BaseModel]) -> None:
    if path.startswith("output."):  # output.euler: the third cell of its output row
        assert problems(rows_by_field(OUTPUT_TABLE)[path.removeprefix("output.")][2], model) == []
        return
    rows = [row for row in tables()[OBJECTS_TABLE] if path in names_in(row[0])]
    assert rows, f"no row of the objects table names `{path}`"
    found = [problems(row[1], model) for row in rows]
    assert [] in found, found


def test_convention_is_taken_by_the_rotation_operations_alone() -> None:
    takers = {op.path for op in JSON_OPERATIONS if "convention" in op.request.model_fields}
    rotations = {op.path for op in JSON_OPERATIONS if op.path.startswith("/v1/rotations/")}
    assert takers == rotations
    assert "is taken by every operation under `/v1/rotations/`, and by no other" in " ".join(
        section().split()
    )
    assert "convention" in shared_defaults()
