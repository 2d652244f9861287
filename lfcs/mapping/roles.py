"""Suggested roles of floor-plan layers, from their names (pure).

A role says what a layer's entities are: ``walls``, ``doors``, ``windows``,
``glass``, ``furniture``, ``annotation`` or ``unknown``.  :func:`role_from_name`
reads CAD naming conventions -- AIA/NCS (``A-WALL``, ``A-DOOR``, ``A-GLAZ``,
``A-FURN``, ``A-ANNO``), BS 1192 / ISO 13567 codes (``A-210 G - Existing
Structure 4``, ``A-325G - Internal Doors 6``, ``A-21----E-``) -- and words in
English, German, French, Spanish, Italian, Dutch and Chinese.
"""

from __future__ import annotations

import re
import unicodedata

__all__ = ["ROLES", "role_from_name", "base_name", "classify_layer", "rule_for_role",
           "STOREY_HEIGHT", "FURNITURE_HEIGHT"]

#: The roles a layer can have.
ROLES = ("walls", "doors", "windows", "glass", "furniture", "annotation", "unknown")

# words (lower case, accents removed) and the role they name, tried in this order
# (annotation, then glass before windows before doors: "A-GLAZ-WIND" is glass, a layer
# of doors and windows is windows); a word matches a whole token, a stem (ending in
# "*") the start of a token or, from four letters, any part of one ("Innenwand",
# "doorswindows"), a CJK word anywhere in the name
_WORDS = {
    "annotation": ("text", "texts", "txt", "texte", "textes", "texto", "textos", "testo", "testi",
                   "tekst", "teksten", "note*", "anno*",
                   "dim", "dims", "dimension*", "cota*", "cotation*", "quota*", "maat*",
                   "bemassung*", "beschrift*", "hatch*", "patt*", "pattern*", "schraffur*",
                   "hachur*", "sombread*", "tratteggi*", "arcering*", "iden", "tag", "tags",
                   "label*", "title*", "name", "names", "nombre*", "nom", "noms", "legend*",
                   "grid*", "axis", "axes", "achse*", "symb*", "defpoints", "vport*",
                   "viewport*", "nplt", "文字", "标注", "尺寸", "填充", "轴线", "文本", "图框",
                   "注释", "图例", "floor", "flooring", "flor", "paving", "ovhd", "overhead",
                   "projection*", "hidden"),
    "glass": ("glass", "glaz*", "glas", "crystal", "cristal*", "verre*", "vidrio*", "vetro*",
              "vetr*", "curtain*", "cwmg", "玻璃", "幕墙"),
    "windows": ("window*", "wind", "wndw", "fenster*", "fenetre*", "ventana*", "finestr*",
                "raam", "ramen", "venster*", "窗"),
    "doors": ("door*", "dr", "tur", "turen", "tuer*", "porte", "portes", "puerta*", "porta",
              "deur*", "门", "門"),
    "furniture": ("furn*", "furniture*", "mobel*", "moebel*", "mobilier*", "mueble*",
                  "mobili*", "mobiliario*", "meubel*", "meubilair*", "equip*", "desk*",
                  "chair*", "table*", "sofa*", "casework", "家具", "桌", "椅"),
    "walls": ("wall*", "wand*", "waende", "mauer*", "mur", "murs", "muro*", "muri", "muur*",
              "partition*", "structure*", "struct*", "strc", "column*", "col", "cols",
              "pillar*", "stutze*", "poteau*", "pilar*", "pilastr*", "colonn*", "kolom*",
              "cloison*", "tabique*", "tramezz*", "wnd", "墙", "墻", "柱", "隔断"),
}

#: Whole names with a role of their own (IFC classes the words do not tell).
_EXACT = {"ifcplate": "glass"}

_CJK = re.compile(r"[\u3000-\u9fff\uf900-\ufaff]")

#: CI/SfB element codes (BS 1192, ISO 13567): the first two digits -> role.
_CODES = {"21": "walls", "22": "walls", "28": "walls", "31": "windows", "32": "doors",
          "82": "furniture", "83": "furniture"}
#: Presentation letters (BS 1192 / ISO 13567) meaning text, dimensions, hatching.
_ANNOTATION_LETTERS = "tdh"

#: Agent letter(s), element code digits, optional presentation letter (``A-325G``, ``A-21----E-``).
_CODE = re.compile(r"^[a-z][a-z0-9]?[-_ ]*(\d{2,4})[-_ ]*([a-z])?(?=[-_ ]|$)")


