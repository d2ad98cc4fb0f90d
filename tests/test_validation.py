"""wmr_pymoo.validation: one-line messages that name the key and print the value plainly; ranges;
memory estimates computed from their stated formulas."""
import numpy as np
import pytest

from wmr_pymoo import validation
from wmr_pymoo.validation import (RANGES, format_bytes, plain, require_finite_rows, require_int, require_number,
                                  require_quantity, require_run_fits, require_within)


def test_numpy_values_are_printed_as_plain_numbers():
    # the "(got np.float64(-1.0))": NumPy 2 reprs scalars with their type
    assert plain(np.float64(-1.0)) == "-1.0"
    assert plain(np.int64(3)) == "3"
    assert plain([np.float64(1.5), np.float64(2.0)]) == "[1.5, 2.0]"
    assert plain(np.array([[1.0, 2.0]])) == "[[1.0, 2.0]]"
    assert plain(0.1) == "0.1"  # full precision: repr round-trips


def test_long_values_are_cut_and_say_how_many_items():
    vertices = [[float(i), float(i)] for i in range(5000)]  # about 100 kB printed in full
    text = plain(vertices)
    assert len(text) <= validation.MAX_VALUE_CHARS + len(" ... (5000 items)")
    assert text.endswith("(5000 items)") and text.startswith("[[0.0, 0.0], [1.0, 1.0]")


def test_an_int_too_large_for_a_float_is_refused_not_an_overflow():
    with pytest.raises(ValueError, match=r"^limits\.v_max: expected a finite number"):
        require_number("limits.v_max", 10 ** 400, 0.0, 1.0)


@pytest.mark.parametrize("value", [True, 1.5, "3", None, np.float64(2.0)])
def test_require_int_refuses_non_integers(value):
    with pytest.raises(ValueError, match=r"^seed: expected an integer >= 0 \(got "):
        require_int("seed", value, 0)


def test_range_ends_are_inclusive_and_messages_give_the_unit():
    low, high, unit = RANGES["tau_max"]
    assert require_quantity("robot.tau_max", high, "tau_max") == high
    assert require_quantity("robot.tau_max", low, "tau_max") == low
    with pytest.raises(ValueError) as err:
        require_quantity("robot.tau_max", high * (1 + 1e-9), "tau_max")
    assert str(err.value).startswith("robot.tau_max: expected a number in [1e-06, 1e+06] N*m (got ")
    with pytest.raises(ValueError, match=r"\(got nan\)"):
        require_number("x", float("nan"))


def test_require_number_open_lower_end():
    with pytest.raises(ValueError, match=r"in \(0, 1000\]"):
        require_number("--fps", 0.0, 0.0, 1000.0, low_open=True)
    assert require_number("--fps", 1e-9, 0.0, 1000.0, low_open=True) == 1e-9


def test_finite_rows_and_bounds_name_row_and_column():
    X = np.zeros((3, 4))
    X[2, 1] = np.inf
    with pytest.raises(ValueError, match=r"^X\[2, 1\]: expected finite values \(1 are not\) \(got inf\)"):
        require_finite_rows("X", X)
    xl, xu = np.zeros(4), np.ones(4)
    X[2, 1] = 0.0
    X[1, 3] = -0.5
    with pytest.raises(ValueError, match=r"^X\[1, 3\]: outside the bounds \[0.0, 1.0\]"):
        require_within("X", X, xl, xu)
    require_within("X", X.clip(0, 1) + 1e-12, xl, xu)  # round-off beyond a bound is tolerated


def test_memory_estimates_follow_their_formulas():
    limit = validation.memory_limit()
    assert limit <= validation.MEMORY_CAP
    # survival: (2 pop)^2 doubles; pop 100,000 -> 8 * 4e10 B = 298.0 GiB
    with pytest.raises(ValueError) as err:
        require_run_fits(100_000, 100, 2, keys={"pop_size": "--pop"})
    assert str(err.value).startswith("--pop: too large:") and f"{format_bytes(8 * (2e5) ** 2)}" in str(err.value)
    assert format_bytes(8 * (2e5) ** 2) == "298.0 GiB"
    # evaluation: pop x samples x (330 + 20 per obstacle) B; 100 x 1e6 x 370 = 34.5 GiB
    with pytest.raises(ValueError, match=r"^--samples: too large: evaluating 100 trajectories of 1000000 samples "
                                         r"would need 34\.5 GiB"):
        require_run_fits(100, 10 ** 6, 2, keys={"n_samples": "--samples"})
    # export: 1100 B per sample; 1e7 -> 10.2 GiB
    with pytest.raises(ValueError, match=r"^export_samples: too large: .* 10\.2 GiB"):
        require_run_fits(100, 100, 2, export_samples=10 ** 7)
    require_run_fits(100, 100, 9, export_samples=2000)  # the defaults fit: 3 MB and 2 MB
