#!/usr/bin/env python3
"""Checks every #include of the source tree against the layer table of docs/architecture.md.

The table (between the include-rules markers) names each layer's folders and the layers it
may include; a layer may always include itself. A file belongs to the layer of the longest
matching folder. An include is resolved by its first path component (an include with no
folder, or one of a folder that is no layer, is the file's own business: a sibling or a
system header). Exits 1 naming each forbidden edge, 0 when there is none.
Usage: include_rules.py SOURCE_DIR      (check the tree)
       include_rules.py --self-test SOURCE_DIR   (the check finds planted forbidden edges)
"""
import pathlib
import re
import sys

SOURCE_SUFFIXES = {".cpp", ".hpp", ".h", ".cc", ".comp", ".glsl"}
SKIPPED_TOP = {".git", "build"}


def read_table(doc):
    text = doc.read_text()
    begin, end = text.find("<!-- include-rules: begin"), text.find("<!-- include-rules: end")
    if begin < 0 or end < 0:
        sys.exit(f"{doc}: no include-rules table")
    layers = {}  # name -> (folders, allowed)
    for line in text[begin:end].splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 3 or cells[0] in ("layer", "") or set(cells[0]) <= {"-"}:
            continue
        folders = re.findall(r"`([^`]+)`", cells[1])
        allowed = {a.strip() for a in cells[2].split(",") if a.strip() not in ("", "—")}
        layers[cells[0]] = (folders, allowed)
    for name, (_, allowed) in layers.items():
        unknown = allowed - set(layers) - {"everything"}
        if unknown:
            sys.exit(f"{doc}: layer {name} may include unknown layers {sorted(unknown)}")
    return layers


def layer_of(path, layers):
    best, best_len = None, -1
    for name, (folders, _) in layers.items():
        for folder in folders:
            if path.startswith(folder) and len(folder) > best_len:
                best, best_len = name, len(folder)
    return best


def includes(path):
    for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
        m = re.match(r'\s*#\s*include\s*([<"])([^>"]+)[>"]', line)
        if m:
            yield number, m.group(1), m.group(2)


def check(root):
    layers = read_table(root / "docs" / "architecture.md")
    top_folders = {f.split("/")[0] for folders, _ in layers.values() for f in folders}
    problems, checked = [], 0
    for path in sorted(root.rglob("*")):
        rel = path.relative_to(root).as_posix()
        if path.suffix not in SOURCE_SUFFIXES or rel.split("/")[0] in SKIPPED_TOP or not path.is_file():
            continue
        own = layer_of(rel, layers)
        if own is None:
            continue
        allowed = layers[own][1]
        for number, kind, target in includes(path):
            if kind == "<" and not target.startswith("longstream/"):
                continue  # a system or library header
            # <longstream/x.hpp> and "longstream/x.hpp" are the public headers.
            target_path = "include/" + target if target.startswith("longstream/") else target
            if target_path.split("/")[0] not in top_folders or "/" not in target_path:
                continue
            other = layer_of(target_path, layers)
            checked += 1
            if other is None or other == own or "everything" in allowed or other in allowed:
                continue
            problems.append(f"{rel}:{number}: {own} must not include {target} ({other})")
    return problems, checked


def self_test(root):
    """A copy of the table and four files: two forbidden edges, two allowed ones."""
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        t = pathlib.Path(tmp)
        (t / "docs").mkdir()
        (t / "docs" / "architecture.md").write_text((root / "docs" / "architecture.md").read_text())
        planted = {
            "graph/ops/x.cpp": '#include "engine/model/y.hpp"\n#include "runtime/z.hpp"\n',
            "engine/eval/x.cpp": '#include "io/formats/npy_file.hpp"\n',
            "python/src/x.cpp": "#include <longstream/session.hpp>\n#include <vector>\n",
        }
        for rel, text in planted.items():
            (t / rel).parent.mkdir(parents=True, exist_ok=True)
            (t / rel).write_text(text)
        problems, checked = check(t)
    expected = ["graph/ops/x.cpp:1:", "engine/eval/x.cpp:1:"]
    ok = checked == 4 and len(problems) == 2 and all(any(p.startswith(e) for p in problems) for e in expected)
    print("\n".join(problems))
    print(f"self-test: {checked} includes checked, {len(problems)} forbidden: {'ok' if ok else 'WRONG'}")
    return 0 if ok else 1


def main():
    if sys.argv[1] == "--self-test":
        return self_test(pathlib.Path(sys.argv[2]).resolve())
    problems, checked = check(pathlib.Path(sys.argv[1]).resolve())
    for p in problems:
        print(p)
    print(f"include rules: {checked} includes between layers checked, {len(problems)} forbidden")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
