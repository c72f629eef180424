"""hw.dropouts.Dropouts against its definition, over random read sequences."""

from hypothesis import given
from hypothesis import strategies as st

from hw.dropouts import GARBLED_IN_A_ROW, MISSING_AFTER, Dropouts


@given(st.lists(st.booleans(), max_size=40))
def test_missing_after_that_many_unanswered_reads_in_a_row(answers):
    record = Dropouts(["a", "b"])
    run, gone_at = 0, None
    for k, answered in enumerate(answers):
        went = record.read("a", answered, float(k))
        run = 0 if answered else run + 1
        expected = gone_at is None and run == MISSING_AFTER
        assert went == expected
        if went:
            gone_at = float(k)
    assert record.missing.get("a") == gone_at and "b" not in record.missing


def test_probes_take_turns_and_name_what_answers():
    record = Dropouts(["a", "b", "c"])
    for joint in ("c", "a"):
        for _ in range(MISSING_AFTER):
            record.read(joint, False, 1.0)
    assert [record.next_probe() for _ in range(4)] == ["a", "c", "a", "c"]
    assert not record.probed("a", 1200, False, expected=1060)  # another model
    assert record.wrong_model == {"a": 1200}
    for _ in range(GARBLED_IN_A_ROW):
        assert not record.probed("c", None, True, expected=1200)
    assert record.collided("c") and not record.collided("a")
    assert record.probed("a", 1060, False, expected=1060)
    record.back("a")
    assert list(record.missing) == ["c"] and "a" not in record.wrong_model