def base_name(name: str) -> str:
    """The layer name without an xref prefix (``E1-RI-3F$0$A-WALL`` -> ``A-WALL``).

    Also drops ``FILE|`` prefixes of attached xrefs and folds dashes (``—``)
    to ``-``.
    """
    for sep in ("$0$", "|"):
        if sep in name:
            name = name.rsplit(sep, 1)[1]
    return re.sub(r"[\u2010-\u2015\u2212]", "-", name).strip()


def _fold(text: str) -> str:
    text = unicodedata.normalize("NFKD", text.lower())
    return "".join(c for c in text if not unicodedata.combining(c)).replace("ß", "ss")


def _tokens(name: str) -> list[str]:
    """Latin tokens of ``name`` (CamelCase and digits split off)."""
    spaced = re.sub(r"(?<=[a-z])(?=[A-Z])", " ", name)
    return re.findall(r"[a-z]+", _fold(spaced))


def _word_hits(name: str, tokens: list[str]) -> list[str]:
    hits = []
    for role, words in _WORDS.items():
        for word in words:
            if _CJK.match(word):
                found = word in name
            elif word.endswith("*"):
                found = any(t.startswith(word[:-1]) for t in tokens)
            else:
                found = word in tokens
            if found:
                hits.append(role)
                break
    return hits


def _matches(word: str, name: str, tokens: list[str]) -> bool:
    if _CJK.match(word):
        return word in name
    if not word.endswith("*"):
        return word in tokens
    stem = word[:-1]
    return any(t.startswith(stem) or (len(stem) >= 4 and stem in t) for t in tokens)


def _by_code(folded: str) -> str | None:
    match = _CODE.match(folded)
    if match is None:
        return None
    letter = match.group(2)
    if letter is not None and letter in _ANNOTATION_LETTERS:
        return "annotation"
    return _CODES.get(match.group(1)[:2])


def role_from_name(name: str) -> tuple[str, str]:
    """``(role, why)``: the role a layer name suggests and what said so.

    ``why`` is ``"name"`` (a word), ``"code"`` (a BS 1192 / ISO 13567 element
    or presentation code) or ``"none"`` (role ``unknown``).  Annotation words
    win (``A-DOOR-IDEN`` is door tags), then glass, windows (a layer of doors
    and windows, ``doorswindows`` or ``门窗``, is windows: its door symbols
    are found by their geometry), doors, furniture and walls.
    """
    base = base_name(name)
    folded = _fold(base)
    tokens = _tokens(base)
    code = _by_code(folded)
    if code == "annotation":
        return code, "code"
    if folded in _EXACT:
        return _EXACT[folded], "name"
    for role, words in _WORDS.items():
        if any(_matches(w, base, tokens) for w in words):
            return role, "name"
    if code is not None:
        return code, "code"
    return "unknown", "none"


def classify_layer(name: str, inserts: int = 0, door_inserts: int = 0) -> tuple[str, str]:
    """``(role, why)`` of a layer from its name, else from what it holds.

    A layer the name says nothing of (``unknown``) whose block references are
    door symbols (at least half of ``inserts`` are ``door_inserts``: blocks of
    a swing and a leaf) is ``doors`` (``why = "geometry"``).
    """
    role, why = role_from_name(name)
    if role == "unknown" and inserts and 2 * door_inserts >= inserts:
        return "doors", "geometry"
    return role, why


#: Storey height given to walls, windows and glass by :func:`rule_for_role`, metres.
STOREY_HEIGHT = 3.0
#: Height of furniture (desks, tables), metres.
FURNITURE_HEIGHT = 0.75


def rule_for_role(role: str) -> dict:
    """The layer-config settings (``[[layer]]`` keys but ``pattern``) a role suggests.

    Walls full height (0 to :data:`STOREY_HEIGHT`), windows and glass the
    same and transparent, furniture 0 to :data:`FURNITURE_HEIGHT`, doors as
    openings (``role = "doors"``: their symbols are left out at every
    height), annotation left out; unknown: read as drawn (all heights).
    """
    if role not in ROLES:
        raise ValueError(f"unknown role {role!r} (one of {', '.join(ROLES)})")
    full = [0.0, STOREY_HEIGHT]
    return {"walls": {"role": role, "z": full},
            "doors": {"role": role},
            "windows": {"role": role, "z": full, "transparent": True},
            "glass": {"role": role, "z": full, "transparent": True},
            "furniture": {"role": role, "z": [0.0, FURNITURE_HEIGHT]},
            "annotation": {"role": role, "include": False},
            "unknown": {}}[role]
