"""HDF5 trajectory files: static per-particle data plus one row per output frame.

Layout of a file (N particles, T frames):
    time           (T,)          float64   units "s"
    particle_type  (N,)          int32     units "1"
    mass           (N,)          float64   units "kg"
    <static>       (N,)          as given  units as given (constants of the scene: the body index, ...)
    <field>        (T, N, *shape) dtype    units as given
File attributes: `units` (JSON dataset -> unit), `particle_type_names` (JSON code -> name, when given)
and the caller's `attrs`.

The file is flushed after every frame and written without SWMR, so a run killed between frames
(even by SIGKILL) leaves a file any HDF5 reader opens, holding every frame written so far.
`time` is extended last in each frame: it marks which rows are complete.
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING

import h5py
import numpy as np

from torchsph.io import _to_numpy

if TYPE_CHECKING:
    from typing_extensions import Self  # typing.Self needs Python 3.11

_STATIC = ("time", "particle_type", "mass")
_RESERVED_FIELDS = (*_STATIC, "attrs")  # "attrs" is a key of read_trajectory's result
_RESERVED_ATTRS = ("units", "particle_type_names")


class TrajectoryWriter:
    """Appends frames of per-particle fields to a new HDF5 file.

    path: the .h5 file to create; an existing file is never overwritten (FileExistsError).
    particle_type: (N,) integer array (numpy or torch), stored as int32 `particle_type`.
    mass: (N,) particle masses, stored as float64 `mass`.
    fields: output name -> (per-particle shape, units), e.g. {"position": ((2,), "m"),
        "density": ((), "kg/m^3")}; each becomes a dataset (T, N, *shape) growing along T,
        one frame per chunk.
    attrs: file attributes (strings, numbers, arrays; a dict is stored as a JSON string).
    particle_type_names: code -> name, stored as the JSON file attribute `particle_type_names`.
    static: more per-particle constants, name -> ((N, ...) array, units), written once (attribute
        `static` = 1 on the dataset).
    dtype: the dtype of every field dataset (`time` is always float64).
    """

    def __init__(self, path, particle_type, mass, fields: dict[str, tuple[tuple[int, ...], str]],
                 attrs: dict[str, object] | None = None,
                 particle_type_names: dict[int, str] | None = None, dtype=np.float32,
                 static: dict[str, tuple[object, str]] | None = None):
        self.path = Path(path)
        ptype = _to_numpy(particle_type)
        mass = _to_numpy(mass)
        if ptype.ndim != 1 or ptype.shape[0] == 0:
            raise ValueError(f"particle_type must have shape (N,) with N > 0, got {ptype.shape}")
        if not np.issubdtype(ptype.dtype, np.integer):
            raise TypeError(f"particle_type must be an integer array, got dtype {ptype.dtype}")
        n = ptype.shape[0]
        if mass.shape != (n,):
            raise ValueError(f"mass must have shape ({n},) like particle_type, got {mass.shape}")
        self._shapes: dict[str, tuple[int, ...]] = {}
        units = {"time": "s", "particle_type": "1", "mass": "kg"}
        self._static = {}
        for name, (values, unit) in (static or {}).items():
            values = _to_numpy(values)
            if name in _RESERVED_FIELDS or name in fields:
                raise ValueError(f"static name {name!r} is reserved or a field")
            if values.shape[:1] != (n,):
                raise ValueError(f"static {name!r} must have shape ({n}, ...), got {values.shape}")
            self._static[name] = values
            units[name] = str(unit)
        for name, (shape, unit) in fields.items():
            if name in _RESERVED_FIELDS:
                raise ValueError(f"field name {name!r} is reserved")
            shape = (shape,) if isinstance(shape, int) else tuple(int(s) for s in shape)
            self._shapes[name] = shape
            units[name] = str(unit)
        attrs = dict(attrs or {})
        for key in _RESERVED_ATTRS:
            if key in attrs:
                raise ValueError(f"attribute {key!r} is written by the writer itself")
        self.n_particles = n
        self.dtype = np.dtype(dtype)
        if self.path.exists():
            raise FileExistsError(f"refusing to overwrite existing trajectory file {self.path}")
        # "x" also refuses if another process creates the file meanwhile
        self._file = h5py.File(self.path, "x")
        try:
            self._init_file(ptype, mass, units, attrs, particle_type_names)
        except BaseException:
            # leave no half-initialised file behind
            self._file.close()
            self.path.unlink(missing_ok=True)
            raise
        self._last_time = -math.inf
        self._n_frames = 0

    def _init_file(self, ptype, mass, units, attrs, particle_type_names):
        f, n = self._file, self.n_particles
        for key, value in attrs.items():
            if isinstance(value, dict):
                value = json.dumps(value)
            try:
                f.attrs[key] = value
            except TypeError as e:
                raise TypeError(f"attribute {key!r} of type {type(value).__name__} "
                                f"cannot be stored in HDF5: {e}") from e
        f.attrs["units"] = json.dumps(units)
        if particle_type_names is not None:
            f.attrs["particle_type_names"] = json.dumps(
                {str(int(k)): str(v) for k, v in particle_type_names.items()})
        f.create_dataset("particle_type", data=ptype.astype(np.int32))
        f.create_dataset("mass", data=mass.astype(np.float64))
        for name, values in self._static.items():
            f.create_dataset(name, data=values).attrs["static"] = 1
        # time chunks hold many frames: one 8-byte value per chunk would bloat the file
        f.create_dataset("time", shape=(0,), maxshape=(None,), chunks=(1024,), dtype=np.float64)
        for name, shape in self._shapes.items():
            f.create_dataset(name, shape=(0, n, *shape), maxshape=(None, n, *shape),
                             chunks=(1, n, *shape), dtype=self.dtype)
        for name, unit in units.items():
            f[name].attrs["units"] = unit
        f.flush()

    @property
    def n_frames(self) -> int:
        return self._n_frames

    def write(self, time: float, frame: dict) -> None:
        """Append one frame at `time` (> the previous time). frame: field name -> (N, *shape)
        array (numpy or torch, any device) for every field declared; nothing is written if any
        check fails."""
        if not self._file:
            raise ValueError(f"trajectory file {self.path} is closed")
        time = float(time)
        if not math.isfinite(time):
            raise ValueError(f"time must be finite, got {time}")
        if time <= self._last_time:
            raise ValueError(f"time must increase: got {time} after {self._last_time}")
        unknown = set(frame) - set(self._shapes)
        if unknown:
            raise ValueError(f"frame has fields not declared to the writer: {sorted(unknown)}")
        # check and convert everything before touching the file, so a bad frame writes nothing
        rows = {}
        for name, shape in self._shapes.items():
            expected = (self.n_particles, *shape)
            if name not in frame:
                raise ValueError(f"frame is missing field {name!r} (expected shape {expected})")
            a = _to_numpy(frame[name])
            if a.shape != expected:
                raise ValueError(f"field {name!r} has shape {a.shape}, expected {expected}")
            rows[name] = a.astype(self.dtype, copy=False)
        f, t = self._file, self._n_frames
        for name, a in rows.items():
            f[name].resize(t + 1, axis=0)
            f[name][t] = a
        f["time"].resize(t + 1, axis=0)
        f["time"][t] = time
        f.flush()
        self._n_frames = t + 1
        self._last_time = time

    def close(self) -> None:
        if self._file:
            self._file.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def read_trajectory(path) -> dict:
    """Read a whole trajectory file into numpy arrays.

    Returns {"time": (T,), "particle_type": (N,), "mass": (N,), <static>: (N,) for every static
    dataset, <field>: (T, N, *shape) for every field, "attrs": {name: value} of the file attributes (JSON attributes left as strings)}.
    Rows past len(time) (a frame cut short by a crash) are dropped.
    """
    out: dict = {}
    with h5py.File(path, "r") as f:
        n_frames = f["time"].shape[0]
        for name, ds in f.items():
            static = name in ("particle_type", "mass") or ds.attrs.get("static", 0) == 1
            out[name] = ds[()] if static else ds[:n_frames]
        out["attrs"] = {k: v.decode() if isinstance(v, bytes) else v for k, v in f.attrs.items()}
    return out
