"""The layout the design card fixes: no file of the core imports itself
back through others, and the bindings stay thin files."""

from __future__ import annotations

from pathlib import Path

import pytest
from rust_modules import cycles, graph

CRATES = Path(__file__).resolve().parents[1] / "crates"


@pytest.mark.parametrize("crate", ["fastcable-core", "fastcable-py"])
def test_no_file_level_import_cycle(crate: str) -> None:
    src = CRATES / crate / "src"
    g = graph(src)
    assert len(g) > 5, "the crate's modules were found"
    assert cycles(g) == []


def test_the_cycle_check_sees_a_cycle(tmp_path: Path) -> None:
    src = tmp_path / "src"
    (src / "ik").mkdir(parents=True)
    (src / "lib.rs").write_text("pub mod ik;\npub mod data;\n")
    (src / "ik" / "mod.rs").write_text("mod line;\nmod catenary;\npub use catenary::solve;\n")
    (src / "ik" / "line.rs").write_text("use super::catenary::seed;\npub fn line() {}\n")
    (src / "ik" / "catenary.rs").write_text(
        "use crate::data::Data;\npub fn solve() { super::line::line(); }\npub fn seed() {}\n"
    )
    (src / "data.rs").write_text(
        "pub struct Data;\n#[cfg(test)]\nmod tests {\n    use crate::ik::solve;\n}\n"
    )
    assert cycles(graph(src)) == [["ik::catenary", "ik::line"]]
    (src / "data.rs").write_text("use crate::ik::solve;\npub struct Data;\n")
    # data -> ik (the root's re-export) only; ik's root declaring its
    # children is no import, so data and ik::catenary form no circle
    assert cycles(graph(src)) == [["ik::catenary", "ik::line"]]
    (src / "data.rs").write_text("use crate::ik::catenary::seed;\npub struct Data;\n")
    assert cycles(graph(src)) == [["data", "ik::catenary", "ik::line"]]


def test_no_binding_file_is_over_450_lines() -> None:
    lengths = {
        f.name: len(f.read_text(encoding="utf-8").splitlines())
        for f in (CRATES / "fastcable-py" / "src").glob("*.rs")
    }
    assert "model.rs" in lengths
    assert {k: v for k, v in lengths.items() if v > 450} == {}
