from conftest import ROOT

from lfcs.io.schemas import schema_documents


def test_committed_schemas_are_up_to_date():
    for name, text in schema_documents().items():
        path = ROOT / "schemas" / name
        assert path.exists(), f"{path} missing: run `lfcs schema`"
        assert path.read_text("utf-8") == text, f"{path} is stale: run `lfcs schema`"
