"""heapdip's engine-neutral core: what every engine and the analysis share (docs/ARCHITECTURE.md).

- ``config``: the model's parameters and the run configuration (one definition), the time-step
  rules; ``flags``: the same as command-line flags;
- ``particles``: the heptagon generator; ``protocols``: the wedge and the layered sequences and
  the settling, over any engine that implements ``protocols.Engine``;
- ``record``, ``resumable``, ``checkpoint``, ``snapshots``, ``progress``, ``run_lock``: the run
  directory an engine writes, its checkpoints, its growth snapshots, its progress line;
- ``contract``: the data contract (reading and writing run directories); ``errors``: every
  error type; ``provenance``: the commit and the versions in every file;
- ``ensemble``: one driver for ensembles of heaps of any engine from one TOML file.

numpy only (no numba, no pandas): YADE's scripts import it under Debian's Python.
"""
__version__ = "0.6.0"

# The version of the heaps that heapcore's protocols and the polygon kernels (polycontact,
# refsolver) build: a run or checkpoint of another version is another heap. Earlier versions
# whose runs of a protocol are the same heaps as this version's, bit for bit: 0.6.0 added the
# readings of the contact law (heapcore.config.LAW_READINGS; the paper's by default, and then the
# same arithmetic), so 0.5.0's heaps are its own; 0.5.0 added the
# rocking damping (off by default, and then the same arithmetic) and the base's forces in the
# snapshots, so 0.4.0's heaps are its own. 0.4.0's overlap kernel (the clip of geometry.py)
# rounds differently from 0.3's, so the same seed grows another heap of the same statistics.
# (0.3.0 built Gear's heaps as 0.2.1 did, and 0.2.1 changed the layered rule alone.)
SAME_HEAPS: dict[str, tuple[str, ...]] = {"0.5.0": ("wedge", "layered"), "0.4.0": ("wedge", "layered")}


def same_heaps(version: str, protocol: str) -> bool:
    """Whether a run (or checkpoint) of ``protocol`` written by heapdip ``version`` is built
    exactly as this version builds it, so that it may be kept, resumed and compared."""
    return version == __version__ or protocol in SAME_HEAPS.get(version, ())
