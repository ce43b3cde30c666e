#!/usr/bin/env python3
"""Reads the data a page of build/fbview embeds (docs/fbview.md) and prints, per group,
KEY<TAB>VALUE lines: its size, its files, and for its samples how many pixels of the window
have samples of their own, how many take padded values from a neighbour, how many have
neither, and whether every rule holds a value for every window pixel.

usage: page_data.py PAGE.html"""
import base64
import json
import re
import sys
import zlib

DTYPES = {"f32": ("f", 4), "u32": ("I", 4), "i32": ("i", 4), "u16": ("H", 2), "u8": ("B", 1)}


def decode(a):
    """One embedded array: base64, inflate, byte planes back to little-endian elements."""
    import array
    code, size = DTYPES[a["dtype"]]
    raw = zlib.decompress(base64.b64decode(a["z"]))
    n, k = a["n"], a.get("shuffle", 1)
    if len(raw) != n * size:
        raise ValueError(f"array of {n} {a['dtype']} has {len(raw)} bytes")
    if k > 1:
        raw = bytes(raw[j * n + i] for i in range(n) for j in range(k))
    out = array.array(code)
    out.frombytes(raw)
    if sys.byteorder != "little":
        out.byteswap()
    return out


def page_json(path):
    text = open(path, encoding="utf-8").read()
    found = re.findall(r'<script id="fbview-data" type="application/json">(\{.*?)</script>',
                       text, re.S)
    if not found:
        raise ValueError(f"{path}: no fbview data")
    return json.loads(found[-1])


def report(path):
    data = page_json(path)
    lines = [f"groups\t{len(data['groups'])}"]
    for g in data["groups"]:
        name = g["name"]
        lines.append(f"{name}.files\t{len(g['files'])}")
        s = g["samples"]
        if not s:
            lines.append(f"{name}.window_pixels\t0")
            continue
        x0, y0, x1, y1 = s["window"]
        pixels = (x1 - x0) * (y1 - y0)
        first = decode(s["first"])
        nearest = decode(s["nearest"])
        sampled = sum(1 for p in range(pixels) if first[p + 1] > first[p])
        padded = sum(1 for p in range(pixels)
                     if first[p + 1] == first[p] and nearest[2 * p] >= 0)
        lines.append(f"{name}.window_pixels\t{pixels}")
        lines.append(f"{name}.sampled\t{sampled}")
        lines.append(f"{name}.padded\t{padded}")
        lines.append(f"{name}.neither\t{pixels - sampled - padded}")
        lines.append(f"{name}.samples\t{first[pixels]}")
        complete = all(decode(r["values"]).__len__() == pixels * len(r["channels"])
                       for r in s["rules"])
        lines.append(f"{name}.rules\t{' '.join(r['rule'] for r in s['rules'])}")
        lines.append(f"{name}.rules_complete\t{str(complete).lower()}")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    try:
        sys.stdout.write(report(sys.argv[1]))
    except (OSError, ValueError, KeyError) as e:
        print(f"page_data: {e}", file=sys.stderr)
        sys.exit(2)
