#!/usr/bin/env python3
"""Checks real files against the field tables of docs/formats.md.

    python3 tools/check_formats.py docs/formats.md NAME=PATH [NAME=PATH ...]

NAME is a file name as it appears in backticks in a section heading of the doc (e.g.
observation.json, or screenshots.json for the section that names it); PATH is a file written by a
run. Each JSON file is flattened into field paths by the doc's rules: `a.b` is member b of object a,
`a[].b` member b of the objects in array a (the union over its elements); an object or array is
descended into only where the doc lists a child of it. A CSV file (a section whose table's first
column is `column`) is checked by its header row.

Problems, one line each, naming the file and the field:
  - a field in the file that the doc does not list;
  - a field the doc lists, not marked optional (its meaning cell starts with "optional"), that the
    file lacks where its parent is present (an object, or an array holding objects).

Exit 0 (one summary line per file) when everything matches, 1 on a problem, 2 on a usage error,
an unreadable doc or file, or a NAME with no section.
"""

import csv
import json
import re
import sys

USAGE = "usage: python3 tools/check_formats.py FORMATS.md NAME=PATH [NAME=PATH ...]"

HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
FENCE = re.compile(r"^\s*(```|~~~)")


class UsageError(Exception):
    pass


def split_row(line):
    """Cells of a markdown table row; `\\|` is a literal pipe, also inside code spans."""
    text = line.strip()
    if text.startswith("|"):
        text = text[1:]
    if text.endswith("|") and not text.endswith("\\|"):
        text = text[:-1]
    cells, cur, i = [], [], 0
    while i < len(text):
        ch = text[i]
        if ch == "\\" and i + 1 < len(text) and text[i + 1] == "|":
            cur.append("|")
            i += 2
            continue
        if ch == "|":
            cells.append("".join(cur).strip())
            cur = []
        else:
            cur.append(ch)
        i += 1
    cells.append("".join(cur).strip())
    return cells


def is_separator(cells):
    return bool(cells) and all(re.fullmatch(r":?-{1,}:?", c.replace(" ", "")) for c in cells)


def code_spans(text):
    """The contents of `...` spans (any number of backticks), in order."""
    return [m.group(2).strip() for m in re.finditer(r"(`+)(.+?)\1", text)]


def parse_sections(doc_text):
    """[(level, heading text, [lines])] for every heading outside code fences."""
    sections, current, in_fence = [], None, False
    for line in doc_text.splitlines():
        if FENCE.match(line):
            in_fence = not in_fence
        if not in_fence:
            m = HEADING.match(line)
            if m:
                current = (len(m.group(1)), m.group(2), [])
                sections.append(current)
                continue
        if current is not None:
            current[2].append(line)
    return sections


def section_body(sections, index):
    """The lines of section `index` up to the next heading of the same or a higher level."""
    level = sections[index][0]
    lines = list(sections[index][2])
    for later in sections[index + 1:]:
        if later[0] <= level:
            break
        lines.append(later[1])  # a sub-heading ends the table that precedes it
        lines.extend(later[2])
    return lines


def find_section(sections, name):
    matches = []
    for i, (_, heading, _) in enumerate(sections):
        for token in code_spans(heading):
            if token == name or token.endswith("/" + name):
                matches.append(i)
                break
    if not matches:
        raise UsageError("%s: no section of the doc names it in its heading" % name)
    if len(matches) > 1:
        raise UsageError("%s: several sections name it (%s)" %
                         (name, "; ".join(sections[i][1] for i in matches)))
    return matches[0]


def parse_table(lines, name):
    """The first table whose header starts with `field` or `column`: (kind, {path: optional})."""
    in_fence = False
    i = 0
    while i < len(lines):
        line = lines[i]
        if FENCE.match(line):
            in_fence = not in_fence
        if not in_fence and line.strip().startswith("|") and i + 1 < len(lines):
            header = [c.strip("` ").lower() for c in split_row(line)]
            if header and header[0] in ("field", "column") and is_separator(split_row(lines[i + 1])):
                try:
                    meaning_col = header.index("meaning")
                except ValueError:
                    meaning_col = len(header) - 1
                fields = {}
                j = i + 2
                while j < len(lines) and lines[j].strip().startswith("|"):
                    cells = split_row(lines[j])
                    paths = code_spans(cells[0]) if cells else []
                    if not paths:
                        raise UsageError("%s: table row without a field in backticks: %s" % (name, lines[j].strip()))
                    meaning = cells[meaning_col] if meaning_col < len(cells) else ""
                    optional = re.sub(r"^[\s*_]+", "", meaning).lower().startswith("optional")
                    for path in paths:
                        if path in fields:
                            raise UsageError("%s: field %s is listed twice" % (name, path))
                        fields[path] = optional
                    j += 1
                return header[0], fields
        i += 1
    raise UsageError("%s: its section has no table with a `field` (or `column`) column" % name)


