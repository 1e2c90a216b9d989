"""LICENSE, CITATION.cff and the package metadata: present, and in step with the registry."""

import tomllib

import yaml

from repro import __version__, registry
from repro.paths import ROOT


def citation() -> dict:
    return yaml.safe_load((ROOT / "CITATION.cff").read_text("utf-8"))


def test_license_is_mit_and_stated_in_pyproject():
    text = (ROOT / "LICENSE").read_text("utf-8")
    assert text.startswith("MIT License") and "Permission is hereby granted" in text
    project = tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))["project"]
    assert project["license"] == "MIT" and citation()["license"] == "MIT"
    assert project["version"] == __version__ == str(citation()["version"])


def test_citation_cites_the_companion_and_every_paper_of_the_registry():
    cff = citation()
    assert cff["cff-version"] == "1.2.0" and cff["type"] == "software" and cff["authors"]
    refs = {r["title"]: r for r in cff["references"]}
    papers = [p for p in registry.papers() if p.is_paper]
    assert len(refs) == len(papers)
    for p in papers:
        assert p.title in refs, p.letter
        ref = refs[p.title]
        assert ref["year"] == p.year, p.letter
        names = [f"{a['given-names']} {a['family-names']}" for a in ref["authors"]]
        assert ", ".join(names) == p.authors, p.letter
