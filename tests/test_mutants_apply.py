"""Every physics mutant of tests/mutants.py still applies: its text occurs exactly once."""

from pathlib import Path

import pytest

from mutants import MUTANTS

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("mutant", MUTANTS, ids=[m.name for m in MUTANTS])
def test_mutant_text_occurs_exactly_once(mutant):
    text = (ROOT / mutant.path).read_text()
    assert text.count(mutant.old) == 1, f"{mutant.path}: the mutant's text must occur once"
    assert mutant.old != mutant.new
    for test in mutant.tests:  # the tests it names exist (a file, or a test in it)
        path, _, name = test.partition("::")
        assert (ROOT / path).is_file()
        if name:
            assert f"def {name.split('[')[0]}(" in (ROOT / path).read_text()
