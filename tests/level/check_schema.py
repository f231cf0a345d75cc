#!/usr/bin/env python3
"""Check content/schema/level.schema.json with a real JSON Schema validator (python jsonschema):
the schema is valid draft 2020-12, every good level and the full example in docs/level-format.md
validate, and every broken level that is wrong in a way a schema can express is rejected.
Exit 77 (ctest: skipped) when jsonschema is not installed.

usage: check_schema.py SCHEMA CONTENT_LEVELS_DIR GOOD_DIR BAD_DIR LEVEL_FORMAT_MD
"""
import glob
import json
import math
import os
import re
import sys

try:
    import jsonschema
except ImportError:
    print("SKIP: python3 jsonschema is not installed (python3 -m pip install jsonschema); schema not checked")
    sys.exit(77)

# Broken levels whose fault lies beyond a schema: names that must exist, geometry, values that
# depend on other values (index ranges, counts), the loader's own limits. Everything else in bad/
# must be rejected by the schema (or be invalid JSON).
NEEDS_THE_LOADER = {
    "unknown_polytope_in_door.json", "unknown_material.json", "facet_out_of_range.json",
    "facet_vertex_out_of_range.json", "map_not_bijection.json", "map_out_of_range.json",
    "mesh_index_out_of_range.json", "mesh_file_missing.json", "mesh_file_outside_room.json",
    "duplicate_polytope_name.json", "patches_not_congruent.json", "door_reversed_winding.json",
    "patch_vertex_counts_differ.json", "patch_off_facet.json", "patch_outside_facet.json",
    "patch_not_convex.json", "polytope_not_convex.json", "sphere_outside_room.json",
    "box_object_outside_room.json", "light_outside_room.json", "camera_outside_room.json",
    "pose_not_orthonormal.json", "poses_disagree_with_doors.json", "sky_file_missing.json",
}


def strict_load(path):
    """JSON as the loader reads it: no NaN/Infinity, no overflow to inf, no duplicate keys."""
    def no_constant(name):
        raise ValueError(f"non-finite literal {name}")

    def finite_float(text):
        v = float(text)
        if not math.isfinite(v):
            raise ValueError(f"number {text} overflows a double")
        return v

    def no_dupes(pairs):
        seen = {}
        for k, v in pairs:
            if k in seen:
                raise ValueError(f"duplicate key {k!r}")
            seen[k] = v
        return seen

    with open(path, encoding="utf-8") as f:
        return json.loads(f.read(), parse_constant=no_constant, parse_float=finite_float,
                          object_pairs_hook=no_dupes)


def errors_of(validator, doc):
    return sorted(validator.iter_errors(doc), key=lambda e: list(e.absolute_path))


def fmt(err):
    path = "$" + "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in err.absolute_path)
    return f"{path}: {err.message[:200]}"


def main():
    if len(sys.argv) != 6:
        print(__doc__)
        return 2
    schema_path, content_dir, good_dir, bad_dir, doc_md = sys.argv[1:]
    with open(schema_path, encoding="utf-8") as f:
        schema = json.load(f)
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    try:
        from importlib.metadata import version
        jv = version("jsonschema")
    except Exception:  # an unusual install: the version is only informative
        jv = "?"
    print(f"schema {schema_path}: valid draft 2020-12 (jsonschema {jv})")
    failures = 0

    goods = sorted(glob.glob(os.path.join(good_dir, "*.json")))
    if os.path.isdir(content_dir):
        goods += sorted(glob.glob(os.path.join(content_dir, "*.json")))
    else:
        print(f"  (no {content_dir}: content levels skipped)")
    for path in goods:
        doc = strict_load(path)
        fmt_name = doc.get("format", "") if isinstance(doc, dict) else ""
        if fmt_name.startswith("foldspace-") and not fmt_name.startswith("foldspace-level/"):
            print(f"  skip {path} (a {fmt_name} file, not a level)")
            continue
        errs = errors_of(validator, doc)
        print(f"  {'ok  ' if not errs else 'FAIL'} {path}")
        for e in errs[:10]:
            print(f"       {fmt(e)}")
        failures += bool(errs)

    # The full example of the format description must itself be a valid level.
    with open(doc_md, encoding="utf-8") as f:
        md = f.read()
    examples = [b for b in re.findall(r"```json\n(.*?)```", md, re.S) if '"format"' in b]
    if not examples:
        print(f"  FAIL {doc_md}: no ```json block with a full level")
        failures += 1
    for i, block in enumerate(examples):
        errs = errors_of(validator, json.loads(block))
        print(f"  {'ok  ' if not errs else 'FAIL'} {doc_md} example {i + 1}")
        for e in errs[:10]:
            print(f"       {fmt(e)}")
        failures += bool(errs)

    print("broken levels:")
    for path in sorted(glob.glob(os.path.join(bad_dir, "*.json"))):
        name = os.path.basename(path)
        try:
            doc = strict_load(path)
        except (ValueError, json.JSONDecodeError) as exc:
            print(f"  ok   {name}: not JSON the loader accepts ({str(exc)[:80]})")
            continue
        errs = errors_of(validator, doc)
        if name in NEEDS_THE_LOADER:
            note = "schema rejects it too" if errs else "valid by the schema, the loader catches it"
            print(f"  ok   {name}: {note}")
        elif errs:
            print(f"  ok   {name}: rejected at {fmt(errs[0])[:150]}")
        else:
            print(f"  FAIL {name}: the schema accepts a broken level")
            failures += 1
    if failures:
        print(f"{failures} failure(s)")
        return 1
    print("all good")
    return 0


if __name__ == "__main__":
    sys.exit(main())
