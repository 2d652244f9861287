"""Layer roles from names (real CAD conventions) and the layer-config rules they suggest."""

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lfcs.mapping.layers import LayerConfig
from lfcs.mapping.roles import ROLES, base_name, classify_layer, role_from_name, rule_for_role

#: Real layer names (from architects' plans, the shared plans and the standards) -> role.
REAL_NAMES = [
    # AIA / NCS
    ("A-WALL", "walls"), ("A-WALL-FULL", "walls"), ("A-DOOR", "doors"), ("A-GLAZ", "glass"),
    ("A-FURN", "furniture"), ("A-ANNO", "annotation"), ("A-ANNO-TEXT", "annotation"),
    ("A-DOOR-IDEN", "annotation"), ("A-WALL-PATT", "annotation"), ("A-FLOR-OVHD", "annotation"),
    # BS 1192 / Uniclass (a UK office's names)
    ("A-210 G - Existing Structure 4", "walls"), ("A-220G - Internal Partitions 5", "walls"),
    ("A-325G - Internal Doors 6", "doors"), ("Furniture 3", "furniture"),
    ("I-000T - General Text 9", "annotation"),
    # ISO 13567 / CI/SfB codes alone
    ("A-21----E-", "walls"), ("A-222---T-", "annotation"), ("A-31----E-", "windows"),
    ("A-32----E-", "doors"), ("A-82----E-", "furniture"),
    # xref-bound and Chinese plans
    ("E1-RI-3F$0$A-WALL", "walls"), ("E1-RI-3F$0$A-DOOR", "doors"), ("A—墙体", "walls"),
    ("A—门窗", "windows"), ("墙", "walls"), ("墙体", "walls"), ("门", "doors"), ("窗", "windows"),
    ("家具", "furniture"), ("文字", "annotation"), ("标注", "annotation"), ("玻璃", "glass"),
    # German, French, Spanish, Italian, Dutch
    ("Wand", "walls"), ("Wände", "walls"), ("Innenwand", "walls"), ("mur", "walls"),
    ("muro", "walls"), ("muur", "walls"), ("Tür", "doors"), ("Türen", "doors"),
    ("porte", "doors"), ("puerta", "doors"), ("porta", "doors"), ("deur", "doors"),
    ("Fenster", "windows"), ("fenêtre", "windows"), ("ventana", "windows"),
    ("finestra", "windows"), ("raam", "windows"), ("Möbel", "furniture"),
    ("mobilier", "furniture"), ("muebles", "furniture"), ("mobili", "furniture"),
    ("meubels", "furniture"), ("text", "annotation"), ("dimension", "annotation"),
    ("hatch", "annotation"), ("Bemaßung", "annotation"), ("cotation", "annotation"),
    # the shared real plans
    ("PUERTA", "doors"), ("wall high", "walls"), ("wall low", "walls"),
    ("doorswindows", "windows"), ("Crystal", "glass"), ("Walls", "walls"),
    ("Columns", "walls"), ("Doors", "doors"), ("Furniture", "furniture"),
    ("Flooring", "annotation"), ("names", "annotation"), ("equipment", "furniture"),
    ("Hatches", "annotation"),
    # IFC classes (the layers of a building model)
    ("IfcWall", "walls"), ("IfcWallStandardCase", "walls"), ("IfcDoor", "doors"),
    ("IfcWindow", "windows"), ("IfcCurtainWall", "glass"), ("IfcPlate", "glass"),
    ("IfcFurnishingElement", "furniture"), ("IfcColumn", "walls"),
]


@pytest.mark.parametrize("name, role", REAL_NAMES)
def test_real_layer_names_get_their_roles(name, role):
    assert role_from_name(name)[0] == role


@pytest.mark.parametrize("name", ["0", "Luft", "Cancel", "topography", "texture", "Ceco.NET 53",
                                  "IfcBuildingElementProxy", ""])
def test_names_that_say_nothing_are_unknown(name):
    assert role_from_name(name) == ("unknown", "none")


def test_why_names_the_convention():
    assert role_from_name("A-WALL")[1] == "name"
    assert role_from_name("A-21----E-")[1] == "code"
    assert role_from_name("I-000T - Site 9")[1] == "code"     # T: the text presentation


def test_base_name_strips_xref_prefixes_and_folds_dashes():
    assert base_name("E1-RI-3F$0$A-WALL") == "A-WALL"
    assert base_name("site.dwg|A-DOOR") == "A-DOOR"
    assert base_name("A—墙体") == "A-墙体"


def test_a_layer_of_door_blocks_is_doors_by_geometry():
    assert classify_layer("Layer 7", inserts=4, door_inserts=3) == ("doors", "geometry")
    assert classify_layer("Layer 7", inserts=4, door_inserts=1) == ("unknown", "none")
    assert classify_layer("A-FURN", inserts=4, door_inserts=4) == ("furniture", "name")


def test_rules_per_role_are_valid_layer_config_rules():
    rules = [{"pattern": role, **rule_for_role(role)} for role in ROLES]
    config = LayerConfig.model_validate({"layer": rules})
    walls, doors, windows, glass, furniture, annotation, unknown = (
        config.settings(r) for r in ROLES)
    assert walls.z == (0.0, 3.0) and not walls.transparent and walls.role == "walls"
    assert doors.role == "doors" and doors.include
    assert windows.transparent and glass.transparent and glass.z == (0.0, 3.0)
    assert furniture.z == (0.0, 0.75)
    assert not annotation.include
    assert unknown.include and unknown.z is None and unknown.role is None
    with pytest.raises(ValueError, match="unknown role"):
        rule_for_role("stairs")


@settings(max_examples=200, deadline=None)
@given(st.sampled_from([name for name, _ in REAL_NAMES]),
       st.text(alphabet=st.characters(blacklist_characters="$|"), max_size=12))
def test_xref_prefixes_and_case_do_not_change_the_role(name, prefix):
    role = role_from_name(name)
    assert role_from_name(f"{prefix}$0${name}") == role
    assert role_from_name(f"{prefix}|{name}") == role
    assert role_from_name(name.upper())[0] == role[0]
    assert role_from_name(name.lower())[0] == role[0]
