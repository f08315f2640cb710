"""Flight.to_pandas: every column in a DataFrame; a clear ImportError without pandas."""

import sys

import numpy as np
import pytest

import rocketsim


def test_to_pandas_has_every_column(paper_flight):
    pd = pytest.importorskip("pandas")
    df = paper_flight.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == rocketsim.column_names()
    assert len(df) == len(paper_flight)
    np.testing.assert_array_equal(df["time_s"].to_numpy(), paper_flight.time)
    np.testing.assert_array_equal(df[["x_m", "y_m", "z_m"]].to_numpy(), paper_flight.position)
    core = paper_flight.bodies["vehicle"].to_pandas()
    assert core.shape == df.shape


def test_to_pandas_without_pandas_says_how_to_get_it(paper_flight, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match=r"to_pandas needs pandas: pip install pandas"):
        paper_flight.to_pandas()
