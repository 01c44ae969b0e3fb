"""cases.common.splice_section: the one splice of the generated page sections."""

from cases.common import splice_section

B, E = "<!-- s:begin -->", "<!-- s:end -->"


def test_replaces_between_the_markers_only():
    page = f"head\n{B}\nold\n{E}\ntail\n"
    assert splice_section(page, B, E, ["new", "", "x"]) == f"head\n{B}\nnew\n\nx\n{E}\ntail\n"


def test_inserts_before_or_after_an_anchor_or_at_the_end():
    page = "# T\n\n## A\n\na\n\n## B\n"
    before = splice_section(page, B, E, ["s"], before="## B")
    assert before == f"# T\n\n## A\n\na\n\n{B}\ns\n{E}\n\n## B\n"
    after = splice_section(page, B, E, ["s"], after="a\n")
    assert after == f"# T\n\n## A\n\na\n\n\n{B}\ns\n{E}\n## B\n"
    assert splice_section(page, B, E, ["s"], before="## C") == page + f"{B}\ns\n{E}\n\n"
    assert splice_section(page, B, E, ["s"], after="## C") == page + f"\n\n{B}\ns\n{E}"
    assert splice_section(before, B, E, ["t"], before="## B") == before.replace("\ns\n", "\nt\n")
