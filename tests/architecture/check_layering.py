#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
"""The module layering check: what the code includes agrees with what CMake declares, and
docs/architecture.md draws the graph CMake declares.

Usage: check_layering.py [--root REPO] [--self-test]

Declarations read:
- the module order: the `foreach(module ...)` list in src/CMakeLists.txt;
- each module's `sphocc_module(NAME SOURCES ... HEADERS ... INTERNAL_HEADERS ... DEPS ...
  PRIVATE_DEPS ...)` in src/sphocc/NAME/CMakeLists.txt (`${VAR}` is expanded from a `set(VAR ...)`
  in the same file); the cli's `set(CLI_SOURCES ...)` and `set(CLI_DEPS ...)` in
  src/sphocc/cli/CMakeLists.txt. A dependency `sphocc_X` is an edge to module X; anything else
  (TBB::tbb, embree, ...) is an outside library and ignored here.

Rules, each failure named by file:line:
 1. Every folder under src/sphocc/ is in the module order, and every module in it has a folder
    with a declaration.
 2. Every source (.cpp .cc .c) in a module folder, sub-folders included, is listed in SOURCES
    (CLI_SOURCES for the cli); every header (.h .hpp .inl) in HEADERS or INTERNAL_HEADERS. The
    cli has no HEADERS: its headers are all private and need no list. Every listed file exists.
 3. In src/sphocc/, every project include is `#include <sphocc/M/file>`, never a quoted one.
 4. The included file exists (src/sphocc/M/file).
 5. M is the including module itself or one of its declared dependencies (DEPS or
    PRIVATE_DEPS). A public header (HEADERS) may include only its own module and DEPS: what it
    includes is installed with it and must reach the consumer.
 6. A public header includes no INTERNAL_HEADERS header of any module, and no module includes
    another module's INTERNAL_HEADERS header.
 7. Every declared module dependency is included by at least one file of the module (the graph
    has no stale edges).
 8. The module graph has no cycle, and every edge points to a module earlier in the module order.
 9. No file outside src/sphocc/exact/ (in src/, tests/, bench/, fuzz/, examples/) includes an
    Embree header (`embree3/` or `embree4/`).
10. docs/architecture.md: the ```mermaid block's `A --> B` edges (A depends on B) are exactly the
    transitive reduction of the declared graph (every declared edge not implied by a longer
    path), and the module table (header `| module | depends on | contract |`) lists every module
    once, in the module order, with exactly its declared dependencies in backticks ("none" or a
    dash when it has none).
11. README.md's "## Modules" table lists the same modules, in the same order, with the same
    contract text as docs/architecture.md's table.
12. No file of src/sphocc/ outside src/sphocc/simd/ includes an x86 intrinsics header
    (immintrin.h, x86intrin.h, ...) or calls an intrinsic (`_mm*_`, `_pdep`, `_pext`,
    `__builtin_ia32`), except src/sphocc/core/timer.h, which reads the time-stamp counter (a
    clock, not a vector operation; core may depend on no other module).

--self-test copies the files the check reads to a temporary folder, checks that the copy passes,
then plants one fault of each kind in it, one at a time (undone after each), and checks that each
is reported.
"""

import os
import re
import shutil
import sys

from check_common import append, main, read, replace

SOURCE_EXT = (".cpp", ".cc", ".c")
HEADER_EXT = (".h", ".hpp", ".inl")
KEYWORDS = ("SOURCES", "HEADERS", "INTERNAL_HEADERS", "DEPS", "PRIVATE_DEPS")
INCLUDE_RE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')
EMBREE_RE = re.compile(r"^embree[34]/")
INTRINSIC_HEADER_RE = re.compile(r"^[a-z0-9]*intrin\.h$")
INTRINSIC_CALL_RE = re.compile(r"\b(_mm(256|512)?_[a-z0-9_]+|_(pdep|pext)_u(32|64)|__builtin_ia32_\w+)\s*\(")
INTRINSICS_ALLOWED = ("src/sphocc/simd/", "src/sphocc/core/timer.h")
SCAN_FOR_EMBREE = ("src", "tests", "bench", "fuzz", "examples")


class Module:
    def __init__(self, name, cmake):
        self.name = name
        self.cmake = cmake  # path of the declaring CMakeLists.txt, repo-relative
        self.lists = {k: [] for k in KEYWORDS}

    def deps(self, keys=("DEPS", "PRIVATE_DEPS")):
        out = []
        for k in keys:
            for d in self.lists[k]:
                if d.startswith("sphocc_") and d[len("sphocc_"):] not in out:
                    out.append(d[len("sphocc_"):])
        return out


