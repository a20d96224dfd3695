#!/usr/bin/env python3
"""Fails when a function defined in the given C++ sources is longer than --max-lines lines.

  python3 tools/check_function_length.py [--max-lines 120] DIR_OR_FILE...

Scans the .cpp and .h files under each directory. A function's length is counted from the line of
its name to the line of its closing brace, both included; lambdas and blocks inside a function are
part of it. Namespace, class, struct and union bodies are transparent (methods defined in a class
are functions); enum bodies, brace initialisers and lambdas outside functions are not functions.

How: comments, string and character literals (raw strings and 1'000 digit separators included)
are blanked, preprocessor lines dropped, and the braces tracked. Of each #if/#ifdef/#ifndef chain
the first branch is scanned (the next one after an #if 0), then, where there are #else or #elif
sides that balance on their own, the last branch too. The header of a `{` at namespace or class
scope (the tokens since the previous `;`, `{` or `}` there) is a function definition when it ends in
a parameter list `)` with optional qualifiers (const, noexcept, override, final, &, &&, -> type) or
in a constructor's member initialisers (`) : a_(x), b_{y}`), the name before the `(` being an
identifier, a destructor or an operator.

Prints `path:line: function NAME is N lines (max M)` per violation, longest first, and exits 1;
otherwise prints a summary and exits 0. Exits 2 on bad usage or on a file whose braces do not
balance (it cannot be checked).
"""
import argparse
import os
import re
import sys

EXTENSIONS = (".cpp", ".h")

# ----------------------------------------------------------------------------------------------
# Blanking: comments, literals and preprocessor lines out, line structure kept.


def _directive_name(text):
    m = re.match(r"\s*#\s*([A-Za-z_]\w*)(.*)", text, re.S)
    return (m.group(1), m.group(2).strip()) if m else ("", "")


def _is_literal_zero(condition):
    return re.fullmatch(r"\(?\s*0\s*\)?", condition) is not None


def blank(source, last_branches=None):
    """Returns source with comments as spaces, string literals as "" and character literals as ''
    (newlines inside them kept), preprocessor lines and inactive #if branches as blank lines, and
    the number of branches of each #if chain, in the order of their #if.

    The first branch of a chain is kept (not an `#if 0` or `#elif 0` one), or, given last_branches
    (what a first call returned), the last one, so that a second scan sees the #else sides."""
    out = []
    chains = []  # branches per #if chain, in the order of their #if
    n = len(source)
    i = 0
    at_line_start = True  # only whitespace (or comments) since the last newline
    # #if stack: [emitting this branch, some branch already taken, chain index, branch index]
    conditions = []

    def take_last(chain, branch, condition):
        if last_branches is None or chain >= len(last_branches):
            return None
        return branch == last_branches[chain] - 1 and not _is_literal_zero(condition)

    def active():
        return all(c[0] for c in conditions)

    def newlines(text):
        return "\n" * text.count("\n")

    while i < n:
        c = source[i]
        # Preprocessor directive: to the end of the line, with backslash continuations.
        if c == "#" and at_line_start:
            j = i
            while j < n and source[j] != "\n":
                if source[j] == "\\" and j + 1 < n and source[j + 1] == "\n":
                    j += 2
                    continue
                if source.startswith("/*", j):  # a block comment may run past the line
                    end = source.find("*/", j + 2)
                    j = n if end < 0 else end + 2
                    continue
                if source.startswith("//", j):
                    while j < n and source[j] != "\n":
                        j += 1
                    break
                j += 1
            directive = source[i:j]
            name, rest = _directive_name(directive)
            if name in ("if", "ifdef", "ifndef"):
                take = not (name == "if" and _is_literal_zero(rest))
                last = take_last(len(chains), 0, rest if name == "if" else "1")
                conditions.append([take if last is None else last, take, len(chains), 0])
                chains.append(1)
            elif name in ("elif", "else") and conditions:
                chain, branch = conditions[-1][2], conditions[-1][3] + 1
                chains[chain] += 1
                condition = rest if name == "elif" else "1"
                take = not conditions[-1][1] and not _is_literal_zero(condition)
                last = take_last(chain, branch, condition)
                conditions[-1] = [take if last is None else last, conditions[-1][1] or take, chain, branch]
            elif name == "endif" and conditions:
                conditions.pop()
            out.append(newlines(directive))
            i = j
            continue
        if c == "\n":
            out.append(c)
            at_line_start = True
            i += 1
            continue
        if c in " \t\r\f\v":
            out.append(c)
            i += 1
            continue
        # Comments (lexed in inactive branches too, so a commented-out #endif stays a comment).
        if source.startswith("//", i):
            j = i
            while j < n and source[j] != "\n":
                if source[j] == "\\" and j + 1 < n and source[j + 1] == "\n":
                    j += 1  # a continued line comment
                j += 1
            out.append(newlines(source[i:j]))
            i = j
            continue
        if source.startswith("/*", i):
            end = source.find("*/", i + 2)
            j = n if end < 0 else end + 2
            text = source[i:j]
            out.append(newlines(text) if "\n" in text else " ")
            i = j
            continue
        at_line_start = False
        if not active():
            # Skipped text need not be valid C++ (an apostrophe in prose): no literals here.
            out.append(" ")
            i += 1
            continue
        if c == '"':
            # Raw string? The identifier run just before the quote is its prefix.
            k = i
            while k > 0 and (source[k - 1].isalnum() or source[k - 1] == "_"):
                k -= 1
            prefix = source[k:i]
            if prefix in ("R", "u8R", "uR", "UR", "LR"):
                open_paren = source.find("(", i + 1, i + 18)
                if open_paren >= 0:
                    delimiter = source[i + 1:open_paren]
                    end = source.find(")" + delimiter + '"', open_paren + 1)
                    j = n if end < 0 else end + len(delimiter) + 2
                    out.append('"' + newlines(source[i:j]) + '"')
                    i = j
                    continue
            j = i + 1
            while j < n and source[j] != '"' and source[j] != "\n":
                j += 2 if source[j] == "\\" else 1
            j = min(j + 1, n)
            out.append('"' + newlines(source[i:j]) + '"')
            i = j
            continue
        if c == "'":
            # A digit separator (1'000, 0xFF'FF) when the run before it is a number.
            k = i
            while k > 0 and (source[k - 1].isalnum() or source[k - 1] in "_.'"):
                k -= 1
            run = source[k:i]
            if run and (run[0].isdigit() or (run[0] == "." and len(run) > 1 and run[1].isdigit())):
                out.append(c)
                i += 1
                continue
            j = i + 1
            while j < n and source[j] != "'" and source[j] != "\n":
                j += 2 if source[j] == "\\" else 1
            if j < n and source[j] == "\n":
                j -= 1  # unterminated: stop at the end of the line
            j = min(j + 1, n)
            out.append("'" + newlines(source[i:j]) + "'")
            i = j
            continue
        out.append(c)
        i += 1
    return "".join(out), chains


