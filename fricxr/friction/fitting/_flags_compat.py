"""Stand-in for :class:`fricxr.flags.Flags` until the shared helper is merged (same API)."""

from __future__ import annotations

import numpy as np


class Flags:
    def __init__(self, variable, long_name, names):
        self.variable, self.long_name, self.names = variable, long_name, tuple(names)

    def bit(self, name):
        return 1 << self.names.index(name)

    def names_of(self, value):
        return [n for i, n in enumerate(self.names) if int(value) & (1 << i)]

    def any(self, values, *names):
        mask = sum(self.bit(n) for n in (names or self.names))
        return (np.asarray(values).astype(np.int64) & mask) != 0

    def attach(self, ds, values, booleans=True):
        import xarray as xr

        da = values if isinstance(values, xr.DataArray) else xr.DataArray(values)
        ds = ds.copy()
        ds[self.variable] = da.astype(np.int32).assign_attrs(
            long_name=self.long_name, flag_masks=np.array([1 << i for i in range(len(self.names))], np.int32),
            flag_meanings=" ".join(self.names))
        if booleans:
            for n in self.names:
                ds[f"flag_{n}"] = (da.astype(np.int64) & self.bit(n)) != 0
        return ds