def strip_cmake_comments(text):
    return "\n".join(line.split("#", 1)[0] for line in text.split("\n"))


def cmake_calls(text, command):
    """Yields (line, [args]) for every call `command(...)` in CMake text (comments stripped)."""
    clean = strip_cmake_comments(text)
    for m in re.finditer(r"\b" + re.escape(command) + r"\s*\(", clean, re.IGNORECASE):
        depth, i = 1, m.end()
        while i < len(clean) and depth:
            depth += {"(": 1, ")": -1}.get(clean[i], 0)
            i += 1
        line = clean.count("\n", 0, m.start()) + 1
        yield line, clean[m.end():i - 1].split()


def cmake_sets(text):
    return {args[0]: args[1:] for _, args in cmake_calls(text, "set") if args}


def expand(args, sets):
    out = []
    for a in args:
        m = re.fullmatch(r"\$\{(\w+)\}", a)
        out.extend(sets.get(m.group(1), []) if m else [a])
    return out


class Checker:
    def __init__(self, root):
        self.root = root
        self.errors = []
        self.order = []
        self.modules = {}

    def fail(self, where, message):
        self.errors.append(f"{where}: {message}")

    def rel(self, path):
        return os.path.relpath(path, self.root).replace(os.sep, "/")

    # --- declarations ---------------------------------------------------------------------
    def read_declarations(self):
        top = os.path.join(self.root, "src", "CMakeLists.txt")
        for line, args in cmake_calls(read(top), "foreach"):
            if args and args[0] == "module":
                self.order = args[1:]
        if not self.order:
            self.fail("src/CMakeLists.txt", "no `foreach(module ...)` list of modules")
        base = os.path.join(self.root, "src", "sphocc")
        folders = sorted(d for d in os.listdir(base) if os.path.isdir(os.path.join(base, d)))
        for d in folders:
            if d not in self.order:
                self.fail(f"src/sphocc/{d}", "folder is not in src/CMakeLists.txt's module list")
        for name in self.order:
            cm = os.path.join(base, name, "CMakeLists.txt")
            if not os.path.isfile(cm):
                self.fail("src/CMakeLists.txt", f"module {name} has no src/sphocc/{name}/CMakeLists.txt")
                continue
            text = read(cm)
            sets = cmake_sets(text)
            mod = Module(name, self.rel(cm))
            if name == "cli":
                mod.lists["SOURCES"] = expand(sets.get("CLI_SOURCES", []), sets)
                mod.lists["PRIVATE_DEPS"] = expand(sets.get("CLI_DEPS", []), sets)
                if not mod.lists["SOURCES"]:
                    self.fail(mod.cmake, "no set(CLI_SOURCES ...)")
            else:
                calls = list(cmake_calls(text, "sphocc_module"))
                if len(calls) != 1 or not calls[0][1] or calls[0][1][0] != name:
                    self.fail(mod.cmake, f"expected one sphocc_module({name} ...)")
                    continue
                key = None
                for a in expand(calls[0][1][1:], sets):
                    if a in KEYWORDS:
                        key = a
                    elif key is None:
                        self.fail(mod.cmake, f"sphocc_module({name}): {a} before any keyword")
                    else:
                        mod.lists[key].append(a)
            self.modules[name] = mod

    # --- files and includes ---------------------------------------------------------------
    def module_files(self, mod):
        folder = os.path.join(self.root, "src", "sphocc", mod.name)
        for dirpath, _, files in os.walk(folder):
            for f in sorted(files):
                yield os.path.relpath(os.path.join(dirpath, f), folder).replace(os.sep, "/")

    def internal_headers(self):
        out = {}
        for m in self.modules.values():
            for h in m.lists["INTERNAL_HEADERS"]:
                out[f"{m.name}/{h}"] = m.name
        return out

    def check_files(self):
        internal = self.internal_headers()
        used = {name: set() for name in self.modules}
        for mod in self.modules.values():
            listed_src = set(mod.lists["SOURCES"])
            public = set(mod.lists["HEADERS"])
            listed_hdr = public | set(mod.lists["INTERNAL_HEADERS"])
            for f in sorted(listed_src | listed_hdr):
                if not os.path.isfile(os.path.join(self.root, "src", "sphocc", mod.name, f)):
                    self.fail(mod.cmake, f"lists {f}, which does not exist")
            deps = set(mod.deps())
            public_deps = set(mod.deps(("DEPS",)))
            for f in self.module_files(mod):
                path = f"src/sphocc/{mod.name}/{f}"
                if f.endswith(SOURCE_EXT) and f not in listed_src:
                    self.fail(path, f"source not listed in {mod.cmake}'s SOURCES")
                if f.endswith(HEADER_EXT) and mod.name != "cli" and f not in listed_hdr:
                    self.fail(path, f"header listed in neither HEADERS nor INTERNAL_HEADERS "
                                    f"of {mod.cmake}")
                if not f.endswith(SOURCE_EXT + HEADER_EXT):
                    continue
                is_public = f in public
                for n, line in enumerate(read(os.path.join(self.root, path)).split("\n"), 1):
                    m = INCLUDE_RE.match(line)
                    if not m:
                        continue
                    where, target = f"{path}:{n}", m.group(2)
                    if m.group(1) == '"':
                        self.fail(where, f'quoted include "{target}": write <sphocc/module/file>')
                        continue
                    parts = target.split("/")
                    if parts[0] != "sphocc":
                        continue
                    if len(parts) < 3:
                        self.fail(where, f"<{target}> names no module folder")
                        continue
                    other, inner = parts[1], "/".join(parts[2:])
                    if not os.path.isfile(os.path.join(self.root, "src", target)):
                        self.fail(where, f"<{target}> does not exist")
                    if other != mod.name and other not in deps:
                        self.fail(where, f"<{target}>: {other} is not a declared dependency of "
                                         f"{mod.name} ({mod.cmake})")
                    elif is_public and other != mod.name and other not in public_deps:
                        self.fail(where, f"public header includes <{target}>, but {other} is "
                                         f"only a PRIVATE_DEPS of {mod.name}")
                    key = f"{other}/{inner}"
                    if key in internal:
                        if is_public:
                            self.fail(where, f"public header includes internal header <{target}>")
                        elif other != mod.name:
                            self.fail(where, f"<{target}> is internal to module {other}")
                    if other in used:
                        used[mod.name].add(other)
        for mod in self.modules.values():
            for d in mod.deps():
                if d in self.modules and d not in used[mod.name]:
                    self.fail(mod.cmake, f"declares sphocc_{d}, but no file of {mod.name} "
                                         f"includes <sphocc/{d}/...>")

    def check_embree(self):
        for top in SCAN_FOR_EMBREE:
            for dirpath, dirs, files in os.walk(os.path.join(self.root, top)):
                dirs.sort()
                rel_dir = self.rel(dirpath)
                if rel_dir == "src/sphocc/exact" or rel_dir.startswith("src/sphocc/exact/"):
                    continue
                for f in sorted(files):
                    if not f.endswith(SOURCE_EXT + HEADER_EXT):
                        continue
                    path = os.path.join(dirpath, f)
                    for n, line in enumerate(read(path).split("\n"), 1):
                        m = INCLUDE_RE.match(line)
                        if m and EMBREE_RE.match(m.group(2)):
                            self.fail(f"{self.rel(path)}:{n}", f"includes <{m.group(2)}>: only "
                                      "src/sphocc/exact/ may include Embree headers")

    def check_intrinsics(self):
        top = os.path.join(self.root, "src", "sphocc")
        for dirpath, dirs, files in os.walk(top):
            dirs.sort()
            for f in sorted(files):
                if not f.endswith(SOURCE_EXT + HEADER_EXT):
                    continue
                path = os.path.join(dirpath, f)
                rel = self.rel(path)
                if rel.startswith(INTRINSICS_ALLOWED):
                    continue
                for n, line in enumerate(read(path).split("\n"), 1):
                    m = INCLUDE_RE.match(line)
                    code = line.split("//", 1)[0]
                    if m and INTRINSIC_HEADER_RE.match(m.group(2)):
                        self.fail(f"{rel}:{n}", f"includes <{m.group(2)}>: intrinsics belong in "
                                  "src/sphocc/simd/")
                    elif INTRINSIC_CALL_RE.search(code):
                        self.fail(f"{rel}:{n}", "calls an intrinsic: intrinsics belong in "
                                  "src/sphocc/simd/")

    # --- graph ----------------------------------------------------------------------------
    def edges(self):
        return {(m.name, d) for m in self.modules.values() for d in m.deps()}

    def check_graph(self):
        pos = {name: i for i, name in enumerate(self.order)}
        for m in self.modules.values():
            for d in m.deps():
                if d not in pos:
                    self.fail(m.cmake, f"depends on sphocc_{d}, which is not a module")
                elif pos[d] >= pos[m.name]:
                    self.fail(m.cmake, f"{m.name} -> {d} points upward: {d} comes after "
                                       f"{m.name} in src/CMakeLists.txt's module order")
        # Cycles, by depth-first search over the declared edges.
        state, stack = {}, []

        def visit(n):
            state[n] = 1
            stack.append(n)
            for d in self.modules[n].deps() if n in self.modules else []:
                if state.get(d) == 1:
                    cycle = stack[stack.index(d):] + [d]
                    self.fail(self.modules[n].cmake, "dependency cycle " + " -> ".join(cycle))
                elif d in self.modules and not state.get(d):
                    visit(d)
            stack.pop()
            state[n] = 2

        for n in self.order:
            if n in self.modules and not state.get(n):
                visit(n)

    def reduction(self):
        edges = self.edges()
        succ = {}
        for a, b in edges:
            succ.setdefault(a, set()).add(b)

        def reachable(start, skip):
            seen, todo = set(), [start]
            while todo:
                n = todo.pop()
                for s in succ.get(n, ()):
                    if (n, s) != skip and s not in seen:
                        seen.add(s)
                        todo.append(s)
            return seen

        return {(a, b) for a, b in edges if b not in reachable(a, (a, b))}

    # --- docs -----------------------------------------------------------------------------
    def module_table(self, path, heading=None):
        """Rows (line, module, cells) of the first table whose header starts `| module |`
        (within the section `heading` when given)."""
        lines = read(os.path.join(self.root, path)).split("\n")
        start = 0
        if heading:
            try:
                start = lines.index(heading) + 1
            except ValueError:
                self.fail(path, f"no section {heading!r}")
                return None, []
        for i in range(start, len(lines)):
            if heading and i > start and lines[i].startswith("## "):
                break
            cells = [c.strip() for c in lines[i].strip().strip("|").split("|")]
            if lines[i].startswith("|") and cells[0].lower() == "module":
                rows = []
                for j in range(i + 2, len(lines)):
                    if not lines[j].startswith("|"):
                        break
                    row = [c.strip() for c in lines[j].strip().strip("|").split("|")]
                    rows.append((j + 1, row[0].strip("`"), row))
                return [c.lower() for c in cells], rows
        self.fail(path, "no table with a `| module |` header" +
                  (f" under {heading!r}" if heading else ""))
        return None, []

    def check_docs(self):
        path = "docs/architecture.md"
        if not os.path.isfile(os.path.join(self.root, path)):
            self.fail(path, "missing")
            return
        text = read(os.path.join(self.root, path))
        blocks = list(re.finditer(r"^```mermaid\n(.*?)^```", text, re.M | re.S))
        if len(blocks) != 1:
            self.fail(path, f"expected one ```mermaid block, found {len(blocks)}")
        else:
            first = text.count("\n", 0, blocks[0].start(1)) + 1
            drawn = {}
            node = r"([A-Za-z_]\w*)(?:\[[^\]]*\]|\([^)]*\))?"
            for n, line in enumerate(blocks[0].group(1).split("\n"), first):
                m = re.fullmatch(r"\s*" + node + r"\s*-->\s*" + node + r"\s*;?\s*", line)
                if m:
                    drawn[(m.group(1), m.group(2))] = n
            want = self.reduction()
            for e in sorted(set(drawn) - want):
                why = ("is implied by a longer path" if e in self.edges()
                       else "is not a declared dependency")
                self.fail(f"{path}:{drawn[e]}", f"draws {e[0]} --> {e[1]}, which {why}")
            for e in sorted(want - set(drawn)):
                self.fail(f"{path}:{first}", f"the graph lacks {e[0]} --> {e[1]} "
                                             f"(declared in {self.modules[e[0]].cmake})")
        header, rows = self.module_table(path)
        contracts = {}
        if header:
            if header[:3] != ["module", "depends on", "contract"]:
                self.fail(path, "the module table's header must be | module | depends on | contract |")
            else:
                self.check_rows(path, rows)
                contracts = {name: row[2] for _, name, row in rows if len(row) > 2}
        header, rows = self.module_table("README.md", "## Modules")
        if header:
            self.check_order("README.md", rows)
            col = header.index("contract") if "contract" in header else len(header) - 1
            for n, name, row in rows:
                if name in contracts and len(row) > col and row[col] != contracts[name]:
                    self.fail(f"README.md:{n}", f"{name}'s contract differs from "
                                                f"docs/architecture.md's: {row[col]!r}")

    def check_order(self, path, rows):
        names = [name for _, name, _ in rows]
        for n, name, _ in rows:
            if name not in self.order:
                self.fail(f"{path}:{n}", f"{name} is not a module")
        if [x for x in names if x in self.order] != self.order:
            self.fail(path, "the module table must list " + " ".join(self.order) +
                      " in that order; it lists " + " ".join(names))

    def check_rows(self, path, rows):
        self.check_order(path, rows)
        for n, name, row in rows:
            if name not in self.modules or len(row) < 3:
                continue
            listed = re.findall(r"`([^`]+)`", row[1])
            want = self.modules[name].deps()
            if not listed and row[1] not in ("none", "-", "—", ""):
                self.fail(f"{path}:{n}", f"{name}: write the dependencies in backticks")
            if sorted(listed) != sorted(want):
                self.fail(f"{path}:{n}", f"{name} depends on {', '.join(want) or 'nothing'} "
                                         f"({self.modules[name].cmake}); the table says "
                                         f"{', '.join(listed) or 'nothing'}")

    def run(self):
        self.read_declarations()
        if self.modules:
            self.check_files()
            self.check_graph()
            self.check_docs()
        self.check_embree()
        self.check_intrinsics()
        return self.errors