# ----------------------------------------------------------------------------------------------
# Tokens.

_TOKEN = re.compile(r"""
    (?P<nl>\n)
  | (?P<ws>[ \t\r\f\v]+)
  | (?P<id>[A-Za-z_$][\w$]*)
  | (?P<num>\.?[0-9](?:[\w.']|[eEpP][+-])*)
  | (?P<str>"[^"]*")
  | (?P<chr>'[^']*')
  | (?P<op>->\*|<<=|>>=|<=>|\.\.\.|::|->|\.\*|==|!=|<=|>=|&&|\|\||\+\+|--|[-+*/%&|^]=|<<|>>)
  | (?P<other>.)
""", re.X | re.S)


def tokenize(text):
    tokens = []  # (text, line)
    line = 1
    for m in _TOKEN.finditer(text):
        kind = m.lastgroup
        if kind == "nl":
            line += 1
        elif kind == "ws":
            pass
        else:
            tokens.append((m.group(), line))
            line += m.group().count("\n")  # multi-line raw strings
    return tokens


# ----------------------------------------------------------------------------------------------
# Headers.

CONTROL = {"if", "for", "while", "switch", "catch", "do", "else", "try", "return", "sizeof", "alignof",
           "decltype", "noexcept", "throw", "static_assert", "typeid", "new", "delete", "case", "default",
           "goto", "co_return", "co_await", "co_yield", "requires", "alignas", "__attribute__",
           "__declspec", "static_cast", "dynamic_cast", "const_cast", "reinterpret_cast"}
QUALIFIERS = {"const", "volatile", "override", "final", "noexcept", "&", "&&", "constexpr"}
CLASS_KEYS = {"class", "struct", "union"}
ACCESS = {"public", "private", "protected"}
OPENERS = {"(": ")", "[": "]", "{": "}"}
CLOSERS = {")": "(", "]": "[", "}": "{"}


def _is_identifier(text):
    return re.fullmatch(r"[A-Za-z_$][\w$]*", text) is not None


def _matching_open(toks, close_index):
    """Index of the bracket that opens the one closing at close_index, or -1."""
    depth = 0
    for k in range(close_index, -1, -1):
        t = toks[k]
        if t in CLOSERS:
            depth += 1
        elif t in OPENERS:
            depth -= 1
            if depth == 0:
                return k
    return -1


def _matching_close(toks, open_index):
    depth = 0
    for k in range(open_index, len(toks)):
        t = toks[k]
        if t in OPENERS:
            depth += 1
        elif t in CLOSERS:
            depth -= 1
            if depth == 0:
                return k
    return len(toks) - 1


