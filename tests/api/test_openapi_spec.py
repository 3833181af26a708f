"""The checked-in openapi/openapi.json is exactly what the app serves."""

from __future__ import annotations

import json

from openapi.write_spec import SPEC_PATH, current_spec, render


def test_checked_in_spec_matches_the_app() -> None:
    served = render(current_spec())
    checked_in = SPEC_PATH.read_text(encoding="utf-8")
    assert checked_in == served, (
        "openapi/openapi.json is stale: run `.venv/bin/python openapi/write_spec.py` and commit it"
    )


def test_every_v1_operation_declares_its_error_statuses() -> None:
    spec = json.loads(SPEC_PATH.read_text(encoding="utf-8"))
    for path, operations in spec["paths"].items():
        if not path.startswith("/v1/"):
            continue
        for method, operation in operations.items():
            assert method == "post", path
            statuses = set(operation["responses"])
            assert {"200", "400", "413", "415", "422"} <= statuses, (path, statuses)
            for status in ("400", "413", "415", "422"):
                content = operation["responses"][status]["content"]
                assert list(content) == ["application/problem+json"], (path, status)
            body = operation["requestBody"]["content"]["application/json"]["schema"]["$ref"]
            name = body.rsplit("/", 1)[-1]
            assert name in spec["components"]["schemas"], (path, name)


def test_every_model_and_field_documents_itself() -> None:
    """The spec is the product's face: each model, field and operation says what it is."""
    spec = json.loads(SPEC_PATH.read_text(encoding="utf-8"))
    schemas = spec["components"]["schemas"]

    def has_examples(field: dict[str, object]) -> bool:
        if "examples" in field:
            return True
        ref = field.get("$ref")
        return isinstance(ref, str) and "examples" in schemas[ref.rsplit("/", 1)[-1]]

    for name, schema in schemas.items():
        assert schema.get("description"), f"{name} has no description"
        for field_name, field in schema.get("properties", {}).items():
            assert field.get("description"), f"{name}.{field_name} has no description"
            assert has_examples(field), f"{name}.{field_name} has no examples"
    for path, operations in spec["paths"].items():
        for method, operation in operations.items():
            assert operation.get("summary"), (path, method)
            assert operation.get("description"), (path, method)
            if "requestBody" in operation:
                ref = operation["requestBody"]["content"]["application/json"]["schema"]["$ref"]
                assert "examples" in schemas[ref.rsplit("/", 1)[-1]], (path, "request example")


def _nodes(node: object) -> list[dict[str, object]]:
    if isinstance(node, dict):
        return [node] + [found for value in node.values() for found in _nodes(value)]
    if isinstance(node, list):
        return [found for item in node for found in _nodes(item)]
    return []


def test_the_spec_compiles_with_the_common_generators() -> None:
    """Contract v1.1: every number format double (generators otherwise pick float32 or
    decimals), no '*/' in a text (it ends a Go or Java comment), one Rotation component
    referenced everywhere, a servers entry."""
    spec = json.loads(SPEC_PATH.read_text(encoding="utf-8"))
    numbers = [node for node in _nodes(spec) if node.get("type") == "number"]
    assert numbers
    assert [n for n in numbers if n.get("format") != "double"] == []
    texts = [v for node in _nodes(spec) for v in node.values() if isinstance(v, str)]
    assert [text for text in texts if "*/" in text] == []
    assert spec["servers"]
    schemas = spec["components"]["schemas"]
    rotation_ref = {"$ref": "#/components/schemas/Rotation"}
    assert schemas["ComposeRequest"]["properties"]["rotations"]["items"] == rotation_ref
    assert [n for n in _nodes(spec) if "discriminator" in n] == [schemas["Rotation"]]


def test_the_description_is_the_conventions_page() -> None:
    spec = json.loads(SPEC_PATH.read_text(encoding="utf-8"))
    page = (SPEC_PATH.parents[1] / "docs" / "conventions.md").read_text(encoding="utf-8")
    assert spec["info"]["description"] == page
