"""The registry pinned: paper and item lookups with their one-line errors, the validation of a
paper's declarations (on planted packages), the table order of item IDs against a literal
key, computing an item and its negative control, and the per-process memo of shared sweeps
(its key and its least-recently-used eviction)."""

from __future__ import annotations

import sys
import types
from dataclasses import dataclass

import pytest

from repro import registry as G
from repro.registry import Control, Item, Paper, RegistryError


@pytest.fixture
def planted(monkeypatch):
    """``plant(letter, paper, items)``: a package ``fake_<letter>`` whose items module
    declares them, added to PAPERS (caches cleared before and after)."""
    G.paper.cache_clear()
    G.paper_items.cache_clear()

    def plant(letter, paper=None, items=(), missing=False):
        pkg = f"fake_pkg_{letter}"
        if not missing:
            mod = types.ModuleType(f"{pkg}.items")
            if paper is not None:
                mod.PAPER = paper
            mod.ITEMS = tuple(items)
            monkeypatch.setitem(sys.modules, pkg, types.ModuleType(pkg))
            monkeypatch.setitem(sys.modules, f"{pkg}.items", mod)
        monkeypatch.setattr(G, "PAPERS", (*G.PAPERS, (letter, pkg)))
        G.paper.cache_clear()
        G.paper_items.cache_clear()

    yield plant
    G.paper.cache_clear()
    G.paper_items.cache_clear()


@dataclass(frozen=True)
class Cfg:
    k: int = 1


def _compute(cfg, n):
    return {"k": cfg.k, "n": n}


# --------------------------------------------------------------------------- papers

def test_letters_and_papers_in_tutorial_order():
    assert G.letters() == ("W", "M", "K", "P", "T", "H")
    ps = G.papers()
    assert [p.letter for p in ps] == list(G.letters())
    assert not ps[0].is_paper and all(p.is_paper for p in ps[1:])
    assert G.paper("H") is G.paper("H")  # cached


def test_paper_fields_and_is_paper():
    p = Paper("X", "09_x", "short")
    assert (p.authors, p.title, p.venue, p.year, p.from_text) == ("", "", "", None, "")
    assert not p.is_paper and Paper("X", "n", "s", title="T").is_paper


def test_unknown_paper_is_one_line(refuses):
    refuses(lambda: G.paper("Q"), RegistryError, r"^no paper 'Q'; papers: W, M, K, P, T, H$")


def test_a_paper_whose_items_module_cannot_be_imported(planted, refuses):
    planted("Y", missing=True)
    refuses(lambda: G.paper("Y"), RegistryError, r"^paper Y: cannot import fake_pkg_Y\.items")


def test_a_paper_must_declare_its_own_paper(planted, refuses):
    planted("Y", paper=Paper("Z", "n", "s"))
    refuses(lambda: G.paper("Y"), RegistryError,
            r"^paper Y: its items module defines no PAPER with letter 'Y'$")
    planted("V", paper="not a paper")
    refuses(lambda: G.paper("V"), RegistryError, "^paper V: its items module defines no PAPER")
    planted("U")
    refuses(lambda: G.paper("U"), RegistryError, "^paper U: its items module defines no PAPER")
    planted("S", paper=Paper("S", "n", "s"))
    assert G.paper("S").letter == "S"


# --------------------------------------------------------------------------- items

@pytest.mark.parametrize("items, match", [
    (["Y-1"], "^paper Y: ITEMS holds str, not Item$"),
    ([Item("Z-1")], "^paper Y: item Z-1 does not start with Y-$"),
    ([Item("Y-1"), Item("Y-1")], "^paper Y: item Y-1 declared twice$"),
    ([Item("Y-1", compute=_compute)], "^Y-1: an item function needs its default config$"),
    ([Item("Y-1", figure="f")], "^Y-1: a gallery figure needs its caption and vice versa$"),
    ([Item("Y-1", caption="c")], "^Y-1: a gallery figure needs its caption"),
])
def test_item_declarations_are_validated(planted, items, match, refuses):
    planted("Y", Paper("Y", "n", "s"), items)
    refuses(lambda: G.paper_items("Y"), RegistryError, match)


