"""The file-level `use` graph of a Rust crate's sources, for the layout tests.

Each file under ``src/`` is a module (``mod.rs`` and ``lib.rs`` the
directory's). A file imports another where one of its paths (``use``
trees, and ``crate::``/``super::``/``self::`` paths or a child module's
name in its code) names an item of that file's module. A module's root
declaring and re-exporting its own children is structure, not an import;
a file's ``#[cfg(test)] mod tests`` is left out.
"""

from __future__ import annotations

import re
from pathlib import Path

Module = tuple[str, ...]


def modules(src: Path) -> dict[Module, Path]:
    """Every module of ``src`` by its path (``()`` the crate's root)."""
    out: dict[Module, Path] = {}
    for f in src.rglob("*.rs"):
        parts = f.relative_to(src).with_suffix("").parts
        if parts[-1] in ("mod", "lib"):
            parts = parts[:-1]
        out[tuple(parts)] = f
    return out


def _expand(tree: str) -> list[str]:
    """``a::{b, c::{d, e}}`` as ``[a::b, a::c::d, a::c::e]``."""
    i = tree.find("{")
    if i < 0:
        return [tree.split(" as ")[0].strip()]
    prefix, body = tree[:i], tree[i + 1 : tree.rfind("}")]
    parts, depth, current = [], 0, ""
    for ch in body:
        if ch == "," and depth == 0:
            parts.append(current)
            current = ""
            continue
        depth += (ch == "{") - (ch == "}")
        current += ch
    parts.append(current)
    return [prefix + q for p in parts if p.strip() for q in _expand(p.strip())]


def _paths(text: str) -> list[str]:
    text = text.split("#[cfg(test)]\nmod tests")[0]
    text = re.sub(r"//[^\n]*", "", text)
    out: list[str] = []
    for m in re.finditer(r"\buse\s+([^;]+);", text, re.S):
        out += _expand("".join(m.group(1).split()))
    out += re.findall(r"(?<![\w:])(\w+(?:::\w+)+)", text)
    return out


def _resolve(path: str, here: Module, mods: dict[Module, Path]) -> Module | None:
    """The module a path's item lives in, or None outside the crate."""
    seg = path.split("::")
    is_root = mods[here].name in ("mod.rs", "lib.rs")
    if seg[0] == "crate":
        base: list[str] = []
        seg = seg[1:]
    elif seg[0] == "self":
        base = list(here)
        seg = seg[1:]
    elif seg[0] == "super":
        base = list(here) if is_root else list(here[:-1])
        base = base[:-1] if is_root else base
        seg = seg[1:]
        while seg and seg[0] == "super":
            base, seg = base[:-1], seg[1:]
    elif (*here, seg[0]) in mods:
        base = list(here)
    else:
        return None
    full = base + seg
    for k in range(len(full), -1, -1):
        if tuple(full[:k]) in mods:
            return tuple(full[:k])
    return None


def graph(src: Path) -> dict[Module, set[Module]]:
    """Which files each file imports."""
    mods = modules(src)
    out: dict[Module, set[Module]] = {m: set() for m in mods}
    for m, f in mods.items():
        is_root = f.name in ("mod.rs", "lib.rs")
        for p in _paths(f.read_text(encoding="utf-8")):
            r = _resolve(p, m, mods)
            if r is None or r in (m, ()) or (is_root and r[: len(m)] == m):
                continue
            out[m].add(r)
    return out


def cycles(g: dict[Module, set[Module]]) -> list[list[str]]:
    """The groups of files that import each other, in a circle (Tarjan)."""
    index: dict[Module, int] = {}
    low: dict[Module, int] = {}
    stack: list[Module] = []
    on: set[Module] = set()
    out: list[list[str]] = []

    def visit(v: Module) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in g[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on.discard(w)
                group.append("::".join(w))
                if w == v:
                    break
            if len(group) > 1:
                out.append(sorted(group))

    for v in g:
        if v not in index:
            visit(v)
    return out