def _skip_angles(toks, k):
    """toks[k] is '<': the index after its matching '>' (brackets inside skipped whole)."""
    depth = 0
    while k < len(toks):
        t = toks[k]
        if t in OPENERS:
            k = _matching_close(toks, k) + 1
            continue
        if t == "<":
            depth += 1
        elif t == ">":
            depth -= 1
        elif t == ">>":
            depth -= 2
        elif t == ">>=":
            depth -= 2
        k += 1
        if depth <= 0:
            return k
    return k


def _strip_noise(toks, lines):
    """Drops template<...> prefixes, [[attributes]], alignas(...)/__attribute__((...))/__declspec(...)
    and access labels (`public:`), wherever they are."""
    out_t, out_l = [], []
    k = 0
    while k < len(toks):
        t = toks[k]
        if t == "template" and k + 1 < len(toks) and toks[k + 1] == "<":
            k = _skip_angles(toks, k + 1)
            continue
        if t == "[" and k + 1 < len(toks) and toks[k + 1] == "[":
            k = _matching_close(toks, k) + 1
            continue
        if t in ("alignas", "__attribute__", "__declspec") and k + 1 < len(toks) and toks[k + 1] == "(":
            k = _matching_close(toks, k + 1) + 1
            continue
        if t in ACCESS and k + 1 < len(toks) and toks[k + 1] == ":":
            k += 2
            continue
        if t == "try":  # a function-try-block: its body counts, not its handlers
            k += 1
            continue
        out_t.append(t)
        out_l.append(lines[k])
        k += 1
    return out_t, out_l


def _top_level(toks):
    """Yields (index, token) for the tokens outside any (), [] or {}."""
    depth = 0
    for k, t in enumerate(toks):
        if t in CLOSERS:
            depth -= 1
            continue
        if depth == 0:
            yield k, t
        if t in OPENERS:
            depth += 1


def _angles_start(toks, k):
    """toks[k] is '>' or '>>': the index of the '<' that opens it, or -1."""
    depth = 0
    while k >= 0:
        t = toks[k]
        if t in CLOSERS:
            k = _matching_open(toks, k) - 1
            continue
        if t == ">":
            depth += 1
        elif t == ">>":
            depth += 2
        elif t == "<":
            depth -= 1
        if depth <= 0:
            return k
        k -= 1
    return -1


def _function_name(toks, lines, paren):
    """The (name, line) of the function whose parameter list opens at toks[paren], or None."""
    if paren == 0:
        return None
    # operator(), operator<, operator new[], operator bool, operator""_km ...
    start = None
    for j in range(paren - 1, max(-1, paren - 6), -1):
        if toks[j] == "operator":
            start = j
            break
    if start is None:
        start = paren - 1
        if toks[start] in (">", ">>"):  # an explicit specialisation: name<T>(
            start = _angles_start(toks, start) - 1
            if start < 0:
                return None
        t = toks[start]
        if not _is_identifier(t) or t in CONTROL:
            return None
        if start > 0 and toks[start - 1] == "~":
            start -= 1
    # Qualifiers: A::B<T>::name
    while start >= 2 and toks[start - 1] == "::":
        k = start - 2
        if toks[k] in (">", ">>"):
            k = _angles_start(toks, k) - 1
        if k < 0 or not _is_identifier(toks[k]):
            break
        start = k
    if start >= 1 and toks[start - 1] == "::":  # ::name
        start -= 1
    name = ""
    for t in toks[start:paren]:
        if name and (name[-1].isalnum() or name[-1] == "_") and (t[0].isalnum() or t[0] == "_"):
            name += " "  # operator bool, operator new
        name += t + (" " if t == "," else "")
    return name, lines[start]


def _function_like(toks, lines):
    """(name, line) when toks end like a function declarator: `name(params) qualifiers`."""
    end = len(toks)
    for k, t in _top_level(toks):  # trailing return type
        if t == "->":
            end = k
            break
    while end > 0:
        t = toks[end - 1]
        if t in QUALIFIERS:
            end -= 1
            continue
        if t == ")":
            open_ = _matching_open(toks[:end], end - 1)
            if open_ > 0 and toks[open_ - 1] in ("noexcept", "throw"):
                end = open_ - 1
                continue
        break
    if end == 0 or toks[end - 1] != ")":
        return None
    open_ = _matching_open(toks[:end], end - 1)
    if open_ <= 0:
        return None
    return _function_name(toks, lines, open_)