def test_items_are_sorted_into_table_order(planted):
    its = [Item("Y-C1"), Item("Y-F10"), Item("Y-F2"), Item("Y-T1"), Item("Y-M1"),
           Item("Y-A1", figure="f", caption="c"), Item("Y-Q"), Item("Y-F2b")]
    planted("Y", Paper("Y", "n", "s"), its)
    assert [i.id for i in G.paper_items("Y")] == ["Y-T1", "Y-F2", "Y-F2b", "Y-F10", "Y-A1",
                                                  "Y-M1", "Y-C1", "Y-Q"]
    assert G.items("Y") == list(G.paper_items("Y"))
    assert G.paper_items("Y") is G.paper_items("Y")


def test_items_of_every_paper_in_order():
    every = G.items()
    assert every == [it for L in G.letters() for it in G.paper_items(L)]
    assert every[0].letter == "W" and {it.letter for it in every} == set(G.letters())
    assert [it.id for it in every] == sorted((it.id for it in every), key=G.item_order)


def test_item_lookup_and_its_errors(refuses):
    it = G.item("H-F1")
    assert it.id == "H-F1" and it.letter == "H"
    refuses(lambda: G.item("Q-F1"), RegistryError,
            r"^no item 'Q-F1': no paper 'Q' \(papers: W, M, K, P, T, H\)$")
    refuses(lambda: G.item("H-Z9"), RegistryError, r"^no item 'H-Z9'; items of H: H-")
    refuses(lambda: G.item("nodash"), RegistryError, r"^no item 'nodash': no paper 'nodash'")


def test_item_defaults_and_default_config(refuses):
    it = Item("X-1")
    assert (it.compute, it.config, it.n_seeds, it.figure, it.caption, it.seconds, it.control,
            it.animation, it.extra) == (None, None, 1, None, None, 0.0, None, None, {})
    assert it.letter == "X" and Item("X-F5/F6").letter == "X" and Item("AB-1-2").letter == "AB"
    refuses(lambda: it.default_config(), RegistryError,
            r"^X-1: no default config \(not computed by an item function\)$")
    assert Item("X-1", config=Cfg).default_config() == Cfg()


def _order_literal(item_id, letters=("W", "M", "K", "P", "T", "H")):
    letter, rest = (item_id.split("-", 1) + [""])[:2]
    kind = "".join(ch for ch in rest[:len(rest) - len(rest.lstrip("ABCDEFGHIJKLMNOPQRSTUVWXYZ"))])
    digits = ""
    for ch in rest[len(kind):]:
        if not ch.isdigit():
            break
        digits += ch
    if not kind:
        kind, num = rest, 0
    else:
        num = int(digits) if digits else 0
    rank = {"T": 0, "F": 1, "A": 2, "M": 3, "C": 4}.get(kind, 5)
    pos = letters.index(letter) if letter in letters else len(letters)
    return (pos, rank, num, item_id)


@pytest.mark.parametrize("item_id", ["W-F1", "M-T1", "M-F2", "M-F12/F13", "M-C1", "K-F3",
                                     "P-C2", "T-F4/setup", "T-A2", "H-T1-sim", "H-WPG", "H-M1",
                                     "Q-F1", "X", "M-", "M-f3", "M-SM", "T-C3", "P-F10"])
def test_item_order_is_paper_kind_number_then_id(item_id):
    assert G.item_order(item_id) == _order_literal(item_id)


def test_item_order_by_hand():
    ids = ["H-T1", "M-F12/F13", "P-C1", "M-C1", "M-F2", "W-F1", "M-T1", "K-F1", "T-M1",
           "M-F9/F10", "H-WPG", "Q-1", "M-A1", "M-M1", "M-SM"]
    assert sorted(ids, key=G.item_order) == [
        "W-F1", "M-T1", "M-F2", "M-F9/F10", "M-F12/F13", "M-A1", "M-M1", "M-C1", "M-SM",
        "K-F1", "P-C1", "T-M1", "H-T1", "H-WPG", "Q-1"]
    assert G.item_order("M-F2") == (1, 1, 2, "M-F2")
    assert G.item_order("H-WPG") == (5, 5, 0, "H-WPG")


# --------------------------------------------------------------------------- computing

