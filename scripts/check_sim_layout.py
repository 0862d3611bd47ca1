"""The layout of ``src/sim`` (docs/method.md §4): no file over 400 lines of code (its
``#[cfg(test)]`` module apart, and files that are test modules themselves, declared
``#[cfg(test)] mod NAME;`` in ``mod.rs``; comments and blank lines not counted), and the files
import one another (``use super::NAME``, ``super::NAME::`` paths) without a cycle;
``mod.rs``, which declares them, imports from them and is imported by none.

    python scripts/check_sim_layout.py [SRC_SIM]
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

LIMIT = 400


def code_lines(text: str) -> int:
    """Lines of code before the file's test module, without comments and blank lines."""
    body = text.split("#[cfg(test)]\nmod tests")[0]
    return sum(
        1 for line in body.splitlines() if line.strip() and not line.strip().startswith("//")
    )


def imports(text: str, modules: set[str]) -> set[str]:
    """The sibling modules a file's code (not its comments) names through ``super::``."""
    code = "\n".join(line.split("//")[0] for line in text.splitlines())
    return {m for m in re.findall(r"super::(\w+)", code) if m in modules}


def cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of the import graph, if there is one."""
    state: dict[str, int] = {}
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return path[path.index(nxt) :] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def main() -> int:
    root = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).parents[1] / "src" / "sim")
    files = {p.stem: p.read_text() for p in root.glob("*.rs") if p.name != "mod.rs"}
    tests = set(re.findall(r"#\[cfg\(test\)\]\s*mod (\w+);", (root / "mod.rs").read_text()))
    problems = [
        f"{name}.rs: {n} lines of code, over {LIMIT}"
        for name, text in sorted(files.items())
        if name not in tests and (n := code_lines(text)) > LIMIT
    ]
    graph = {name: imports(text, set(files)) - {name} for name, text in files.items()}
    if found := cycle(graph):
        problems.append("import cycle: " + " -> ".join(found))
    for line in problems:
        print(line)
    if not problems:
        print(f"src/sim: {len(files)} files, none over {LIMIT} lines of code, no import cycle")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