# --- self-test --------------------------------------------------------------------------------
def copy_tree(root, dest):
    for top in SCAN_FOR_EMBREE:
        if os.path.isdir(os.path.join(root, top)):
            shutil.copytree(os.path.join(root, top), os.path.join(dest, top),
                            ignore=shutil.ignore_patterns("build*", "__pycache__", "corpus"))
    os.makedirs(os.path.join(dest, "docs"))
    shutil.copy(os.path.join(root, "docs", "architecture.md"), os.path.join(dest, "docs"))
    shutil.copy(os.path.join(root, "README.md"), dest)


M = "src/sphocc/"
# Each fault: (what, planter, text that one reported error must contain).
FAULTS = [
    ("include of an undeclared module",
     append(M + "core/log.cpp", "#include <sphocc/render/render.h>\n"),
     "src/sphocc/core/log.cpp:"),
    ("include of a file that does not exist",
     append(M + "mesh/triangle_mesh.cpp", "#include <sphocc/core/no_such_header.h>\n"),
     "no_such_header.h> does not exist"),
    ("public header including an internal header",
     append(M + "delaunay/delaunay.h", "#include <sphocc/delaunay/parallel.h>\n"),
     "public header includes internal header <sphocc/delaunay/parallel.h>"),
    ("another module including an internal header",
     append(M + "spheres/generate.cpp", "#include <sphocc/delaunay/parallel.h>\n"),
     "is internal to module delaunay"),
    ("unlisted header", append(M + "math/stray.h", "#pragma once\n"),
     "src/sphocc/math/stray.h: header listed in neither"),
    ("unlisted source", append(M + "image/stray.cpp", "int x;\n"),
     "src/sphocc/image/stray.cpp: source not listed"),
    ("quoted include", append(M + "core/file.cpp", '#include "log.h"\n'),
     'quoted include "log.h"'),
    ("Embree outside exact", append(M + "render/render.cpp", "#include <embree3/rtcore.h>\n"),
     "only src/sphocc/exact/ may include Embree headers"),
    ("intrinsic outside simd",
     append(M + "occlusion/occluder_set.cpp", "static int f() { return _mm_popcnt_u32(3); }\n"),
     "calls an intrinsic: intrinsics belong in src/sphocc/simd/"),
    ("upward edge and cycle", replace(M + "core/CMakeLists.txt", "DEPS", "DEPS sphocc_mesh"),
     "dependency cycle"),
    ("edge drawn that CMake does not declare",
     replace("docs/architecture.md", "```mermaid\n", "```mermaid\n    core --> render\n"),
     "draws core --> render, which is not a declared dependency"),
    ("declared edge the graph lacks",
     replace(M + "occlusion/CMakeLists.txt", "DEPS", "DEPS sphocc_mesh"),
     "the graph lacks occlusion --> mesh"),
]


if __name__ == "__main__":
    sys.exit(main("check_layering", __doc__, lambda root: Checker(root).run(), copy_tree, FAULTS))
