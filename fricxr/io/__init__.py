"""fricxr.io: readers of instrument exports and the netCDF archive.

Every reader goes through one front door (:mod:`fricxr.io.detect`: the content, then the layout,
decide which reader and format; ``format=`` forces one; what was decided is in ``attrs['read_as']``),
takes the layout vocabulary of :class:`ReadOptions` (``dx``, ``nodata``, ``x_unit``/``y_unit``/
``height_unit``, ``layout='wide'``, ``sheet``) for what the file does not state, checks the file (missing, directory, empty, truncated), converts to the
SI data model of :mod:`fricxr.schema` at the edge, masks bad points with a
:class:`~fricxr.DataQualityWarning` instead of dropping them, and records
provenance (source file, SHA-256, parameters) in the attrs.  Text readers detect the
encoding, take ``#`` comment headers, preambles (kept as ``meta_<key>`` attrs),
headerless files with ``columns=`` and log10 columns.

The archive: :func:`to_netcdf` writes a Dataset, a DataTree or a dict of stage ->
product atomically (``overwrite=True`` to replace a file); :func:`open_dataset` and
:func:`open_datatree` read it back exactly, without deserialising anything but JSON.
"""

from .dma import detect_dma_format, read_dma, read_master_curve, read_shift_table
from .profile import find_plates, read_profile, read_topography
from .friction import read_friction
from .netcdf import list_groups, open_dataset, open_datatree, to_netcdf
from .psd import read_psd
from . import detect
from .options import ReadOptions

__all__ = ["read_dma", "read_shift_table", "read_master_curve", "detect_dma_format",
           "read_profile", "read_topography", "find_plates", "read_friction",
           "open_dataset", "open_datatree", "list_groups", "to_netcdf", "read_psd", "ReadOptions", "detect"]
