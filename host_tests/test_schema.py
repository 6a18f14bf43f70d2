"""The published JSON Schema: editors can validate plant files with it."""
import json

import jsonschema
import pytest
import yaml

from conftest import ROOT
from mptsc_gen.spec import schema

EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))


def test_schema_is_valid_draft_2020_12():
    jsonschema.Draft202012Validator.check_schema(schema())


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_examples_validate_against_the_schema(path):
    jsonschema.validate(yaml.safe_load(path.read_text()), schema())


def test_schema_catches_structural_mistakes_as_an_editor_would():
    data = yaml.safe_load((ROOT / "examples" / "vanderpol.yaml").read_text())
    data["candidates"]["grid"] = "cubic"
    data["horizn"] = 1
    errors = list(jsonschema.Draft202012Validator(schema()).iter_errors(data))
    assert {e.validator for e in errors} >= {"enum", "additionalProperties"}


def test_schema_documents_every_top_level_key():
    props = schema()["properties"]
    for key in ["name", "states", "inputs", "parameters", "dynamics", "sample_time", "horizon", "cost",
                "candidates", "constraints", "codegen", "simulation"]:
        assert key in props
    json.dumps(schema())
