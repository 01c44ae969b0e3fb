"""The optional higher-order strain energy item (/higher_order, schema 1.1, issue 17 item 2)."""

import itertools
import warnings

import h5py
import numpy as np
import pytest

from superelement import file as sef
from superelement.errors import SuperelementFileError
from superelement.higher_order import HigherOrderTerms, symmetrize
from tests.test_superelement_file import make_data


def make_terms(coordinates=(0, 2, 7), seed=4, scale=1.0):
    """Random fully symmetric C and Q on ``coordinates`` of e = (ε, η̄)."""
    rng = np.random.default_rng(seed)
    k = len(coordinates)
    return HigherOrderTerms(np.array(coordinates, np.int64),
                            scale * symmetrize(rng.standard_normal((k,) * 3)),
                            scale * symmetrize(rng.standard_normal((k,) * 4)),
                            "random test terms", np.linspace(0.01, 0.02, k))


def _with(data, terms):
    return sef.SuperelementData(**{**data.__dict__, "higher_order": terms})


def test_round_trip(tmp_path):
    terms = make_terms()
    path = sef.write(tmp_path / "se.h5", _with(make_data(), terms))
    with h5py.File(path) as f:
        assert f.attrs["schema_version"] == sef.SCHEMA_VERSION == "1.1"
        assert f["higher_order/coordinates"].dtype == np.int64
    back = sef.read(path).higher_order
    for name in ("coordinates", "cubic", "quartic", "range"):
        np.testing.assert_array_equal(getattr(back, name), getattr(terms, name))
    assert back.method == terms.method


def test_a_schema_1_0_file_is_quadratic_and_read_silently(tmp_path):
    path = sef.write(tmp_path / "se.h5", make_data())
    with h5py.File(path, "a") as f:
        assert "higher_order" not in f
        f.attrs["schema_version"] = "1.0"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert sef.read(path).higher_order is None


def test_with_higher_order_adds_replaces_and_removes(tmp_path):
    path = sef.write(tmp_path / "se.h5", make_data())
    out = sef.with_higher_order(path, make_terms(), out=tmp_path / "ho.h5")
    assert sef.read(path).higher_order is None
    np.testing.assert_array_equal(sef.read(out).higher_order.cubic, make_terms().cubic)
    sef.with_higher_order(out, make_terms((1,), seed=2))
    assert sef.read(out).higher_order.k == 1
    sef.with_higher_order(out, None)
    assert sef.read(out).higher_order is None
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ho.h5", "se.h5"]


def _damage(f, how):
    g = f["higher_order"]
    if how == "asymmetric":
        g["cubic"][0, 1, 2] += 1e-3
    elif how == "nan":
        g["quartic"][0, 0, 0, 0] = np.nan
    elif how == "shape":
        del g["quartic"]
        g["quartic"] = np.zeros((3, 3, 3))
    elif how == "index":
        g["coordinates"][2] = 6 + 4          # m = 4: e has 10 entries
    elif how == "order":
        g["coordinates"][...] = [2, 0, 7]
    elif how == "range":
        g.attrs["range"] = [0.01, 0.0, 0.02]
    elif how == "no_method":
        del g.attrs["method"]
    elif how == "no_cubic":
        del g["cubic"]
    elif how == "float_index":
        del g["coordinates"]
        g["coordinates"] = [0.0, 2.0, 7.0]


@pytest.mark.parametrize(("how", "words"), [
    ("asymmetric", "/higher_order/cubic is not fully symmetric"),
    ("nan", "/higher_order/quartic must hold finite numbers"),
    ("shape", "/higher_order/quartic has shape (3, 3, 3), expected (3, 3, 3, 3)"),
    ("index", "/higher_order/coordinates: index 10 is not a coordinate"),
    ("order", "strictly increasing"),
    ("range", "attribute 'range' must be 3 finite amplitudes > 0"),
    ("no_method", "/higher_order has no attribute 'method'"),
    ("no_cubic", "/higher_order/cubic is missing"),
    ("float_index", "/higher_order/coordinates must be a non-empty list of integer"),
])
def test_a_damaged_item_is_refused_with_file_and_item(tmp_path, how, words):
    path = sef.write(tmp_path / "se.h5", _with(make_data(), make_terms()))
    with h5py.File(path, "a") as f:
        _damage(f, how)
    with pytest.raises(SuperelementFileError) as err:
        sef.read(path)
    assert str(err.value).startswith(f"{path}: ") and words in str(err.value), str(err.value)


def test_symmetry_is_relative_to_the_largest_entry():
    terms = make_terms(scale=1e9)
    cubic = terms.cubic.copy()
    cubic[0, 1, 2] += 1e-3              # 1e-12 of the largest entry: round-off, accepted
    HigherOrderTerms(terms.coordinates, cubic, terms.quartic, "x", terms.range)
    cubic[0, 1, 2] += 1e2               # 1e-7: refused
    with pytest.raises(SuperelementFileError, match="not fully symmetric"):
        HigherOrderTerms(terms.coordinates, cubic, terms.quartic, "x", terms.range)


def test_energy_gradient_hessian_are_the_defined_polynomial():
    """U3+U4 by explicit sums; gradient and Hessian by central differences of it."""
    t = make_terms((0, 1, 3, 8))
    e = np.random.default_rng(7).standard_normal(4) * 0.3
    k = range(4)
    u = sum(t.cubic[a, b, c] * e[a] * e[b] * e[c] / 6.0
            for a, b, c in itertools.product(k, k, k))
    u += sum(t.quartic[a, b, c, d] * e[a] * e[b] * e[c] * e[d] / 24.0
             for a, b, c, d in itertools.product(k, k, k, k))
    assert t.energy(e) == pytest.approx(u, rel=1e-13)
    h = 1e-5
    grad = np.array([(t.energy(e + h * u_) - t.energy(e - h * u_)) / (2 * h) for u_ in np.eye(4)])
    np.testing.assert_allclose(t.gradient(e), grad, rtol=1e-8, atol=1e-10)
    hess = np.array([(t.gradient(e + h * u_) - t.gradient(e - h * u_)) / (2 * h)
                     for u_ in np.eye(4)])
    np.testing.assert_allclose(t.hessian(e), hess, rtol=1e-8, atol=1e-10)
    batch = np.stack([e, 2 * e, -e])
    np.testing.assert_allclose(t.energy(batch)[1], t.energy(2 * e), rtol=1e-14)
    np.testing.assert_allclose(t.hessian(batch)[2], t.hessian(-e), rtol=1e-14)