def children_listed(doc_fields, prefix):
    return any(p.startswith(prefix) for p in doc_fields)


def flatten(value, prefix, doc_fields, present, containers):
    """Adds the field paths of `value` (an object's members) to `present`; records in `containers`
    the paths under which members were looked for (objects, and arrays that hold objects)."""
    containers.add(prefix)
    for key, child in value.items():
        path = prefix + key
        present.add(path)
        if isinstance(child, dict) and children_listed(doc_fields, path + "."):
            flatten(child, path + ".", doc_fields, present, containers)
        elif isinstance(child, list) and children_listed(doc_fields, path + "[]."):
            for element in child:
                if isinstance(element, dict):
                    flatten(element, path + "[].", doc_fields, present, containers)


def parent_prefix(path):
    """`a.b[].c` -> `a.b[].`; `a.b` -> `a.`; `a` -> ``."""
    cut = path.rfind(".")
    return "" if cut < 0 else path[:cut + 1]


def check_json(name, path, doc_fields):
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        raise UsageError("%s: cannot read %s as JSON (%s)" % (name, path, e))
    if not isinstance(data, dict):
        return ["%s: the document is not a JSON object" % path], 0
    present, containers = set(), set()
    flatten(data, "", doc_fields, present, containers)
    problems = []
    for field in sorted(present - set(doc_fields)):
        problems.append("%s: field '%s' is in the file but not in the doc's %s table" % (path, field, name))
    for field, optional in doc_fields.items():
        if optional or field in present:
            continue
        if parent_prefix(field) in containers:
            problems.append("%s: field '%s' is listed in the doc's %s table (not optional) but missing" %
                            (path, field, name))
    return problems, len(present)


def check_csv(name, path, doc_fields):
    try:
        with open(path, newline="", encoding="utf-8") as f:
            header = next(csv.reader(f), None)
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise UsageError("%s: cannot read %s as CSV (%s)" % (name, path, e))
    if header is None:
        return ["%s: the file is empty (no header row)" % path], 0
    problems = []
    for column in header:
        if column not in doc_fields:
            problems.append("%s: column '%s' is in the file but not in the doc's %s table" % (path, column, name))
    for column, optional in doc_fields.items():
        if not optional and column not in header:
            problems.append("%s: column '%s' is listed in the doc's %s table (not optional) but missing" %
                            (path, column, name))
    return problems, len(header)


def main(argv):
    if len(argv) < 3 or argv[1] in ("-h", "--help"):
        print(USAGE, file=sys.stderr)
        return 2
    doc_path, pairs = argv[1], argv[2:]
    try:
        with open(doc_path, encoding="utf-8") as f:
            sections = parse_sections(f.read())
    except OSError as e:
        print("check_formats: %s: cannot read the doc (%s)" % (doc_path, e.strerror), file=sys.stderr)
        return 2
    jobs = []
    try:
        for pair in pairs:
            name, sep, path = pair.partition("=")
            if not sep or not name or not path:
                raise UsageError("'%s' is not NAME=PATH\n%s" % (pair, USAGE))
            try:
                kind, fields = parse_table(section_body(sections, find_section(sections, name)), name)
            except UsageError as e:
                raise UsageError("%s: %s" % (doc_path, e))
            jobs.append((name, path, kind, fields))
        results = []
        for name, path, kind, fields in jobs:
            if kind == "column" or path.lower().endswith(".csv"):
                results.append((name, path, len(fields)) + check_csv(name, path, fields))
            else:
                results.append((name, path, len(fields)) + check_json(name, path, fields))
    except UsageError as e:
        print("check_formats: %s" % e, file=sys.stderr)
        return 2
    failed = False
    for name, path, listed, problems, count in results:
        for p in problems:
            print(p)
        failed = failed or bool(problems)
    if failed:
        return 1
    for name, path, listed, problems, count in results:
        print("%s: ok as %s (%d fields in the file, %d in the doc)" % (path, name, count, listed))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
