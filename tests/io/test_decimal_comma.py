"""Decimal commas (European exports): any table of numbers reads the same with ',' as with '.' as decimal mark."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fricxr.io._table import read_table

finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False).map(lambda v: round(v, 6))


@settings(max_examples=200, deadline=None)
@given(st.integers(2, 4).flatmap(lambda n: st.lists(st.lists(finite, min_size=n, max_size=n), min_size=3, max_size=12)),
       st.sampled_from([";", "\t", "  "]), st.booleans())
def test_comma_table_equals_point_table(rows, sep, exponent):
    n = len(rows[0])
    header = sep.join(f"col{j}" for j in range(n))
    fmt = "{:.6e}" if exponent else "{:.6f}"
    body = "\n".join(sep.join(fmt.format(v) for v in row) for row in rows) + "\n"
    points = read_table(header + "\n" + body, "points.txt")
    commas = read_table(header + "\n" + body.replace(".", ","), "commas.txt")
    np.testing.assert_array_equal(commas.data, points.data)
    assert commas.names == points.names and "decimal commas read as decimal points" in commas.notes
    assert "decimal commas read as decimal points" not in points.notes


def test_comma_separated_columns_are_never_taken_for_decimal_commas():
    table = read_table("a,b,c\n1,2,3\n4,5,6\n7,8,9\n", "csv.txt")
    np.testing.assert_array_equal(table.data, [[1, 2, 3], [4, 5, 6], [7, 8, 9]])
    assert table.notes == []
    spaced = read_table("a, b, c\n1, 2, 3\n4, 5, 6\n7, 8, 9\n", "spaced.txt")
    np.testing.assert_array_equal(spaced.data, table.data)