def classify(header):
    """What a `{` at namespace or class scope opens, given the tokens since the previous `;`, `{`
    or `}` there: ("scope", None) for a namespace, class, struct, union or extern "C" body,
    ("function", (name, line)), ("init_continue", None) for a brace initialiser in a constructor's
    member initialiser list, ("other", None) for anything else (enum, brace initialiser)."""
    toks, lines = _strip_noise([t for t, _ in header], [l for _, l in header])
    if not toks:
        return "other", None
    if toks[0] == "namespace" or toks[:2] == ["inline", "namespace"]:
        return "scope", None
    if toks[0] == "extern" and len(toks) == 2 and toks[1].startswith('"'):
        return "scope", None
    top = list(_top_level(toks))
    for k, t in top:
        if t == "=" and (k == 0 or toks[k - 1] != "operator"):
            return "other", None  # an initialiser: = {...}, = [] {...}
    colon = next((k for k, t in top if t == ":"), None)
    if colon is not None:
        found = _function_like(toks[:colon], lines[:colon])
        if found:
            # A constructor: its body once the last initialiser is complete.
            if toks[-1] in (")", "}"):
                return "function", found
            return "init_continue", None
    else:
        found = _function_like(toks, lines)
        if found:
            return "function", found
    keys = [t for _, t in top if t in CLASS_KEYS or t == "enum"]
    if keys:
        return ("other", None) if keys[0] == "enum" else ("scope", None)
    return "other", None


# ----------------------------------------------------------------------------------------------
# Scanning.


class UnbalancedError(Exception):
    pass


def functions_in(text):
    """[(name, first line, last line)] of the functions defined in a C++ source text: those of its
    first #if branches, and those of its last (#else) ones when they balance on their own too."""
    blanked, chains = blank(text)
    found = _scan(tokenize(blanked))
    if any(n > 1 for n in chains):
        try:
            seen = {(name, first) for name, first, _ in found}
            found += [f for f in _scan(tokenize(blank(text, chains)[0])) if (f[0], f[1]) not in seen]
        except UnbalancedError:
            pass  # the #else sides do not stand alone; the first ones were checked
        found.sort(key=lambda f: f[1])
    return found


def _scan(tokens):
    found = []
    # Frames: [kind, header start, bracket depth, name, name line]
    stack = [["scope", 0, 0, None, 0]]
    for idx, (t, line) in enumerate(tokens):
        top = stack[-1]
        if t in ("(", "["):
            top[2] += 1
        elif t in (")", "]"):
            top[2] = max(0, top[2] - 1)
        elif t == ";":
            if top[2] == 0:
                top[1] = idx + 1
        elif t == "{":
            if top[0] == "scope" and top[2] == 0:
                kind, info = classify(tokens[top[1]:idx])
            else:
                kind, info = "block", None
            name, name_line = info if info else (None, line)
            stack.append([kind, idx + 1, 0, name, name_line])
        elif t == "}":
            if len(stack) == 1:
                raise UnbalancedError("line %d: a `}` with no `{`" % line)
            frame = stack.pop()
            if frame[0] == "function":
                found.append((frame[3], frame[4], line))
            parent = stack[-1]
            if parent[2] == 0 and frame[0] != "init_continue":
                parent[1] = idx + 1
    if len(stack) > 1:
        raise UnbalancedError("%d `{` not closed at the end of the file" % (len(stack) - 1))
    return found


def sources_under(paths):
    for path in paths:
        if os.path.isfile(path):
            yield path
            continue
        for root, dirs, files in os.walk(path):
            dirs.sort()
            for name in sorted(files):
                if name.endswith(EXTENSIONS):
                    yield os.path.join(root, name)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--max-lines", type=int, default=120, help="longest function allowed (default 120)")
    parser.add_argument("paths", nargs="+", metavar="DIR", help="directories (or files) to scan")
    args = parser.parse_args(argv)
    for path in args.paths:
        if not os.path.exists(path):
            print("check_function_length: no such file or directory: %s" % path, file=sys.stderr)
            return 2
    files = 0
    functions = []  # (length, path, line, name)
    broken = []
    for path in sources_under(args.paths):
        files += 1
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read()
        try:
            for name, first, last in functions_in(text):
                functions.append((last - first + 1, path, first, name))
        except UnbalancedError as e:
            broken.append("%s: cannot check, unbalanced braces: %s" % (path, e))
    violations = [f for f in functions if f[0] > args.max_lines]
    violations.sort(key=lambda f: (-f[0], f[1], f[2]))
    for length, path, line, name in violations:
        print("%s:%d: function %s is %d lines (max %d)" % (path, line, name, length, args.max_lines))
    for message in broken:
        print(message, file=sys.stderr)
    if broken:
        return 2
    if violations:
        return 1
    if functions:
        length, path, line, name = max(functions, key=lambda f: (f[0], f[1]))
        longest = "longest %s at %s:%d, %d lines" % (name, path, line, length)
    else:
        longest = "no functions"
    print("check_function_length: %d files scanned, %d functions found, %s; none over %d lines"
          % (files, len(functions), longest, args.max_lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
