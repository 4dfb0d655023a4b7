"""Compatibility re-exports of the reader helpers, which live by topic in :mod:`._files` (paths,
bytes, atomic writes), :mod:`._encoding` (text decoding), :mod:`._table` (the table engine) and
:mod:`._columns` (column names, units, log columns, masking).  New code imports from those."""

from __future__ import annotations

from ._columns import mask_nonfinite, normalise_name, number_and_unit, parse_column, resolve_unit, unit_from_name, unlog
from ._encoding import decode_bytes, encoding_hint, read_text
from ._files import atomic_write, check_path, output_path, read_bytes
from ._table import (Table, is_numeric_row, looks_like_units, parse_table, read_table, sniff_delimiter, split,
                     split_header, to_float)

__all__ = ["check_path", "read_bytes", "output_path", "atomic_write", "read_text", "decode_bytes", "read_table",
           "Table", "parse_column", "unlog", "number_and_unit", "split_header", "encoding_hint", "parse_table",
           "normalise_name", "resolve_unit", "mask_nonfinite", "unit_from_name", "sniff_delimiter", "split",
           "to_float", "is_numeric_row", "looks_like_units"]
