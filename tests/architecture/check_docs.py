#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
"""The docs check: every repository path the docs and comments name exists, every markdown link
resolves, every #anchor names a heading, and nothing points outside the repository.

Usage: check_docs.py [--root REPO] [--self-test]

Files read:
- markdown: README.md, docs/**/*.md, bench/**/*.md, examples/**/*.md: the whole text (prose,
  tables and code blocks);
- code: every file under src/, tests/, bench/, examples/ with extension .cpp .cc .c .h .hpp .inl
  .py .cmake .sh or named CMakeLists.txt: its comments only (`//` and `/* */` for C and C++, `#`
  for the others; string literals are not comments). Files under tests/corpus/ are test inputs
  and skipped.

References:
 1. Markdown links `[text](target)` and images `![alt](target)`: target is resolved against the
    file's folder and must exist inside the repository. `#anchor` (alone or after a .md target)
    must be the GitHub slug of a heading of that file (lower case; characters other than
    letters, digits, spaces, `-` and `_` dropped; spaces become `-`; a repeated heading gets
    -1, -2, ...) or an explicit `<a id=...>`/`<a name=...>`.
 2. Path tokens in the text: a run of letters, digits, `_ . - + * /`, `{a,b}` alternatives and
    `<placeholder>`s that contains a `/` or ends in `.md`, trailing punctuation and a `:line`
    suffix removed. A token is a repository path when
    - its first part is an entry of the repository's root (src, docs, tests, ...) or of the
      file's own folder, or
    - its first part is a module (src/sphocc/<module>/) and it ends in a source or header
      extension (`core/cache_line.h` means src/sphocc/core/cache_line.h), or
    - it ends in `.md` (a markdown file is always taken for a repository path), or
    - it starts with `../` (it then names something outside the repository: always an error;
      the benchmarks take the development meshes from --data or $SPHOCC_DATA, never from a
      path outside the repository).
    A repository path must exist relative to the file's folder, the repository root, or
    src/sphocc/ (also tests/ for files under tests/, docs/ for a bare NAME.md); `{a,b}` must
    exist for every alternative, a `*` must match at least one file, and a path without an
    extension may name the program built from PATH.cpp (bench/occlusion/occlusion_bench).
    `NAME.md#anchor` in the text is checked like a link's anchor.
 3. Not repository paths, so ignored: URLs (anything with `://`, and `www.` names), tokens
    containing a `<placeholder>`, `$VAR`, `~` or `...`, the text of a markdown link (its
    target is checked by rule 1), absolute paths, paths under build/ or
    build-*/ (build outputs), #include lines (check_layering.py checks those), and tokens whose
    first part names nothing in the repository (`out/x.png`, `r/R`, `u/v`), and rates ending
    in `/s` (`tests/s`, `queries/s`).

--self-test copies the repository (without build folders) to a temporary folder, checks that the
copy passes, then plants one bad reference of each kind in it, one at a time, and checks that
each is reported.
"""

import glob
import os
import re
import shutil
import sys

from check_common import append, main, read

MARKDOWN_DIRS = ("docs", "bench", "examples")
CODE_DIRS = ("src", "tests", "bench", "examples")
SKIP_DIRS = ("tests/corpus",)
C_EXT = (".cpp", ".cc", ".c", ".h", ".hpp", ".inl")
HASH_EXT = (".py", ".cmake", ".sh")
CODE_EXT = (".cpp", ".cc", ".c", ".h", ".hpp", ".inl")
EXTERNAL_OK = ()

SEG = r"(?:[\w.\-+*]|\{[\w.,\-]+\}|<[\w\-]+>)+"
TOKEN_RE = re.compile(r"(?<![\w./$~\-<>{}])(?:\.\./|\./)*" + SEG + r"(?:/" + SEG + r")*/?"
                      r"(?:#[\w\-]+)?")
