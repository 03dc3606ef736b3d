#!/usr/bin/python3
"""Every relative link and every repository path written in a Markdown file exists, and no
Markdown file carries working notes about things that exist.

    test_docs_paths.py SOURCE_DIR

Markdown files: every *.md under SOURCE_DIR, except in build*/, out/ and hidden folders other
than .ci/. What is checked:

1. Links. Every [text](target) and ![alt](target) whose target is not a URL (scheme:) or an
   absolute path: the file or folder, relative to the Markdown file, exists; a #fragment must
   be a heading of the target Markdown file (GitHub's anchors: lower case, punctuation other
   than '-' and '_' removed, spaces to '-', duplicates suffixed -1, -2, ...). Links in every
   Markdown file, the generated reports included.
2. Repository paths in inline code (`...`) outside fenced blocks, and whitespace-separated words
   inside fenced blocks tagged sh/bash/shell or untagged. A span or word is a repository path
   when it has no whitespace and
     - starts with ./ or ../ (then relative to the Markdown file), or
     - its first component is a top-level entry of the repository (src, scenarios, tests, ...,
       then relative to the root) and it contains a '/', or
     - its first component is an entry of the Markdown file's own folder and it contains a '/'
       or ends in a file extension (relative to that folder).
   Not paths: anything under build*/, out/, /tmp or another absolute path, DIR-style
   placeholders (their first component is not an entry), URLs. A path with *, ?, {a,b}, a
   <placeholder>, a $VARIABLE or an all-capitals component (NAME, DIR: matched as *) is a
   pattern that must match at least one file (each alternative of {a,b});
   a trailing :LINE and trailing punctuation are dropped.
   Exception: generated reports (files named report.md, written by scripts/mc_report.py and
   scripts/latency_report.py) are checked for links only — their code spans are the paths of
   the batch folders they were generated from.
3. No Markdown file refers to ../shared or DESIGN.md, or says "issue N", "in progress" or "not
   built yet".

Prints each failure with FILE:LINE and exits 1; prints the counts checked (and fails when they
are implausibly small, so that the check cannot pass vacuously).
"""
import glob
import os
import re
import sys

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")
SKIP_DIRS = {"out"}
EXT = re.compile(r"\.(md|yaml|yml|cpp|hpp|h|py|json|xml|png|sh|txt|csv|cmake|supp)$")
FORBIDDEN = [(re.compile(r"\.\./shared|DESIGN\.md"), "refers to ../shared or DESIGN.md"),
             (re.compile(r"\bissues? #?\d+", re.I), 'says "issue N"'),
             (re.compile(r"\bin progress\b", re.I), 'says "in progress"'),
             (re.compile(r"\bnot built yet\b", re.I), 'says "not built yet"')]


def markdown_files():
    for d, dirs, files in os.walk(ROOT):
        rel = os.path.relpath(d, ROOT)
        dirs[:] = sorted(x for x in dirs if not (x.startswith("build") and rel == ".")
                         and not (x in SKIP_DIRS and rel == ".")
                         and not (x.startswith(".") and x != ".ci"))
        for f in sorted(files):
            if f.endswith(".md"):
                yield os.path.join(d, f)


def slug(heading):
    text = re.sub(r"`|\*\*|\[([^\]]*)\]\([^)]*\)", lambda m: m.group(1) or "", heading)
    text = text.strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(md_path, cache={}):
    if md_path not in cache:
        seen, out, fenced = {}, set(), False
        with open(md_path, encoding="utf-8") as f:
            for line in f:
                if line.lstrip().startswith("```"):
                    fenced = not fenced
                m = None if fenced else re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
                if m:
                    s = slug(m.group(1))
                    n = seen.get(s, 0)
                    seen[s] = n + 1
                    out.add(s if n == 0 else f"{s}-{n}")
        cache[md_path] = out
    return cache[md_path]


