"""Segment lengths measured from a recording's markers, refused when no adult arm could have them.

A recording in the wrong unit (metres read as millimetres, millimetres as centimetres) scales every distance
by a power of ten. The reader's check on the median inter-marker distance catches the gross cases without
knowing the markers; with the marker set we can say more: each segment's markers sit at known places in its
unscaled bone frame, so the ratio of their observed to their nominal distances is that segment's scale, and
scale x the unscaled segment length is the segment length the recording implies. Outside PLAUSIBLE_SCALE of
the unscaled model the error names the file, the segment, the length found and the plausible range.
"""
from __future__ import annotations

import numpy as np

from exomuscle.model.definition import load_skeleton
from exomuscle.recordings.markers import MarkerData, MarkerFileError, UNIT_SCALE

# Scale of a segment relative to the unscaled Holzbaur model (a 50th-percentile adult male) that a human arm can
# have: half (a small child) to twice (far beyond the tallest adults). A unit error is a factor of 10 or more.
PLAUSIBLE_SCALE = (0.5, 2.0)
# Marker pairs closer than this in the marker set say little about the segment's size (placement, skin motion).
MIN_NOMINAL_PAIR_M = 0.02
# The segment whose length each body's markers measure, and the joints whose offsets make that length.
_SEGMENTS = {"clavicle": ("clavicle", ("acromioclavicular",)),
             "humerus": ("humerus", ("elbow",)),
             "ulna": ("forearm", ("radioulnar", "radiocarpal")),
             "radius": ("forearm", ("radioulnar", "radiocarpal"))}


def nominal_lengths() -> dict[str, float]:
    """Unscaled segment lengths (m) from the skeleton: sternoclavicular to acromioclavicular joint (clavicle),
    glenohumeral to elbow (humerus), elbow to wrist (forearm)."""
    joints = {j["name"]: np.asarray(j["location"], float) for j in load_skeleton()["joints"]}
    return {segment: float(np.linalg.norm(sum(joints[j] for j in names)))
            for segment, names in dict(_SEGMENTS.values()).items()}


def segment_scales(data: MarkerData, markerset: dict) -> dict[str, dict]:
    """body -> {"segment", "scale", "markers"}: the least-squares ratio of the observed (median over frames) to
    the nominal distances between the body's markers, for the bodies of _SEGMENTS with a usable pair. Virtual
    markers are left out (they are built from other segments' markers and laboratory offsets)."""
    virtual = set(markerset.get("virtual") or {})
    out = {}
    for body, (segment, _) in _SEGMENTS.items():
        names = [n for n, m in markerset["markers"].items() if m.get("segment") == body and n in data.names
                 and m.get("position") is not None and n not in virtual]
        observed, nominal = [], []
        for a in range(len(names)):
            for b in range(a + 1, len(names)):
                ref = float(np.linalg.norm(np.subtract(markerset["markers"][names[a]]["position"],
                                                       markerset["markers"][names[b]]["position"])))
                d = np.linalg.norm(data.marker(names[a]) - data.marker(names[b]), axis=1)
                if ref >= MIN_NOMINAL_PAIR_M and np.isfinite(d).any():
                    observed.append(float(np.nanmedian(d)))
                    nominal.append(ref)
        if observed:
            obs, ref = np.array(observed), np.array(nominal)
            out[body] = {"segment": segment, "scale": float(obs @ ref / (ref @ ref)), "markers": names}
    return out


def check_segment_lengths(data: MarkerData, markerset: dict) -> dict[str, float]:
    """segment -> length (m) the recording implies; MarkerFileError for the first implausible one, naming the
    file, the segment, its markers, the length found, the plausible range and the unit mix-up it looks like."""
    lengths, nominal = {}, nominal_lengths()
    low, high = PLAUSIBLE_SCALE
    for body, found in segment_scales(data, markerset).items():
        segment, scale = found["segment"], found["scale"]
        length = scale * nominal[segment]
        lengths.setdefault(segment, length)
        if low <= scale <= high:
            continue
        raise MarkerFileError(
            f"{data.source}: implausible {segment} length {length:.4g} m (from the {body} markers "
            f"{', '.join(found['markers'])} of marker set {markerset.get('name', '?')}; plausible: "
            f"{low * nominal[segment]:.3g}-{high * nominal[segment]:.3g} m); {unit_mixup(scale)}")
    return lengths


def unit_mixup(scale: float) -> str:
    """In words, the unit mix-up that scales lengths by `scale` (a file in one unit read as another), if any."""
    words = {"m": "metres", "cm": "centimetres", "mm": "millimetres"}
    for true, read in ((t, r) for t in UNIT_SCALE for r in UNIT_SCALE if t != r):
        factor = UNIT_SCALE[read] / UNIT_SCALE[true]
        if factor / 2.5 <= scale <= factor * 2.5:
            return (f"lengths {max(factor, 1 / factor):g} times too {'small' if factor < 1 else 'large'}: a recording in "
                    f"{words[true]} read as {words[read]}? give its units as {true!r} in the config")
    return "check the recording's unit and the marker set's positions"