LINK_RE = re.compile(r"!?\[(?:[^\]\[]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
URL_RE = re.compile(r"\b[a-zA-Z][\w+.-]*://\S+|\bwww\.\S+|\bmailto:\S+")
HEADING_RE = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
ANCHOR_TAG_RE = re.compile(r"<a\s+(?:id|name)=\"([^\"]+)\"")


def blank_spans(text, spans):
    """text with the spans [start, end) replaced by spaces, newlines kept (line numbers stay)."""
    chars = list(text)
    for a, b in spans:
        for i in range(a, b):
            if chars[i] != "\n":
                chars[i] = " "
    return "".join(chars)


def slug(heading):
    s = heading.strip().lower()
    s = re.sub(r"[`*_~]", lambda m: "_" if m.group(0) == "_" else "", s)
    s = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", s)  # a link in a heading keeps its text
    s = "".join(c for c in s if c.isalnum() or c in " -_")
    return s.replace(" ", "-")


def anchors(path):
    out, seen, fence = set(), {}, False
    for line in read(path).split("\n"):
        if line.lstrip().startswith("```"):
            fence = not fence
            continue
        if fence:
            continue
        m = HEADING_RE.match(line)
        if m:
            s = slug(m.group(2))
            n = seen.get(s, 0)
            seen[s] = n + 1
            out.add(s if n == 0 else f"{s}-{n}")
        out.update(ANCHOR_TAG_RE.findall(line))
    return out


C_LEXEME_RE = re.compile(r'//[^\n]*|/\*.*?(?:\*/|\Z)|R"([^(\s"]*)\(.*?\)\1"|'
                         r'"(?:\\.|[^"\\\n])*"?|\'(?:\\.|[^\'\\\n])*\'?', re.S)


def c_comments(text):
    """The comments of C/C++ text, everything else blanked (line numbers kept)."""
    keep = [(m.start(), m.end()) for m in C_LEXEME_RE.finditer(text) if m.group(0)[0] == "/"]
    return blank_except(text, keep)


def blank_except(text, keep):
    out, pos = [], 0
    for a, b in keep:
        out.append(re.sub(r"[^\n]", " ", text[pos:a]))
        out.append(text[a:b])
        pos = b
    out.append(re.sub(r"[^\n]", " ", text[pos:]))
    return "".join(out)


def hash_comments(text):
    lines = []
    for line in text.split("\n"):
        m = re.search(r"(?:^|\s)#(?!include)", line)
        lines.append(" " * m.start() + line[m.start():] if m else "")
    return "\n".join(lines)


class Checker:
    def __init__(self, root):
        self.root = root
        self.errors = []
        self.modules = sorted(os.listdir(os.path.join(root, "src", "sphocc")))
        self.top = {e for e in os.listdir(root) if not e.startswith("build") and e != ".git"}
        self.anchor_cache = {}

    def fail(self, where, message):
        self.errors.append(f"{where}: {message}")

    def rel(self, path):
        return os.path.relpath(path, self.root).replace(os.sep, "/")

    def inside(self, path):
        root = os.path.realpath(self.root)
        real = os.path.realpath(path)
        return real == root or real.startswith(root + os.sep)

    # --- files --------------------------------------------------------------------------
    def files(self):
        """(repo-relative path, kind) of every file read, kind 'md' or 'code'."""
        out = [("README.md", "md")]
        for top in sorted(set(MARKDOWN_DIRS) | set(CODE_DIRS)):
            for dirpath, dirs, files in os.walk(os.path.join(self.root, top)):
                dirs[:] = sorted(d for d in dirs if not d.startswith("build") and d != "__pycache__")
                rel_dir = self.rel(dirpath)
                if any(rel_dir == s or rel_dir.startswith(s + "/") for s in SKIP_DIRS):
                    continue
                for f in sorted(files):
                    rel = f"{rel_dir}/{f}"
                    if f.endswith(".md") and top in MARKDOWN_DIRS:
                        out.append((rel, "md"))
                    elif top in CODE_DIRS and (f.endswith(C_EXT + HASH_EXT) or
                                               f == "CMakeLists.txt"):
                        out.append((rel, "code"))
        return out

    # --- references ---------------------------------------------------------------------
    def check_link(self, where, src_dir, target):
        if URL_RE.match(target) or re.match(r"^[a-z]+:", target):
            return
        path, _, anchor = target.partition("#")
        if path:
            full = os.path.normpath(os.path.join(self.root, src_dir, path))
            if not self.inside(full):
                self.fail(where, f"link {target} points outside the repository")
                return
            if not os.path.exists(full):
                self.fail(where, f"link {target}: {self.rel(full)} does not exist")
                return
        else:
            full = os.path.join(self.root, where.split(":")[0])
        if anchor and full.endswith(".md"):
            if full not in self.anchor_cache:
                self.anchor_cache[full] = anchors(full)
            if anchor not in self.anchor_cache[full]:
                self.fail(where, f"link {target}: no heading #{anchor} in {self.rel(full)}")

    def exists(self, path):
        """Whether a repo path exists: globs need a match, {a,b} every alternative."""
        m = re.search(r"\{([^}]*)\}", path)
        if m:
            return all(self.exists(path[:m.start()] + alt + path[m.end():])
                       for alt in m.group(1).split(","))
        if "*" in path:
            return bool(glob.glob(path))
        if os.path.exists(path):
            return True
        # A program named by its source's path without the extension.
        base = os.path.basename(path.rstrip("/"))
        return "." not in base and os.path.isfile(path + ".cpp")

    def check_token(self, where, src_dir, token):
        token, _, anchor = token.partition("#")
        token = re.sub(r":\d+(?:-\d+)?$", "", token).rstrip(".,;:")
        if not token or "<" in token or "..." in token or token.endswith("/s"):
            return
        if anchor and token.endswith(".md"):
            for b in [src_dir, "", "docs"]:
                full = os.path.normpath(os.path.join(self.root, b, token))
                if self.inside(full) and os.path.isfile(full):
                    self.check_link(where, "", self.rel(full) + "#" + anchor)
                    return
        if token.startswith("../"):
            if any(token == e or token.startswith(e + "/") for e in EXTERNAL_OK):
                return
            full = os.path.normpath(os.path.join(self.root, src_dir, token))
            if not self.inside(full):
                self.fail(where, f"{token} is outside the repository")
            elif not self.exists(full):
                self.fail(where, f"{token} does not exist")
            return
        if "/" not in token and not token.endswith(".md"):
            return
        first = token.split("/")[0]
        if first in ("build", ".") or first.startswith("build-") or first.startswith("build_"):
            return
        bases = [src_dir, ""]
        if src_dir == "tests" or src_dir.startswith("tests/"):
            bases.append("tests")
        is_repo = (first in self.top or
                   os.path.exists(os.path.join(self.root, src_dir, first)) or
                   (first in self.modules and token.endswith(CODE_EXT)) or
                   token.endswith(".md"))
        if first in self.modules and token.endswith(CODE_EXT):
            bases.append("src/sphocc")
        if "/" not in token:
            bases.append("docs")
        if not is_repo:
            return
        for b in bases:
            if self.exists(os.path.join(self.root, b, token)):
                return
        self.fail(where, f"{token} does not exist in the repository")

    def check_text(self, rel, text, is_md):
        src_dir = os.path.dirname(rel)
        if is_md:
            for m in LINK_RE.finditer(text):
                n = text.count("\n", 0, m.start()) + 1
                self.check_link(f"{rel}:{n}", src_dir, m.group(1))
        # Links are checked above (their text is the reader's label, not a path) and URLs are
        # not paths: blank both, then scan the rest.
        spans = [(m.start(), m.end()) for m in LINK_RE.finditer(text)] if is_md else []
        spans += [(m.start(), m.end()) for m in URL_RE.finditer(text)]
        text = blank_spans(text, spans)
        for n, line in enumerate(text.split("\n"), 1):
            if re.match(r"\s*#\s*include\b", line):
                continue
            for m in TOKEN_RE.finditer(line):
                self.check_token(f"{rel}:{n}", src_dir, m.group(0))

    def run(self):
        for rel, kind in self.files():
            text = read(os.path.join(self.root, rel))
            if kind == "md":
                self.check_text(rel, text, True)
            elif rel.endswith(C_EXT):
                self.check_text(rel, c_comments(text), False)
            else:
                self.check_text(rel, hash_comments(text), False)
        return self.errors


# --- self-test --------------------------------------------------------------------------------
def copy_repo(root, dest):
    os.makedirs(dest)
    for e in os.listdir(root):
        if e.startswith("build") or e == ".git":
            continue
        if os.path.isdir(os.path.join(root, e)):
            shutil.copytree(os.path.join(root, e), os.path.join(dest, e),
                            ignore=shutil.ignore_patterns("build*", "__pycache__"))
        else:
            shutil.copy(os.path.join(root, e), dest)


# Each fault: (what, planter, text that one reported error must contain).
FAULTS = [
    ("missing file in prose", append("docs/architecture.md", "\nSee docs/no-such-page.md.\n"),
     "docs/no-such-page.md does not exist"),
    ("missing link target", append("README.md", "\n[x](docs/missing.md)\n"),
     "link docs/missing.md: docs/missing.md does not exist"),
    ("missing anchor", append("README.md", "\n[x](docs/paper_map.md#no-such-section)\n"),
     "no heading #no-such-section in docs/paper_map.md"),
    ("missing anchor in the same file", append("docs/cli.md", "\n[x](#nowhere)\n"),
     "no heading #nowhere in docs/cli.md"),
    ("file outside the repository",
     append("docs/rendering.md", "\nSee ../../outside/NOTES.md.\n"),
     "is outside the repository"),
    ("bare markdown name", append("src/sphocc/core/log.h", "\n// As in FORMULAS.md section 2.\n"),
     "FORMULAS.md does not exist"),
    ("module-relative header", append("src/sphocc/math/vec.h", "\n// See core/no_such.h.\n"),
     "core/no_such.h does not exist"),
    ("comment in a CMake file", append("src/sphocc/image/CMakeLists.txt", "\n# docs/gone.md\n"),
     "docs/gone.md does not exist"),
    ("anchor named in a comment",
     append("src/sphocc/core/log.cpp", "\n// docs/paper_map.md#no-such-formula\n"),
     "no heading #no-such-formula"),
    ("markdown file outside the repository", append("docs/delaunay.md", "\nAs in shared/X.md.\n"),
     "shared/X.md does not exist"),
    ("brace alternatives",
     append("docs/architecture.md", "\n`src/sphocc/core/log.{h,hpp}`\n"),
     "src/sphocc/core/log.{h,hpp} does not exist"),
]


if __name__ == "__main__":
    sys.exit(main("check_docs", __doc__, lambda root: Checker(root).run(), copy_repo, FAULTS))