def exists(base, path):
    """(checked, ok): whether `path` relative to `base` exists; patterns must match a file."""
    path = re.sub(r"<[^>/]*>|\$\{?\w+\}?", "*", path)
    path = "/".join("*" if re.fullmatch(r"[A-Z][A-Z0-9_]*", c) else c for c in path.split("/"))
    if re.search(r"[*?{]", path):
        pats = [path]
        m = re.search(r"\{([^{}]*)\}", path)
        while pats and any("{" in p for p in pats):
            nxt = []
            for p in pats:
                m = re.search(r"\{([^{}]*)\}", p)
                if not m:
                    nxt.append(p)
                    continue
                nxt += [p[:m.start()] + alt + p[m.end():] for alt in m.group(1).split(",")]
            pats = nxt
        # every alternative of a brace pattern must match
        return all(glob.glob(os.path.join(base, p)) for p in pats)
    return os.path.exists(os.path.join(base, path))


def path_candidate(word, md_dir, top):
    """The (base, path) to check for a code span or command word, or None."""
    w = word.strip().strip("'\"").rstrip(".,;:)")
    w = re.sub(r":\d+$", "", w)
    if not w or re.search(r"\s", w) or "://" in w or w.startswith(("/", "~", "$", "-")):
        return None
    if "=" in w:  # KEY=value: the value may be a path (PYTHONPATH=build/python is not one)
        return None
    if w.startswith(("./", "../")):
        return md_dir, w
    first = w.split("/")[0]
    if first.startswith("build") or first == "out":
        return None
    if first in top and "/" in w:
        return ROOT, w
    local = os.listdir(md_dir)
    if md_dir != ROOT and first in local and ("/" in w or EXT.search(w)):
        return md_dir, w
    return None


def main():
    top = set(os.listdir(ROOT))
    failures, n_links, n_paths, n_files = [], 0, 0, 0
    for md in markdown_files():
        n_files += 1
        rel = os.path.relpath(md, ROOT)
        md_dir = os.path.dirname(md)
        generated = os.path.basename(md) == "report.md"
        with open(md, encoding="utf-8") as f:
            lines = f.read().split("\n")
        fence = None  # None outside a fenced block, else its info string
        for i, line in enumerate(lines, 1):
            where = f"{rel}:{i}"
            if not generated:
                for rx, what in FORBIDDEN:
                    if rx.search(line):
                        failures.append(f"{where}: {what}: {line.strip()[:120]}")
            stripped = line.lstrip()
            if stripped.startswith("```"):
                fence = None if fence is not None else stripped[3:].strip().lower()
                continue
            if fence is not None:
                if generated or fence not in ("", "sh", "bash", "shell"):
                    continue
                for word in line.split():
                    c = path_candidate(word, md_dir, top)
                    if c:
                        n_paths += 1
                        if not exists(*c):
                            failures.append(f"{where}: command path `{word}` does not exist")
                continue
            for m in re.finditer(r"!?\[[^\]]*\]\(([^)\s]+)\)", line):
                target = m.group(1)
                if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("/"):
                    continue
                n_links += 1
                file_part, _, frag = target.partition("#")
                dest = os.path.normpath(os.path.join(md_dir, file_part)) if file_part else md
                if not os.path.exists(dest):
                    failures.append(f"{where}: link target '{target}' does not exist")
                elif frag and dest.endswith(".md") and frag not in anchors(dest):
                    failures.append(f"{where}: link '{target}': no heading with anchor #{frag} "
                                    f"in {os.path.relpath(dest, ROOT)}")
            if generated:
                continue
            for m in re.finditer(r"`([^`]+)`", line):
                c = path_candidate(m.group(1), md_dir, top)
                if c:
                    n_paths += 1
                    if not exists(*c):
                        failures.append(f"{where}: path `{m.group(1)}` does not exist")
    for f in failures:
        print("FAIL:", f)
    print(f"checked {n_files} Markdown files: {n_links} links, {n_paths} repository paths")
    if n_files < 20 or n_links < 100 or n_paths < 300:
        print("FAIL: implausibly few files, links or paths found (is SOURCE_DIR the repository?)")
        return 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
