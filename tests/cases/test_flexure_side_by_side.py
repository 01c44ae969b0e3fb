"""The side-by-side section of the flexure page (cases.flexure.side_by_side), on synthetic curves.

The reference: an "FE" curve on M = 0, ±0.1, …, ±0.4 N m and variants built from it with
known relative errors per mode and in ϕ at its load steps, and wild values at any other
step.  The worst differences must come back exactly, at the right ϕ, from the right mode
column, and only from the steps the two curves share.
"""

import numpy as np
import pytest

from cases.flexure import side_by_side as sb
from cases.flexure.curves import Curves

BASE = np.array([4.3, 20.5, 215.0, 1290.0])


def _fe(step: float = 0.1) -> Curves:
    m = np.round(np.arange(-0.4, 0.4 + step / 2, step), 12)
    phi = 1.6 * m - 0.3 * m**3
    f = BASE[None, :] * (1 + np.outer(m, [0.02, 0.9, 0.3, -0.6]))
    return Curves("FE", m, phi, f, 15351)


def _errors(m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Known relative errors per mode (n, 4) and of ϕ (n,) at the moments ``m``."""
    e = np.column_stack([0.01 * m / 0.4 + 0.002,              # worst +1.2 % at M = +0.4
                         -0.05 * (m / 0.4) ** 2 * (1 + m),    # worst −7 % at M = +0.4
                         0.002 - 0.001 * m,                   # worst +0.24 % at M = −0.4
                         np.where(np.isclose(m, -0.2), 0.03, 0.0)])  # +3 % at M = −0.2
    return e, np.where(np.isclose(m, -0.1), 0.02, -0.005)


def _variant(label: str = "SE-X", scale: float = 1.0) -> Curves:
    """A variant on a finer path (0.05 N m); off the FE steps its values are 10 times off."""
    fe, fine = _fe(), _fe(0.05)
    on = np.isclose(fine.moment[:, None], fe.moment[None, :]).any(axis=1)
    e, ephi = _errors(fine.moment)
    f = np.where(on[:, None], fine.frequencies * (1 + scale * e), 10 * fine.frequencies)
    phi = np.where(on, fine.phi * (1 + scale * ephi), 10 * fine.phi)
    return Curves(label, fine.moment, phi, f, 67)


def test_worst_pairs_steps_by_moment_and_modes_by_column():
    fe = _fe()
    w = sb.worst(_variant(), fe)
    assert w.steps == len(fe.moment)
    np.testing.assert_allclose(w.modes, [0.012, -0.07, 0.0024, 0.03], rtol=1e-12)
    phi = dict(zip(np.round(fe.moment, 6), fe.phi, strict=True))
    np.testing.assert_allclose(w.modes_at, [phi[0.4], phi[0.4], phi[-0.4], phi[-0.2]])
    assert w.phi == pytest.approx(0.02, rel=1e-12)
    assert w.phi_at == pytest.approx(phi[-0.1])
    # against itself every difference vanishes
    same = sb.worst(fe, fe)
    assert np.abs(same.modes).max() == 0.0 and same.phi == 0.0


def test_curves_without_a_common_step_are_refused():
    fe = _fe()
    shifted = Curves("SE-X", fe.moment + 0.05, fe.phi, fe.frequencies, 24)
    with pytest.raises(ValueError, match="no load step M in common"):
        sb.worst(shifted, fe)


def test_targets():
    w = sb.worst(_variant(scale=0.2), _fe())  # worst 1.4 % (mode 2), ϕ 0.4 %
    assert sb.meets(w)
    assert not sb.meets(sb.worst(_variant(), _fe()))


def test_table_rows_in_order_with_mesh_dofs_and_worst_cells():
    fe = _fe()
    short = Curves("NLB", fe.moment[2:-2], fe.phi[2:-2], fe.frequencies[2:-2], 24)
    curves = {"SE-CD": _variant("SE-CD"), "NLB": short, "FE": fe}
    rows = sb.table(curves, {"FE": "16×2×16 Q2 bricks", "SE-CD": "quarters"}, top=0.4)
    assert [r.split(" | ")[0] for r in rows[2:]] == ["| FE", "| SE-CD", "| NLB"]
    fe_row, cd_row, nlb_row = (r.split(" | ") for r in rows[2:])
    assert fe_row[2:4] == ["16×2×16 Q2 bricks", "15351"]
    assert fe_row[5] == "4.3 Hz (M = 0)"
    deg = {m: f"{np.degrees(p):+.1f}°" for m, p in zip(np.round(fe.moment, 6), fe.phi,
                                                         strict=True)}
    assert cd_row[3] == "67"
    assert cd_row[6] == f"-7.0 % ({deg[0.4]})"
    assert cd_row[8] == f"+3.0 % ({deg[-0.2]})"
    assert cd_row[9] == f"+2.0 % ({deg[-0.1]}) |"
    assert nlb_row[2] == "n/a" and nlb_row[4] == "n/a / n/a"  # no mesh given, path to ±0.2
    assert nlb_row[5].startswith("+0.0 %")


def test_fe_dofs_as_solidfe_counts_them():
    assert sb.fe_dofs((32, 2, 32)) == 61431  # Fig. 10's FE model (the page's DOF table)


def _collected(scale: float) -> sb.Collected:
    fe = _fe()
    curves = {"FE": fe, "SE-CD": _variant("SE-CD"), "SE-CDH": _variant("SE-CDH", scale)}
    return sb.Collected(curves, {}, (16, 2, 16), 0.4, 0.1, 1e-7)


def test_section_names_the_variants_that_meet_the_targets():
    text = "\n".join(sb.section(_collected(0.2), 4.0))
    assert "path): SE-CDH." in text
    assert "worst mode 2 -7.0 % → -1.4 %" in text
    assert "ϕ(M) +2.0 % → +0.4 %" in text
    assert "path): none of the variants." in "\n".join(sb.section(_collected(1.0), 4.0))


def test_splice_puts_the_section_before_the_discussion_and_replaces_it():
    page = "# T\n\n## Fig. 10\n\ntable\n\n## Discussion: ours against the paper\n\ntext\n"
    once = sb.splice(page, ["## All variants side by side", "a"])
    assert once.index(sb.BEGIN) > once.index("table")
    assert once.index(sb.END) < once.index("## Discussion")
    again = sb.splice(once, ["## All variants side by side", "b"])
    assert again == once.replace("\na\n", "\nb\n")


def test_figure_is_written(tmp_path):
    fe = _fe()
    curves = {"FE": fe, "SE-CD": _variant("SE-CD"), sb.PAGE_FE: _variant(sb.PAGE_FE, 0.1)}
    path = sb.figure(curves, tmp_path / "side.png")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _without(page: str, begin: str, end: str) -> str:
    return page[:page.index(begin)] + page[page.index(end) + len(end):]


def test_the_full_run_keeps_the_sections_of_their_own_commands():
    """`python -m cases flexure` renders the page without these two sections and keeps them."""
    from pathlib import Path

    from cases.flexure import higher_order_page as hp
    from cases.flexure.run import kept_sections

    page = (Path(__file__).resolve().parents[2] / "docs" / "cases" / "flexure.md").read_text()
    assert sb.BEGIN in page and hp.BEGIN in page
    rendered = _without(_without(page, sb.BEGIN, sb.END + "\n\n"), "\n\n" + hp.BEGIN, hp.END)
    assert sb.BEGIN not in rendered and hp.BEGIN not in rendered
    assert kept_sections(page, rendered) == page
    assert kept_sections("", rendered) == rendered  # a first run has nothing to keep
