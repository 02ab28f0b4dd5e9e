"""Small helpers for writing OpenSim XML: exact numbers and child elements."""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET


def number(x: float) -> str:
    """The shortest text that reads back to the same double (OpenSim parses it with strtod)."""
    x = float(x)
    if not math.isfinite(x):
        raise ValueError(f"OpenSim XML needs finite numbers, got {x!r}")
    return repr(x + 0.0)  # + 0.0 turns -0.0 into 0.0


def vec(values) -> str:
    return " ".join(number(v) for v in values)


def sub(parent: ET.Element, tag: str, text: str | None = None, **attrib: str) -> ET.Element:
    el = ET.SubElement(parent, tag, attrib)
    if text is not None:
        el.text = text
    return el
