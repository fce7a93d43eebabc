"""Every command's help explains itself (issue 38, item 7): every argument has a help line, every
subcommand a one-line purpose, a description and an example, and no help names its default twice;
a LIGGGHTS output folder given as a run says how to convert it. Parsers are built in-process."""
import argparse
import re

import pytest

EXAMPLE = re.compile(r"^  (python -m \w+|heapdip-post|yade -n -x yade_scripts/heap\.py) \S", re.M)


def _parsers():
    from heapcore.__main__ import parser as heapcore_parser
    from liggghts_adapter.__main__ import parser as liggghts_parser
    from postprocess.cli import parser as post_parser
    from refsolver.cli import parser as refsolver_parser
    from yade_scripts.heap import parser as yade_parser
    return {"heapdip-post": post_parser(), "refsolver": refsolver_parser(), "heapcore": heapcore_parser(),
            "liggghts_adapter": liggghts_parser(), "heap.py": yade_parser()}


def _walk(ap, name):
    """(name, parser) of ap and of each of its subcommands, depth first."""
    yield name, ap
    for action in ap._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub_name, sub in action.choices.items():
                yield from _walk(sub, f"{name} {sub_name}")


def _all():
    return [(name, p) for top, ap in _parsers().items() for name, p in _walk(ap, top)]


def _helped(parser, action) -> str:
    """The help text of an action as --help prints it ('%(default)s' expanded)."""
    return parser._get_formatter()._expand_help(action) if action.help else ""


def _skip(action) -> bool:
    return "-h" in action.option_strings or "--version" in action.option_strings


@pytest.fixture(scope="module")
def parsers():
    return _all()


def test_every_argument_has_a_help_line(parsers):
    missing = [f"{name}: {'/'.join(a.option_strings) or a.dest}" for name, p in parsers for a in p._actions
               if not _skip(a) and not _helped(p, a).strip()]
    assert not missing, f"arguments without a help line: {missing}"


def test_positional_arguments_and_shape_and_seed_have_help(parsers):
    """The ones the issue names: run, runs, out, and synthetic's --shape and --seed."""
    by_name = dict(parsers)
    for cmd, dest in [("heapdip-post profile", "run"), ("heapdip-post plot", "runs"), ("heapdip-post synthetic", "out"),
                      ("heapdip-post synthetic", "shape"), ("heapdip-post synthetic", "seed"),
                      ("heapdip-post check", "runs"), ("refsolver resume", "dir"), ("heapcore sweep", "file")]:
        action = next(a for a in by_name[cmd]._actions if a.dest == dest)
        assert _helped(by_name[cmd], action).strip(), (cmd, dest)


def test_every_subcommand_has_a_purpose_a_description_and_an_example(parsers):
    for name, p in parsers:
        for action in p._actions:
            if not isinstance(action, argparse._SubParsersAction):
                continue
            assert action.help, f"{name}: its subcommands action has no help"
            purposes = {c.dest: c.help for c in action._choices_actions}
            for sub_name, sub in action.choices.items():
                assert purposes.get(sub_name), f"{name} {sub_name}: no one-line purpose in {name} --help"
                assert "\n" not in purposes[sub_name]
                assert sub.description, f"{name} {sub_name}: no description"
                assert sub.epilog and "example" in sub.epilog and EXAMPLE.search(sub.epilog), \
                    f"{name} {sub_name}: no example command in its epilog: {sub.epilog!r}"
    for name, p in parsers:
        if " " not in name:  # the commands themselves
            assert p.description and p.epilog and EXAMPLE.search(p.epilog), f"{name}: no description or example"


def test_examples_keep_their_lines(parsers):
    """An example command is printed as typed, one a line, not rewrapped into the text."""
    for name, p in parsers:
        text = p.format_help()
        for line in (p.epilog or "").splitlines():
            if line.startswith("  "):
                assert line in text.splitlines(), f"{name}: example line rewrapped: {line!r}"


def test_no_help_names_its_default_twice(parsers):
    twice = [f"{name}: {'/'.join(a.option_strings) or a.dest}: {_helped(p, a)}" for name, p in parsers
             for a in p._actions if len(re.findall(r"\bdefault\b", _helped(p, a), re.I)) > 1]
    assert not twice, twice
    refsolver_run = dict(parsers)["refsolver run"]
    mu_base = next(a for a in refsolver_run._actions if a.dest == "mu_base")
    assert _helped(refsolver_run, mu_base).count("default") == 1
    assert not [a for _, p in parsers for a in p._actions if re.search(r"\(default (None|)\)", _helped(p, a))]


def test_profile_of_liggghts_output_points_at_the_conversion(tmp_path, capsys):
    """A LIGGGHTS output folder (heap.dump, no run.json) is not a run directory: the one-line error
    says so and names the command that converts it."""
    from postprocess.cli import main
    raw = tmp_path / "lig-300.liggghts"
    raw.mkdir()
    (raw / "heap.dump").write_text("ITEM: TIMESTEP\n0\n")
    (raw / "log.lammps").write_text("")
    assert main(["profile", str(raw)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "not a heapdip run directory" in err, err
    assert f"heapdip-post liggghts {raw} OUT" in err, err
    other = tmp_path / "notes"
    other.mkdir()
    (other / "keep.txt").write_text("mine")
    assert main(["profile", str(other)]) == 1
    err = capsys.readouterr().err
    assert err.strip().endswith("run.json: missing (not a heapdip run directory)"), err
