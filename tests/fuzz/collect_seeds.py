#!/usr/bin/env python3
"""Seed corpora of the fuzz targets (docs/reliability.md "Fuzzing"), gathered at run time from
the project's scenes, tests and goldens and from ../shared/mi-corpus and ../shared/samples, so
the repository holds no copies. Usage: collect_seeds.py SOURCE_DIR OUT_DIR [SHARED_DIR]
(default SOURCE_DIR/../shared); writes
OUT_DIR/<target>/<name> for every target, each file in the target's input form."""
import hashlib
import pathlib
import re
import sys

MAX_SEED = 128 * 1024  # bigger files slow every execution more than they add coverage
# Must match kSubjects of shader_params_fuzz.cpp: the selector byte is the index.
SHADERS = ["depth_fade", "glow", "dof", "motion_blur", "motion_vectors", "label_matte",
           "contour", "filter", "exposure_gamma"]
FILE_MARK = b"#%file "
INCLUDE = re.compile(rb'^\$include\s+["<]([^">\n]+)[">]', re.M)
SHADER_CALL = re.compile(rb'output\s+"[^"\n]*"\s+"(\w+)"\s*(\((?:[^()]|\([^()]*\))*\))')


def files(roots, suffixes):
    for root in roots:
        if root.is_dir():
            for p in sorted(root.rglob("*")):
                if p.is_file() and p.suffix.lower() in suffixes and p.stat().st_size <= MAX_SEED:
                    yield p


def save(out, target, data):
    d = out / target
    d.mkdir(parents=True, exist_ok=True)
    (d / hashlib.sha1(data).hexdigest()).write_bytes(data)


def with_includes(scene, depth=0, seen=None):
    """The scene, then each file it includes (found beside it) after a "#%file NAME" line."""
    seen = set() if seen is None else seen
    text = scene.read_bytes()
    if depth > 4:
        return text, []
    parts = []
    for name in INCLUDE.findall(text):
        inc = scene.parent / name.decode(errors="replace")
        if inc.is_file() and name not in seen:
            seen.add(name)
            body, more = with_includes(inc, depth + 1, seen)
            parts.append(FILE_MARK + name + b"\n" + body)
            parts.extend(more)
    return text, parts


def main():
    src, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
    shared = pathlib.Path(sys.argv[3]) if len(sys.argv) > 3 else src.parent / "shared"
    scene_roots = [src / "scenes", src / "tests", shared / "mi-corpus"]
    for scene in files(scene_roots, {".mi"}):
        text, parts = with_includes(scene)
        save(out, "mi", b"\n".join([text] + parts) if parts else text)
        for shader, params in SHADER_CALL.findall(text):
            name = shader.decode()
            index = SHADERS.index(name) if name in SHADERS else len(SHADERS)
            save(out, "shader_params", bytes([index]) + params)
    for mesh in files([src / "scenes", src / "tests", shared], {".obj"}):
        save(out, "obj", mesh.read_bytes())
    image_roots = [src / "tests", shared / "samples"]
    mi_kinds = {".ct", ".st", ".vt", ".wt", ".zt", ".nt", ".mt", ".tt", ".bit", ".ht"}
    for image in files(image_roots, mi_kinds):
        save(out, "mi_header", image.read_bytes())
    ours = {".rla", ".rlb", ".pic", ".zpic", ".pix", ".rgb", ".sgi", ".iff", ".qntpal",
            ".qntntsc", ".map"} | mi_kinds
    for image in files(image_roots, ours):
        save(out, "image", b"\0" + image.read_bytes())
    # samples: no samples file is kept in the repository but the committed seeds
    # (tests/fuzz/regressions/samples), which every run adds itself.
    for target in ["mi", "shader_params", "obj", "image", "mi_header", "samples"]:
        n = len(list((out / target).glob("*"))) if (out / target).is_dir() else 0
        print(f"seeds {target}: {n}")


if __name__ == "__main__":
    main()