def test_compute_and_compute_control(planted, monkeypatch, refuses):
    ctl = Control(config=lambda c: Cfg(k=c.k + 10), n_seeds=2)
    planted("Y", Paper("Y", "n", "s"), [
        Item("Y-1", compute=_compute, config=Cfg, n_seeds=3, control=ctl),
        Item("Y-2", compute=_compute, config=Cfg, n_seeds=4, control=Control(
            config=lambda c: Cfg(k=-c.k))),
        Item("Y-3", n_seeds=2), Item("Y-4", compute=_compute, config=Cfg)])
    assert G.compute("Y-1") == {"k": 1, "n": 3}
    assert G.compute("Y-1", Cfg(k=5)) == {"k": 5, "n": 3}
    assert G.compute("Y-1", n_seeds=7) == {"k": 1, "n": 7}
    assert G.compute("Y-1", Cfg(k=5), 0) == {"k": 5, "n": 0}
    assert G.compute_control("Y-1") == {"k": 11, "n": 2}
    assert G.compute_control("Y-1", Cfg(k=5)) == {"k": 15, "n": 2}
    assert G.compute_control("Y-1", n_seeds=9) == {"k": 11, "n": 9}
    assert G.compute_control("Y-2") == {"k": -1, "n": 4}  # the item's seed count by default
    monkeypatch.setenv("REPRO_SCALE", "3")
    assert G.compute("Y-1") == {"k": 1, "n": 9}
    assert G.compute_control("Y-1") == {"k": 11, "n": 6}
    assert G.compute_control("Y-2") == {"k": -1, "n": 12}
    assert G.compute("Y-1", n_seeds=2) == {"k": 1, "n": 2}  # an explicit count is not scaled
    refuses(lambda: G.compute("Y-3"), RegistryError,
            r"^Y-3: has no item function \(recorded by its notebook only\)$")
    refuses(lambda: G.compute_control("Y-4"), RegistryError,
            "^Y-4: declares no negative control$")


def test_control_defaults():
    c = Control(config=lambda c: c)
    assert c.n_seeds is None


# --------------------------------------------------------------------------- shared sweeps

def test_shared_memoises_by_function_and_content(monkeypatch):
    monkeypatch.setattr(G, "_SHARED", G.OrderedDict())
    calls = []

    @G.shared
    def sweep(cfg, n, tag="a"):
        calls.append((cfg, n, tag))
        return [cfg.k, n, tag]

    @G.shared
    def other(cfg, n, tag="a"):
        calls.append(("other", n))
        return "o"

    a = sweep(Cfg(), 2)
    assert sweep(Cfg(), 2) is a and calls == [(Cfg(), 2, "a")]  # equal content: memoised
    sweep(Cfg(k=2), 2)
    sweep(Cfg(), 3)
    sweep(Cfg(), 2, tag="b")
    sweep(Cfg(), 2, "a")  # positional is another key than the default
    other(Cfg(), 2)
    assert len(calls) == 6 and sweep.__name__ == "sweep"
    sweep.cache_clear()
    sweep(Cfg(), 2)
    assert len(calls) == 7


def test_shared_keeps_the_most_recently_used_sweeps(monkeypatch):
    monkeypatch.setattr(G, "_SHARED", G.OrderedDict())
    monkeypatch.setattr(G, "SHARED_SIZE", 3)
    calls = []

    @G.shared
    def sweep(n):
        calls.append(n)
        return n

    for n in (1, 2, 3):
        sweep(n)
    sweep(1)  # 1 is now the most recent; 2 the least
    sweep(4)  # evicts 2
    assert calls == [1, 2, 3, 4] and len(G._SHARED) == 3
    sweep(1)
    sweep(3)
    assert calls == [1, 2, 3, 4]
    sweep(2)
    assert calls == [1, 2, 3, 4, 2]
    assert G.SHARED_SIZE == 3 and len(G._SHARED) == 3


def test_shared_size_default():
    assert G.SHARED_SIZE == 128


def test_item_lookup_splits_at_the_first_dash_and_lists_the_papers_items():
    assert G.item("H-T1-sim").id == "H-T1-sim"  # a second '-' is part of the ID
    with pytest.raises(RegistryError) as e:
        G.item("H-ZZ")
    ids = [it.id for it in G.paper_items("H")]
    assert str(e.value) == f"no item 'H-ZZ'; items of H: {', '.join(ids)}"
    assert ids[:2] == ["H-T1", "H-T1-sim"]
